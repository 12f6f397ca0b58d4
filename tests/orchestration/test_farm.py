"""The farm: one Ray queue, MLflow records (docs/reading.md §5.4), streaming, resume,
determinism across workers, and bad input that leaves the store untouched."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient

from orchestration.config import compose, schedule, validate
from orchestration.farm import _SweepRun, run_sweep
from orchestration.signals import Stop, deferred_stop
from orchestration.identity import BEHAVIOUR
from orchestration.report import collect
from orchestration.tracking import Tracker
from orchestration.trial import run_trial

REPO = Path(__file__).resolve().parents[2]


def configs(uri, grid, *extra):
    return [compose(["protocol=smoke", f"mlflow.tracking_uri={uri}", "mlflow.experiment=t", *g, *extra]) for g in grid]


def sweep(cfgs, stop=None):
    """``cfgs`` checked as the app checks them, then run as one sweep (or a :class:`_SweepRun`
    with ``stop``)."""
    specs = [validate(c) for c in cfgs]
    if stop is not None:
        return _SweepRun(cfgs, specs, stop, progress=False).run()
    return run_sweep(cfgs, specs, progress=False)


def runs(uri, kind=None, status=None):
    c = MlflowClient(uri)
    exp = c.get_experiment_by_name("t")
    found = c.search_runs([exp.experiment_id], max_results=5000) if exp else []
    return [r for r in found if (kind is None or r.data.tags.get("kind") == kind)
            and (status is None or r.info.status == status)]


def test_sweep_records(ray_local, mlflow_uri):
    grid = [["learner=cmac_model", "opponent.pr=0"], ["learner=random", "opponent.pr=1"]]
    cfgs = configs(mlflow_uri, grid, "seeds=2")
    result = sweep(cfgs)
    assert result.done == 4 and result.failed == 0
    parents = runs(mlflow_uri, "config")
    children = runs(mlflow_uri, "trial")
    assert len(parents) == 2 and len(children) == 4
    assert all(r.info.status == "FINISHED" for r in parents + children)
    c = MlflowClient(mlflow_uri)
    for ch in children:
        tags = ch.data.tags
        assert {"learner", "opponent_pr", "team_size", "seed", "trial_key", "mlflow.parentRunId"} <= set(tags)
        assert tags["mlflow.parentRunId"] in {p.info.run_id for p in parents}
        steps = [m.step for m in c.get_metric_history(ch.info.run_id, "test_points")]
        sched = schedule(next(c for c in cfgs if c.learner.name == tags["learner"]))
        assert steps == list(range(sched.test_every, sched.train_games + 1, sched.test_every))
        for name in ("test_goals_for", "test_goals_against", "restarts"):
            assert len(c.get_metric_history(ch.info.run_id, name)) == len(steps)
        assert float(ch.data.params["opponent.pr"]) == float(tags["opponent_pr"])
        assert "learner.name" in ch.data.params and "sim.catch" in ch.data.params
    for p in parents:
        assert c.get_metric_history(p.info.run_id, "points_mean")
        assert p.data.tags["learner"] in ("cmac_model", "random")


def mean_per_step(c, children):
    """[(step, mean of the children's test_points)]: the oracle of a parent's points_mean."""
    per_step = {}
    for ch in children:
        for m in c.get_metric_history(ch.info.run_id, "test_points"):
            per_step.setdefault(m.step, []).append(m.value)
    return [(s, sum(v) / len(v)) for s, v in sorted(per_step.items())]


def test_points_mean_one_value_per_step(ray_local, mlflow_uri, monkeypatch):
    """A parent's ``points_mean`` has one value per step (a chart of it is one line, not a
    zigzag of partial means): the mean over its seeds, written when the last one finishes, or
    over the seeds finished by then when the parent ends early (a stop)."""
    c = MlflowClient(mlflow_uri)
    sweep(configs(mlflow_uri, [["learner=cmac_model", "opponent.pr=1"]], "seeds=3"))
    (parent,) = runs(mlflow_uri, "config")
    hist = [(m.step, m.value) for m in c.get_metric_history(parent.info.run_id, "points_mean")]
    assert sorted(hist) == mean_per_step(c, runs(mlflow_uri, "trial", "FINISHED")) and len(hist) > 1
    assert sorted(m.value for m in c.get_metric_history(parent.info.run_id, "seeds_finished")) == [1, 2, 3]
    # a sweep stopped after its first finished trial: the parent ends with the mean so far
    cfgs = configs(mlflow_uri, [["learner=random", "opponent.pr=0.5"]], "seeds=4", "mlflow.experiment=t3")
    stop = Stop()
    finish = Tracker.finish_child

    def finish_then_stop(self, *args):
        finish(self, *args)
        stop.set()

    monkeypatch.setattr(Tracker, "finish_child", finish_then_stop)
    with pytest.raises(KeyboardInterrupt):
        sweep(cfgs, stop)
    exp = c.get_experiment_by_name("t3").experiment_id
    (parent,) = c.search_runs([exp], "tags.kind = 'config'")
    finished = c.search_runs([exp], "tags.kind = 'trial' and attributes.status = 'FINISHED'")
    assert parent.info.status == "KILLED" and 1 <= len(finished) < 4
    hist = [(m.step, m.value) for m in c.get_metric_history(parent.info.run_id, "points_mean")]
    assert sorted(hist) == mean_per_step(c, finished)


def test_summary_prints_the_runs_chart_url_of_the_experiment(ray_local, mlflow_uri, tmp_path, capsys):
    """After the table: the ``mlflow server`` command for this store and the URL of this
    experiment's runs view as charts, in "Model training" mode (not MLflow 3's GenAI page)."""
    from orchestration.cli import run_configs

    c = MlflowClient(mlflow_uri)
    for other in ("a", "b"):  # so that the sweep's experiment is not the first one
        c.create_experiment(other)
    run_configs(configs(mlflow_uri, [["learner=random"]], "seeds=1"))
    out = capsys.readouterr().out
    exp = c.get_experiment_by_name("t").experiment_id
    assert exp not in ("0", "1")
    command = f"MLflow UI: mlflow server --backend-store-uri sqlite:///{tmp_path}/mlflow.db --host 127.0.0.1 --port 5000"
    url = f"then open http://127.0.0.1:5000/#/experiments/{exp}/runs?workflowType=machine_learning&compareRunsMode=CHART"
    lines = [ln.strip() for ln in out.splitlines()]
    assert any(ln.startswith(command) for ln in lines) and url in lines, out


def test_results_match_plain_process_on_any_worker(ray_local, mlflow_uri):
    """The same trial on Ray workers gives the metrics of an in-process run."""
    cfgs = configs(mlflow_uri, [["learner=cmac_model", "opponent.pr=0.5"]], "seeds=2")
    result = sweep(cfgs)
    for seed in (0, 1):
        plain = run_trial(validate(cfgs[0]), seed)
        farm = result.records[0][seed]
        assert farm["phases"] == plain["phases"] and farm["train"] == plain["train"]
    # and again in a second sweep (other worker processes) into another experiment
    again = sweep(configs(mlflow_uri, [["learner=cmac_model", "opponent.pr=0.5"]], "seeds=2",
                          "mlflow.experiment=t2"))
    assert [r["phases"] for r in again.records[0]] == [r["phases"] for r in result.records[0]]


def test_resume_runs_only_missing_trials_and_fails_stale_runs(ray_local, mlflow_uri, tmp_path, new_store):
    grid = [["learner=cmac_model", "opponent.pr=1"]]
    sweep(configs(mlflow_uri, grid, "seeds=2"))
    # a driver killed mid-trial leaves a RUNNING child behind
    c = MlflowClient(mlflow_uri)
    exp = c.get_experiment_by_name("t")
    stale = c.create_run(exp.experiment_id, tags={"kind": "trial", "trial_key": "dead", "seed": "9"})
    before = {r.info.run_id for r in runs(mlflow_uri, "trial")}
    result = sweep(configs(mlflow_uri, grid, "seeds=4"))
    assert result.skipped == 2 and result.done == 2
    new = [r for r in runs(mlflow_uri, "trial") if r.info.run_id not in before]
    assert len(new) == 2 and {r.data.tags["seed"] for r in new} == {"2", "3"}
    assert c.get_run(stale.info.run_id).info.status == "FAILED"
    assert not runs(mlflow_uri, status="RUNNING")
    # an uninterrupted sweep of 4 seeds gives the same numbers
    other = new_store(tmp_path, "other.db")
    whole = sweep(configs(other, grid, "seeds=4"))
    by_seed = {r.data.tags["seed"]: r.data.metrics for r in runs(mlflow_uri, "trial", "FINISHED")}
    for s, rec in enumerate(whole.records[0]):
        assert by_seed[str(s)]["final_points"] == rec["phases"][-1]["points"]


def test_resume_reruns_trials_of_an_older_behaviour(ray_local, mlflow_uri):
    """A trial finished by older code (tag behaviour < BEHAVIOUR) runs again; the report
    counts only the newer record of it."""
    grid = [["learner=random", "opponent.pr=1"]]
    sweep(configs(mlflow_uri, grid, "seeds=2"))
    c = MlflowClient(mlflow_uri)
    old = next(r for r in runs(mlflow_uri, "trial") if r.data.tags["seed"] == "0")
    assert old.data.tags["behaviour"] == str(BEHAVIOUR)
    c.set_tag(old.info.run_id, "behaviour", str(BEHAVIOUR - 1))
    result = sweep(configs(mlflow_uri, grid, "seeds=2"))
    assert result.done == 1 and result.skipped == 1
    seed0 = [r for r in runs(mlflow_uri, "trial", "FINISHED") if r.data.tags["seed"] == "0"]
    assert len(seed0) == 2
    rows = collect(mlflow_uri, "t")
    assert {r["run_id"] for r in rows if r["seed"] == 0} == {r.info.run_id for r in seed0} - {old.info.run_id}


def test_phases_stream_while_trial_runs(ray_local, mlflow_uri):
    # ~40 phases over several seconds; the driver polls and flushes faster than its defaults
    # (1 s, 5 s) so that streaming shows within so short a trial
    # (3 players: a 1-player CMAC model game of 1500 steps takes only ~10 ms)
    cfgs = configs(mlflow_uri, [["learner=cmac_model", "team.size=3"]], "seeds=1", "protocol.t_end=1000",
                   "protocol.schedules.default.train_games=40", "protocol.schedules.default.test_every=1",
                   "protocol.test_games=1", "mlflow.flush_s=0.5", "ray.poll_s=0.2")
    out = {}
    th = threading.Thread(target=lambda: out.setdefault("r", sweep(cfgs)))
    th.start()
    seen_while_running = False
    c = None
    deadline = time.time() + 120
    while th.is_alive() and time.time() < deadline:
        time.sleep(0.2)
        if c is None:
            try:
                c = MlflowClient(mlflow_uri)
                if c.get_experiment_by_name("t") is None:
                    c = None
                    continue
            except Exception:
                c = None
                continue
        for r in runs(mlflow_uri, "trial", "RUNNING"):
            if c.get_metric_history(r.info.run_id, "test_points"):
                seen_while_running = True
        if seen_while_running:
            break
    th.join()
    assert seen_while_running
    assert out["r"].done == 1


def test_streaming_never_oversubscribes_the_cores(ray_local, mlflow_uri):
    """Phase events must not block a task: a blocked task lends its CPU to the next trial."""
    cfgs = configs(mlflow_uri, [["learner=random"]], "seeds=6", "protocol.t_end=1000",
                   "protocol.schedules.default.train_games=30", "protocol.schedules.default.test_every=1",
                   "protocol.test_games=1")
    result = sweep(cfgs)
    assert result.done == 6
    assert 1 <= result.max_running <= ray_local.cluster_resources()["CPU"]


def test_a_stop_never_raises_inside_an_mlflow_call():
    """Ctrl-C and SIGTERM only set the stop while a sweep runs (a second one raises, unless
    the sweep is cleaning up); old handlers come back."""
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    for sig in (signal.SIGINT, signal.SIGTERM):
        with deferred_stop() as stop:
            os.kill(os.getpid(), sig)
            time.sleep(0.05)  # a signal is handled between bytecodes: no KeyboardInterrupt here
            assert stop.is_set()
            with pytest.raises(KeyboardInterrupt):  # the second one does not wait
                os.kill(os.getpid(), sig)
                time.sleep(0.05)
            stop.shield()  # ... except while the sweep cleans up after a stop
            os.kill(os.getpid(), sig)
            time.sleep(0.05)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_stop_while_a_trial_run_is_being_created_leaves_nothing_running(ray_local, mlflow_uri, monkeypatch):
    """The race CI once hit: the stop arrives while the driver creates a trial's child run.
    No run stays RUNNING: what the sweep opened ends KILLED, except the parent of a
    configuration whose trials are all done (resumed), which stays FINISHED; a rerun
    completes the sweep."""
    done = configs(mlflow_uri, [["learner=random", "opponent.pr=1"]], "seeds=2")
    sweep(done)
    cfgs = done + configs(mlflow_uri, [["learner=random", "opponent.pr=0"]], "seeds=3")
    stop = Stop()
    create = Tracker.start_child

    def start_child_then_stop(self, *args):
        run_id = create(self, *args)
        stop.set()  # as if Ctrl-C came in during create_run / log_batch
        return run_id

    monkeypatch.setattr(Tracker, "start_child", start_child_then_stop)
    with pytest.raises(KeyboardInterrupt):
        sweep(cfgs, stop)
    # (the trial whose run was being created may have finished within the same poll: kept)
    assert len(runs(mlflow_uri, "trial")) > 2 and not runs(mlflow_uri, status="RUNNING")
    status = {r.data.tags["opponent_pr"]: r.info.status for r in runs(mlflow_uri, "config")}
    assert status == {"1": "FINISHED", "0": "KILLED"}
    monkeypatch.undo()
    result = sweep(cfgs)
    assert result.done + result.skipped == 5
    assert len(runs(mlflow_uri, "trial", "FINISHED")) == 5 and not runs(mlflow_uri, status="RUNNING")


def test_stop_while_the_last_trial_is_recorded_keeps_it_and_still_stops(ray_local, mlflow_uri, monkeypatch):
    """A stop that comes as the sweep finishes: every record is kept (FINISHED), and the
    caller still gets the KeyboardInterrupt (exit status 130, so a script stops too)."""
    cfgs = configs(mlflow_uri, [["learner=random"]], "seeds=2")
    stop = Stop()
    finish = Tracker.finish_child
    calls = []

    def finish_then_stop(self, *args):
        finish(self, *args)
        calls.append(1)
        if len(calls) == 2:
            stop.set()

    monkeypatch.setattr(Tracker, "finish_child", finish_then_stop)
    with pytest.raises(KeyboardInterrupt):
        sweep(cfgs, stop)
    assert len(runs(mlflow_uri, "trial", "FINISHED")) == 2 and not runs(mlflow_uri, status="RUNNING")
    assert {r.info.status for r in runs(mlflow_uri, "config")} == {"FINISHED"}


def launch(args, cwd, timeout=180, **popen):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, str(REPO / "launch.py"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout, **popen)


BAD_INPUT = [
    (["learner=nope"], "learner"),
    (["opponent.pr=-0.5"], "opponent.pr"),
    (["opponent.pr=1.5"], "opponent.pr"),
    (["team.size=2"], "team.size"),
    (["seeds=0"], "seeds"),
    (["ray.address=127.0.0.1:1"], "ray.address"),
    (["mlflow.tracking_uri=sqlite:////no/such/folder/mlflow.db"], "mlflow.tracking_uri"),
    (["-m", "learner=cmac_model,nope"], "learner"),
    (["-m", "opponent.pr=0,2"], "opponent.pr"),
    (["mlflow.flush_s=0"], "mlflow.flush_s"),
    (["ray.poll_s=-1"], "ray.poll_s"),
]
#: in a real launch.py process: the pre-check, the farm's Ray address (this process's Ray, once
#: started, is reused and its address never checked), the launcher inside Hydra's multirun
IN_A_PROCESS = {("learner=nope",), ("ray.address=127.0.0.1:1",), ("-m", "opponent.pr=0,2")}


def check_bad_input(code, err, tmp_path, key):
    assert code != 0
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert key in lines[0] and "error" in lines[0]
    assert list(tmp_path.iterdir()) == []  # no MLflow store, no result files


@pytest.mark.parametrize("args,key", [case for case in BAD_INPUT if tuple(case[0]) in IN_A_PROCESS])
def test_bad_input_one_line_nothing_written(tmp_path, args, key):
    res = launch([*args, "protocol=smoke"], tmp_path)
    check_bad_input(res.returncode, res.stderr, tmp_path, key)


@pytest.mark.parametrize("args,key", [case for case in BAD_INPUT if tuple(case[0]) not in IN_A_PROCESS])
def test_bad_input_in_process_one_line_nothing_written(tmp_path, app_in_process, args, key):
    code, _, err = app_in_process([*args, "protocol=smoke"], tmp_path)
    check_bad_input(code, err, tmp_path, key)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_leaves_nothing_running_and_rerun_completes(tmp_path, sig):
    SEEDS = 40
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    # 40 short trials on one core: on an idle machine 10 of them could all finish between two
    # polls (CI saw "10 < 10"), and the stop must land while trials remain
    args = ["protocol=smoke", f"seeds={SEEDS}", "protocol.t_end=1500", f"mlflow.tracking_uri={uri}",
            "mlflow.experiment=t", "ray.num_cpus=1"]
    proc = subprocess.Popen([sys.executable, str(REPO / "launch.py"), *args], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline:
        time.sleep(0.5)
        try:
            if runs(uri, "trial", "FINISHED"):
                break
        except Exception:
            pass
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert not runs(uri, status="RUNNING")
    done_before = len(runs(uri, "trial", "FINISHED"))
    assert 1 <= done_before < SEEDS
    res = launch(args, tmp_path)
    assert res.returncode == 0, res.stderr
    finished = runs(uri, "trial", "FINISHED")
    assert len(finished) == SEEDS and len({r.data.tags["trial_key"] for r in finished}) == SEEDS
