"""The benchmark machinery (registry, CLI, JSON) on tiny sizes. Never asserts on timings."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks.measure import run_in_subprocess
from benchmarks.registry import MODULES, REGISTRY, Registry, at_least, at_most, load

pytestmark = pytest.mark.xdist_group("benchmarks-quick-run")  # the modules reading quick_run (conftest.py)

ROOT = Path(__file__).resolve().parents[2]

REQUIRED = [
    f"sim.{s}.{k}"
    for s in ("1v1", "3v3")
    for k in ("env_steps_per_s", "sensing_steps_per_s", "nojit_sensing_steps_per_s",
              "jit_over_nojit", "ms_per_game_sensing")
] + ["compile_s.cold", "compile_s.cached", "import_s.cached",
     "grid.paper.cpu_s", "grid.paper.wall_s_2cores", "learner.cmac_model.3v3.s_per_paper_trial",
     "sweep.cmac_model.3v3.s_per_game", "sweep.cmac_model.3v3.updates_per_game"]


def test_registry_runs_selects_and_records_errors():
    reg = Registry()

    @reg.benchmark("toy", name="a", targets={"toy.a.x": at_most(1.0), "toy.a.y": at_least(5.0)})
    def a(*, quick=False):
        return {"toy.a.x": 0.5, "toy.a.y": 2 if quick else 7}

    @reg.benchmark("toy", name="nan")
    def bad_value(*, quick=False):
        return {"toy.nan.x": float("nan")}

    @reg.benchmark("toy", name="raises")
    def raises(*, quick=False):
        raise RuntimeError("boom")

    @reg.benchmark("toy", name="dup")
    def dup(*, quick=False):
        return {"toy.a.x": 1.0}

    @reg.benchmark("other")
    def other(*, quick=False):
        return {"other.z": 3}

    assert [b.id for b in reg] == ["toy.a", "toy.nan", "toy.raises", "toy.dup", "other.other"]
    assert [b.id for b in reg.select(["other"])] == ["other.other"]
    with pytest.raises(ValueError, match="matches no benchmark"):
        reg.select(["nope"])

    report = reg.run(quick=True)
    assert report.figures == {"toy.a.x": 0.5, "toy.a.y": 2.0, "other.z": 3.0}
    assert set(report.errors) == {"toy.nan", "toy.raises", "toy.dup"}
    assert "boom" in report.errors["toy.raises"]
    assert report.targets["toy.a.x"].met(0.5) and not report.targets["toy.a.y"].met(2.0)
    assert set(report.wall_s) == {b.id for b in reg}

    only = reg.run(["other"])
    assert only.figures == {"other.z": 3.0} and not only.errors
    flat = only.to_json_dict({"machine.cpus": 2})
    assert flat["machine.cpus"] == 2 and flat["other.z"] == 3.0
    json.dumps(flat)


def test_the_listed_modules_are_the_benchmark_modules():
    """Every module of the package that registers a benchmark is in MODULES, and only those."""
    import pkgutil

    import benchmarks

    assert load() == MODULES
    assert {"sim.1v1", "sim.3v3", "sim.compile"} <= {b.id for b in REGISTRY}
    registering = {b.func.__module__.rpartition(".")[2] for b in REGISTRY}
    assert registering == set(MODULES)
    assert set(MODULES) <= {m.name for m in pkgutil.iter_modules(benchmarks.__path__)}


def test_subprocess_failure_is_reported():
    with pytest.raises(RuntimeError, match="failed"):
        run_in_subprocess("benchmarks.measure:no_such_function")


@pytest.mark.slow  # the benchmarks' --quick run: a measurement, run with the slow tests
def test_cli_quick_writes_every_key(quick_run):
    assert quick_run.returncode == 0, quick_run.stderr[-3000:]
    assert "sim.1v1.env_steps_per_s" in quick_run.stdout  # the table
    data = quick_run.data
    assert data["machine.cpus"] >= 1 and data["machine.numba"] and data["machine.python"]
    assert data["run.quick"] is True
    for key in REQUIRED:
        value = data[key]
        assert isinstance(value, float) and math.isfinite(value) and value > 0, (key, value)
    figures = {k: v for k, v in data.items() if not k.startswith(("machine.", "run."))}
    assert all(isinstance(v, float) and math.isfinite(v) for v in figures.values())


def test_cli_list_and_unknown_only():
    def run(*args):
        return subprocess.run([sys.executable, "-m", "benchmarks", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=60)

    listed = run("--list")
    assert listed.returncode == 0 and "sim.1v1" in listed.stdout and "sim.compile" in listed.stdout
    unknown = run("--only", "no_such_group")
    assert unknown.returncode == 2 and "matches no benchmark" in unknown.stderr
