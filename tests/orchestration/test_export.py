"""stage=export: the CSV holds the numbers MLflow holds, for a real smoke grid run
through the farm; checked against an independent read of the child runs' metric histories."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest
from mlflow.entities import Metric
from mlflow.tracking import MlflowClient

from orchestration.config import compose, validate
from orchestration.export import EXPORT_COLUMNS, run_export
from orchestration.farm import run_sweep
from orchestration.identity import BEHAVIOUR

REPO = Path(__file__).resolve().parents[2]
GRID = [(learner, pr) for learner in ("cmac_model", "random") for pr in (0, 1)]
SEEDS = 2
PHASES = 2  # smoke: 4 training games, a test phase every 2


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def mlflow_truth(uri, experiment):
    """One tuple per (FINISHED trial run of the current behaviour, step), read with MlflowClient
    alone: (learner, reading, Pr, team size, seed, step, goals for, goals against, points,
    restarts, protocol, behaviour, trial key, run id)."""
    c = MlflowClient(uri)
    exp = c.get_experiment_by_name(experiment)
    out = []
    for run in c.search_runs([exp.experiment_id], max_results=5000):
        t = run.data.tags
        if t.get("kind") != "trial" or run.info.status != "FINISHED" or t.get("behaviour") != str(BEHAVIOUR):
            continue
        hist = {name: {m.step: m.value for m in c.get_metric_history(run.info.run_id, name)}
                for name in ("test_points", "test_goals_for", "test_goals_against", "restarts")}
        for step in hist["test_points"]:
            out.append((t["learner"], t["reading"], float(t["opponent_pr"]), int(t["team_size"]), int(t["seed"]), step,
                        int(hist["test_goals_for"][step]), int(hist["test_goals_against"][step]),
                        int(hist["test_points"][step]), int(hist["restarts"][step]), t["protocol"], int(t["behaviour"]),
                        t["trial_key"], run.info.run_id))
    return out


def as_tuple(row):
    return (row["learner"], row["reading"], float(row["opponent_pr"]), int(row["team_size"]), int(row["seed"]),
            int(row["training_games"]), int(row["goals_for"]), int(row["goals_against"]), int(row["points"]),
            int(row["restarts"]), row["protocol"], int(row["behaviour"]), row["trial_key"], row["run_id"])


@pytest.fixture(scope="module")
def smoke_store(tmp_path_factory, ray_local, new_store):
    """A real smoke grid (cmac_model, random x Opponent(0), (1), 2 seeds) through the farm into a
    fresh SQLite store, plus runs export must leave out (an older behaviour's finished trial, an
    unfinished one) and one hand-made finished trial of known numbers."""
    folder = tmp_path_factory.mktemp("export")
    uri = new_store(folder)
    cfgs = []
    for learner, pr in GRID:
        cfg = compose(["protocol=smoke", f"learner={learner}", f"opponent.pr={pr}", f"seeds={SEEDS}",
                       f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid"])
        cfgs.append(cfg)
    result = run_sweep(cfgs, [validate(c) for c in cfgs], progress=False)
    assert result.done == len(GRID) * SEEDS and result.failed == 0
    c = MlflowClient(uri)
    eid = c.get_experiment_by_name("grid").experiment_id
    tags = {"kind": "trial", "learner": "cmac_model", "opponent_pr": "1", "team_size": "1", "protocol": "smoke",
            "reading": "default"}
    for seed, behaviour, status in ((7, str(BEHAVIOUR - 1), "FINISHED"), (8, str(BEHAVIOUR), "FAILED")):
        run = c.create_run(eid, tags={**tags, "seed": str(seed), "behaviour": behaviour, "trial_key": f"x{seed}"})
        c.log_batch(run.info.run_id, metrics=[Metric(n, 1, 0, 2) for n in
                                              ("test_points", "test_goals_for", "test_goals_against", "restarts")])
        c.set_terminated(run.info.run_id, status)
    # smoke games rarely score and never restart: one finished run of the current behaviour with
    # a different number in every column and step, so that a swapped column or step shows
    run = c.create_run(eid, tags={**tags, "seed": "9", "behaviour": str(BEHAVIOUR), "trial_key": "x9"})
    c.log_batch(run.info.run_id, metrics=[
        Metric(name, value, 0, step) for step, values in ((2, (2, 7, 3, 1)), (4, (0, 4, 6, 5)))
        for name, value in zip(("test_points", "test_goals_for", "test_goals_against", "restarts"), values)])
    c.set_terminated(run.info.run_id, "FINISHED")
    return folder, uri


def test_export_writes_what_mlflow_holds(smoke_store, capsys):
    folder, uri = smoke_store
    out = run_export(compose(["stage=export", f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid",
                              f"export.path={folder}/sub/results.csv"]))
    assert out == Path(f"{folder}/sub/results.csv")
    header, rows = read_csv(out)
    assert tuple(header) == EXPORT_COLUMNS
    assert header[:10] == ["learner", "reading", "opponent_pr", "team_size", "seed", "training_games", "goals_for",
                           "goals_against", "points", "restarts"]  # the documented columns first (docs/reading.md §5.4)
    got = [as_tuple(r) for r in rows]
    truth = mlflow_truth(uri, "grid")
    assert len(truth) == len(GRID) * SEEDS * PHASES + 2  # every phase of every trial, nothing else
    assert sorted(got) == sorted(truth)
    assert [r[5:10] for r in got if r[4] == 9] == [(2, 7, 3, 2, 1), (4, 4, 6, 0, 5)]
    # the order: learner, reading, Pr, team size, seed, training games
    assert got == sorted(truth, key=lambda r: (r[0], r[1], r[2], r[3], r[4], r[5], r[10], r[13]))
    assert {r[4] for r in got} == {0, 1, 9}  # the older behaviour's seed 7 and the failed seed 8 are left out
    assert [r[5] for r in got[:PHASES]] == [2, 4]
    assert "1 trial run(s) of older behaviour versions left out" in capsys.readouterr().out
    # the same store, the same file
    again = run_export(compose(["stage=export", f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid",
                                f"export.path={folder}/again.csv"]))
    assert again.read_bytes() == out.read_bytes()


def test_export_through_launch_py(smoke_store):
    folder, uri = smoke_store
    res = subprocess.run([sys.executable, str(REPO / "launch.py"), "stage=export", f"mlflow.tracking_uri={uri}",
                          "mlflow.experiment=grid"], cwd=folder, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    _, rows = read_csv(folder / "results.csv")  # the default export.path, in the working folder
    assert sorted(as_tuple(r) for r in rows) == sorted(mlflow_truth(uri, "grid"))


@pytest.mark.parametrize("case", ["no_store", "no_experiment", "path_is_folder"])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, smoke_store, app_in_process, case):
    """``no_store`` in a real launch.py process, the others through the same entry point here."""
    _, uri = smoke_store
    args = {"no_store": [f"mlflow.tracking_uri=sqlite:///{tmp_path}/none.db"],
            "no_experiment": [f"mlflow.tracking_uri={uri}", "mlflow.experiment=nothing_here"],
            "path_is_folder": [f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid", f"export.path={tmp_path}"]}[case]
    before = sorted(p.name for p in tmp_path.iterdir())
    if case == "no_store":
        res = subprocess.run([sys.executable, str(REPO / "launch.py"), "stage=export", *args], cwd=tmp_path,
                             capture_output=True, text=True, timeout=300)
        code, err = res.returncode, res.stderr
    else:
        code, _, err = app_in_process(["stage=export", *args], tmp_path)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert {"no_store": "mlflow.tracking_uri", "no_experiment": "mlflow.experiment",
            "path_is_folder": "export.path"}[case] in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == before
