"""The grid benchmark (benchmarks/grid.py) on its tiny --quick protocol, the same code path as a
full run (the workers' warm-up included): every cell measured by real worker processes, and the
totals built from the cells as documented. Never asserts on timings."""

import math

import pytest

from benchmarks import farm
from benchmarks import grid as G
from orchestration.config import compose, schedule, validate
from tests.configurations import covering

pytestmark = pytest.mark.xdist_group("benchmarks-quick-run")  # the modules reading quick_run (conftest.py)


def test_the_warm_up_and_paper_trials_compose_for_every_learner():
    """What a full run composes beyond --quick: every cell on the paper's protocol (each
    learner and team size, every opponent at least once: tests/configurations.py)."""
    for ln in G.LEARNERS:
        for ts in G.TEAM_SIZES:
            cfg = compose(G.warm_overrides(ln, ts))
            validate(cfg)
            assert (schedule(cfg).train_games, schedule(cfg).test_every) == (1, 1)
    cells = [G._overrides(ln, ts, pr, False) for ln in G.LEARNERS for ts in G.TEAM_SIZES for pr in G.PRS]
    for job in covering(cells):
        cfg = compose(job)
        validate(cfg)
        assert cfg.protocol.name == "paper" and f"opponent.pr={cfg.opponent.pr}" in job


@pytest.mark.slow  # the benchmarks' --quick run: a measurement, run with the slow tests
def test_quick_grid_measures_every_cell_and_adds_them_up(quick_run):
    """The grid's figures in ``python -m benchmarks --quick`` (which runs no full farm benchmark,
    so the farm figures are the README's)."""
    assert quick_run.returncode == 0, quick_run.stderr[-3000:]
    out = quick_run.data
    cells = [(ln, ts, pr) for ln in G.LEARNERS for ts in G.TEAM_SIZES for pr in G.PRS]
    assert len(cells) == 40
    cpu = {c: out[f"grid.cell.{G.cell_name(*c)}_cpu_s"] for c in cells}
    assert all(v > 0 and math.isfinite(v) for v in cpu.values())
    assert all(out[f"grid.cell.{G.cell_name(*c)}_restarts"] >= 0 for c in cells)
    assert out["grid.sample.trials"] == 40 and out["grid.paper.trials"] == 800
    assert out["grid.sample.cpu_s"] == pytest.approx(sum(cpu.values()))
    assert out["grid.paper.cpu_s"] == pytest.approx(20 * sum(cpu.values()))
    for ln in G.LEARNERS:
        for ts in G.TEAM_SIZES:
            assert out[f"grid.paper.{ln}.{ts}v{ts}_cpu_s"] == pytest.approx(20 * sum(cpu[ln, ts, pr] for pr in G.PRS))
    assert out["grid.farm.measured"] == 0.0
    assert out["grid.farm.scaling_2_over_1"] == G.FARM_README["scaling_2_over_1"]
    assert out["grid.paper.wall_s_2cores"] == pytest.approx(
        G.FARM_README["fixed_cpu_s"] + out["grid.paper.cpu_s"] / G.FARM_README["scaling_2_over_1"])
    assert out["learner.cmac_model.3v3.s_per_paper_trial"] == cpu["cmac_model", 3, 1.0]
    assert out["learner.cmac_model.1v1.s_per_paper_trial"] == cpu["cmac_model", 1, 1.0]
    assert out["grid.sample.wall_s"] > 0


def test_the_farm_figures_of_the_same_run_are_used(monkeypatch):
    monkeypatch.setattr(farm, "MEASURED", {"farm.scaling_2_over_1": 1.5, "farm.fixed_cpu_s": 12.0, "farm.trials": 20})
    assert G.farm_figures() == ({"scaling_2_over_1": 1.5, "fixed_cpu_s": 12.0}, True)
    monkeypatch.setattr(farm, "MEASURED", {})
    assert G.farm_figures() == (G.FARM_README, False)


def test_cell_names():
    assert G.cell_name("cmac_model", 3, 1.0) == "cmac_model.3v3.pr100"
    assert G.cell_name("pipe", 1, 0.25) == "pipe.1v1.pr025"
    assert G.cell_name("random", 1, 0.0) == "random.1v1.pr000"
