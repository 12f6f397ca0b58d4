"""Sweeps started at the same moment on one MLflow store: the first open of a new
store and the experiment's get-or-create are serialized (``locks.store_lock``), and a sweep
that starts while another one writes leaves that one's RUNNING runs alone
(``locks.take_lease``). Real processes on real SQLite stores."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient

from orchestration.tracking import Tracker, open_client

REPO = Path(__file__).resolve().parents[2]

# Each process imports everything first, then waits at a file barrier until all are ready, so
# that the store's first opens (MLflow's table creation takes a second or more) overlap.
OPENER = textwrap.dedent("""
    import sys, time
    from pathlib import Path

    from orchestration.tracking import Tracker, open_client

    uri, kind, barrier, me, n = sys.argv[1:]
    Path(barrier, me).touch()
    while len(list(Path(barrier).iterdir())) < int(n):
        time.sleep(0.005)
    if kind == "sweep":
        tracker = Tracker(uri, "t")
        run = tracker.client.create_run(tracker.experiment_id, tags={"kind": "trial", "by": me})
        tracker.end_run(run.info.run_id, "FINISHED")
        print(tracker.experiment_id)
    else:  # a reader (report, fidelity, replay): the whole store or a clear refusal
        try:
            client = open_client(uri)
        except ValueError as exc:
            print("refused:", exc)
        else:
            print("read", len(client.search_experiments()))
""")


def experiments(uri):
    return sorted(e.name for e in MlflowClient(uri).search_experiments())


@pytest.mark.slow
def test_first_opens_of_a_new_store_at_the_same_moment(tmp_path):
    """Three sweep writers and one reader open a store that does not exist yet: every
    process exits 0, one experiment, every writer's run is there. (Without the lock this
    fails every time: MLflow's table creation takes a second or more, and the barrier lines
    the four opens up within milliseconds. One round: each costs four imports of the farm.)"""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    uri, barrier, writers = f"sqlite:///{tmp_path}/new.db", tmp_path / "barrier", 3
    barrier.mkdir()
    kinds = ["sweep"] * writers + ["read"]
    procs = [subprocess.Popen([sys.executable, "-c", OPENER, uri, kind, str(barrier), str(i), str(len(kinds))],
                              cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i, kind in enumerate(kinds)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
    ids = {out.strip() for (out, _), kind in zip(outs, kinds) if kind == "sweep"}
    assert len(ids) == 1  # all writers use the one experiment
    read = outs[-1][0]
    assert read.startswith("refused: mlflow.tracking_uri:") or read.strip() == "read 2", read
    assert experiments(uri) == ["Default", "t"]
    found = MlflowClient(uri).search_runs([ids.pop()])
    assert sorted(r.data.tags["by"] for r in found) == [str(i) for i in range(writers)]
    assert {r.info.status for r in found} == {"FINISHED"}


@pytest.mark.slow
def test_two_sweeps_started_together_on_a_new_store(tmp_path):
    """Two ``launch.py`` sweeps (two terminals) on a store that does not exist yet: both exit
    0, every trial of both FINISHED exactly once, one experiment."""
    uri = f"sqlite:///{tmp_path}/new.db"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    common = ["protocol=smoke", "seeds=2", f"mlflow.tracking_uri={uri}", "mlflow.experiment=t", "ray.num_cpus=1"]
    procs = [subprocess.Popen([sys.executable, str(REPO / "launch.py"), f"learner={name}", *common], cwd=tmp_path,
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for name in ("random", "still")]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs):
        assert p.returncode == 0, err
    assert experiments(uri) == ["Default", "t"]
    c = MlflowClient(uri)
    found = c.search_runs([c.get_experiment_by_name("t").experiment_id])
    trials = [r for r in found if r.data.tags["kind"] == "trial"]
    parents = [r for r in found if r.data.tags["kind"] == "config"]
    assert sorted((r.data.tags["learner"], r.data.tags["seed"]) for r in trials) == [
        ("random", "0"), ("random", "1"), ("still", "0"), ("still", "1")]
    assert sorted(r.data.tags["learner"] for r in parents) == ["random", "still"]
    assert {r.info.status for r in found} == {"FINISHED"}
    assert {r.data.tags["mlflow.parentRunId"] for r in trials} == {r.info.run_id for r in parents}


def test_a_sweep_starting_beside_a_live_one_leaves_its_runs_running(mlflow_uri):
    """Stale runs are marked FAILED only by a sweep that starts while no other one writes to
    the store; one that starts beside a live sweep must not fail that sweep's runs."""
    live = Tracker(mlflow_uri, "t")
    run = live.client.create_run(live.experiment_id, tags={"kind": "trial"}).info.run_id
    beside = Tracker(mlflow_uri, "t")
    assert beside.stale_marked == 0 and live.client.get_run(run).info.status == "RUNNING"
    beside.close()
    live.close()  # (as if its driver had died: the run stays RUNNING)
    later = Tracker(mlflow_uri, "t")
    assert later.stale_marked == 1 and later.client.get_run(run).info.status == "FAILED"
    later.close()


def test_a_reader_writes_nothing_and_refuses_a_missing_store(tmp_path):
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    with pytest.raises(ValueError, match="has no MLflow store yet"):
        open_client(uri)
    assert list(tmp_path.iterdir()) == []
    MlflowClient(uri).create_experiment("t")  # a store made without the lock file
    before = sorted(p.name for p in tmp_path.iterdir())
    assert open_client(uri).get_experiment_by_name("t") is not None
    assert sorted(p.name for p in tmp_path.iterdir()) == before
