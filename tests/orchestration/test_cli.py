"""The command line: the sweep's closing summary table (orchestration.cli.print_summary); bad
input through the app's entry point (one line, exit 2, no MLflow store: a few in a real
``launch.py`` process, the rest in this one through the same ``orchestration.app.main``); Hydra's
sweep grammar running every job through the farm."""

import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from orchestration.cli import precheck, print_summary
from orchestration.config import compose


def summary(final, gf, ga):
    return {"final_points": final, "best_goals_for": gf, "best_goals_against": ga}


def result(summaries):
    return SimpleNamespace(done=sum(len(s) for s in summaries), skipped=0, failed=0, wall_s=1.0, summaries=summaries)


def test_a_sweep_over_readings_names_each_row(capsys):
    cfgs = [compose(["reading=default", "seeds=2"]), compose(["reading=optimistic", "seeds=2"])]
    print_summary(cfgs, result([[summary(1, 2, 1), summary(0, 0, 3)], [summary(2, 5, 0), None]]))
    out = capsys.readouterr().out
    assert "reading" in out
    lines = [line for line in out.splitlines() if "cmac_model" in line]
    assert "default" in lines[0] and "0.50" in lines[0] and "1.0-2.0" in lines[0]
    assert "optimistic" in lines[1] and "1/2" in lines[1] and "2.00" in lines[1]


def test_a_plain_grid_has_no_reading_column(capsys):
    cfgs = [compose(["opponent.pr=0", "seeds=1"]), compose(["opponent.pr=1", "seeds=1"])]
    print_summary(cfgs, result([[summary(1, 0, 0)], [summary(2, 3, 1)]]))
    out = capsys.readouterr().out
    assert "reading" not in out and "protocol" not in out and "3.0-1.0" in out


# ---- the command line through the real entry point (typed learner settings; Hydra's sweep grammar)
REPO = Path(__file__).resolve().parents[2]


def launch(args, cwd, timeout=300):
    return subprocess.run([sys.executable, str(REPO / "launch.py"), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=dict(os.environ, PYTHONUNBUFFERED="1"))


BAD_INPUT = [
    # values that only the workers would otherwise reject (exit 1, a store written) or that would run
    # without complaint
    (["learner=cmac_q", "learner.traces=slow"], "learner.traces", "fast | plain"),
    (["learner.gamma=1.5"], "learner.gamma", "a number in [0, 1]"),
    (["learner.u_max=-5"], "learner.u_max", "an integer >= 1"),
    (["learner.u_max=abc"], "learner.u_max", "an integer >= 1"),  # OmegaConf's type error
    (["learner=pipe", "learner.p_el=1.0"], "learner.p_el", "a number in [0, 1)"),
    (["learner=pipe", "learner.guard.max_nodes=many"], "learner.guard.max_nodes", "an integer >= 1"),
    (["learner=cmac_model", "learner.restart.rule=sometimes"], "learner.restart.rule", "recent | window"),
    (["learner=cmac_q", "learner.lambda.team3=1.5"], "learner.lambda", "a number in [0, 1]"),
    (["learner.foo=1"], "learner.foo", "name, gamma, n_c"),  # a key the learner lacks (Hydra's error)
    (["learner=pipe", "reading=paper_fit"], "learner.n_c", "name, population"),  # ... set by a reading
    (["seeds=abc"], "seeds", "an integer"),  # a top-level type error (Hydra's)
    (["learner=random,still"], "learner", "one value; add -m"),  # a sweep without -m
    (["team=3"], "team", "team='\"3\"'; or team.size=3"),  # Hydra reads 3 as a number, not an option
    # sweeps: the pre-check reads Hydra's grammar; the launcher composes and validates every job
    (["-m", "learner=choice(random,nope)"], "learner", "cmac_model | cmac_q"),
    (["-m", "learner=glob(z*)"], "learner", "cmac_model | cmac_q"),
    (["-m", "learner=cmac_model,cmac_q", "learner.gamma=2"], "learner.gamma", "a number in [0, 1]"),
    (["-m", "learner=random,cmac_q", "learner.gamma=0.9"], "learner.gamma", "name)"),  # random has none
    (["-m", "opponent.pr=choice(0,abc)"], "opponent.pr", "a number"),
    (["-m", "opponent.pr=range(0,3)"], "opponent.pr", "a number in [0, 1]"),  # 0, 1, 2
]
#: one of each way a bad command line ends, in a real process: the pre-check's composition (a
#: multi-line Hydra error made one line), the run's validation, the farm launcher inside Hydra's multirun
IN_A_PROCESS = {("learner.u_max=abc",), ("learner=cmac_q", "learner.traces=slow"),
                ("-m", "learner=cmac_model,cmac_q", "learner.gamma=2")}


def check_bad_input(code, err, tmp_path, store, key, allowed):
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"error: {key}: ") and f"(allowed: {allowed}" in lines[0], lines[0]
    assert not store.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args,key,allowed", [case for case in BAD_INPUT if tuple(case[0]) in IN_A_PROCESS])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, key, allowed):
    store = tmp_path / "m.db"
    res = launch([*args, "protocol=smoke", f"mlflow.tracking_uri=sqlite:///{store}"], tmp_path)
    check_bad_input(res.returncode, res.stderr, tmp_path, store, key, allowed)


@pytest.mark.parametrize("args,key,allowed", [case for case in BAD_INPUT if tuple(case[0]) not in IN_A_PROCESS])
def test_bad_input_in_process_is_one_line_exit_2_and_nothing_written(tmp_path, app_in_process, args, key, allowed):
    store = tmp_path / "m.db"
    code, _, err = app_in_process([*args, "protocol=smoke", f"mlflow.tracking_uri=sqlite:///{store}"], tmp_path)
    check_bad_input(code, err, tmp_path, store, key, allowed)


def finished_trials(uri: str) -> list[tuple[str, float, str]]:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("sweep")
    found = client.search_runs([exp.experiment_id], "tags.kind = 'trial' and attributes.status = 'FINISHED'")
    return sorted((r.data.tags["learner"], float(r.data.tags["opponent_pr"]), r.data.tags["reading"]) for r in found)


@pytest.mark.parametrize("sweep,want", [
    (["learner=glob([r*,s*])", "opponent.pr=range(0,1.01,0.5)"],
     [(ln, pr, "default") for ln in ("random", "still") for pr in (0.0, 0.5, 1.0)]),
    # a scripted team takes a reading's sim.* keys and ignores its learner.* keys (paper_fit: n_c)
    (["learner=choice(forward,random)", "opponent.pr=choice(0,1)", "reading=paper_fit"],
     [(ln, pr, "paper_fit") for ln in ("forward", "random") for pr in (0.0, 1.0)]),
])
def test_hydras_sweep_grammar_runs_every_job(tmp_path, app_in_process, ray_local, mlflow_uri, sweep, want):
    """Each sweep through the app's entry point in this process, on the test run's shared Ray
    (a real ``launch.py`` sweep: tests/test_readme.py and the farm's signal tests)."""
    uri = mlflow_uri
    args = ["-m", *sweep, "protocol=smoke", "seeds=1", "protocol.t_end=100", "ray.num_cpus=1",
            f"mlflow.tracking_uri={uri}", "mlflow.experiment=sweep"]
    code, _, err = app_in_process(args, tmp_path)
    assert code == 0, err
    assert finished_trials(uri) == want


def test_precheck_in_process_expands_sweeps_like_hydra():
    from orchestration.config import override_values, parse_overrides

    got = [override_values(ov) for ov in parse_overrides(
        ["learner=glob(r*)", "learner=glob(*,exclude=[cmac_*,pipe])", "opponent.pr=range(0,1.01,0.25)",
         "opponent.pr=choice(0,1)", "team=1,3", "seeds=3"])]
    assert got == [["random"], ["forward", "handset", "random", "still"], ["0.0", "0.25", "0.5", "0.75", "1.0"],
                   ["0", "1"], ["1", "3"], ["3"]]
    precheck(["-m", "learner=choice(random,still)", "learner=glob(c*)", "opponent.pr=range(0,1.01,0.5)"])
    precheck(["learner=cmac_q", "learner.traces=plain", "--cfg", "job"])
    with pytest.raises(SystemExit) as err:
        precheck(["-m", "learner=choice(random,still)", "learner.traces=fast"])  # the sweep's base has no traces
    assert err.value.code == 2


def test_the_command_line_reads_as_hydras_parser_reads_it():
    """The pre-check's own parser (public argparse) finds the same overrides and flags as Hydra's."""
    from hydra._internal.utils import get_args_parser

    from orchestration.cli import command_line

    for argv in (["-m", "learner=a,b", "seeds=2"], ["learner=random"], ["--cfg", "job", "seeds=1"],
                 ["--help"], ["--hydra-help"], ["-cn", "other", "x=1"], ["--info", "plugins"], ["-sc", "install=bash"],
                 ["--multirun", "opponent.pr=0,1"], ["-c", "hydra", "--resolve", "-m", "a=1"]):
        ours, theirs = command_line(argv), get_args_parser().parse_known_args(argv)[0]
        for name in ("overrides", "multirun", "help", "hydra_help", "info", "shell_completion", "config_path",
                     "config_name", "config_dir", "experimental_rerun", "cfg"):
            assert getattr(ours, name) == getattr(theirs, name), (argv, name)


# ---- one Hydra path: a plain run and a sweep both through ``hydra.main``, on public APIs where Hydra has them
def test_a_plain_run_and_a_sweep_both_run_inside_hydra(tmp_path, app_in_process, monkeypatch, ray_local, mlflow_uri):
    """Both modes reach :func:`orchestration.cli.run_configs` from inside Hydra's app (Hydra
    initialised; a run as Hydra's run job, a sweep from the farm's launcher), each configuration
    with its value (its mean final points, what a sweeper reads from the job's return)."""
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.hydra_config import HydraConfig

    from orchestration import cli

    seen, returned = [], []
    real_run = cli.run_configs

    def run_configs(cfgs):
        seen.append((GlobalHydra.instance().is_initialized(), HydraConfig.initialized(), len(cfgs)))
        values = real_run(cfgs)
        returned.append(values)
        return values

    monkeypatch.setattr(cli, "run_configs", run_configs)
    common = ["learner=random", "protocol=smoke", "seeds=1", "protocol.t_end=100", "ray.num_cpus=1",
              f"mlflow.tracking_uri={mlflow_uri}"]
    code, _, err = app_in_process(common, tmp_path)
    assert code == 0, err
    code, _, err = app_in_process(["-m", "opponent.pr=0,1", *common], tmp_path)
    assert code == 0, err
    assert seen == [(True, True, 1), (True, False, 2)]
    assert [len(v) for v in returned] == [1, 2] and all(0 <= x <= 2 for v in returned for x in v)


def test_hydras_private_sweeper_is_pinned():
    """The farm's sweeper is Hydra's basic sweeper (its grammar and cross product) without its
    check that composes every job: it rests on ``hydra._internal``, which Hydra does not promise
    to keep. This fails on an upgrade that moves the class or stops calling the check from
    ``sweep`` (then every job would be composed twice and a bad one reported in Hydra's words)."""
    import inspect

    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.plugins.sweeper import Sweeper

    from hydra_plugins.soccer_farm.sweeper import FarmSweeper

    assert issubclass(FarmSweeper, BasicSweeper) and issubclass(BasicSweeper, Sweeper)
    assert "self.validate_batch_is_legal(batch)" in inspect.getsource(BasicSweeper.sweep)
    # the check is the public Sweeper's method, which the override keeps the shape of
    assert list(inspect.signature(Sweeper.validate_batch_is_legal).parameters) == ["self", "batch"]
