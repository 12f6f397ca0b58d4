"""What the paper's whole grid costs, measured on a sample of real paper-protocol trials (paper
section 4, "Experiments"; docs/speed.md).

The grid: learners ``cmac_model``, ``cmac_q``, ``pipe`` and the ``random`` team x opponent Pr
0, 0.25, 0.5, 0.75, 1 x team size 1 and 3, 20 seeds each, ``protocol=paper`` (200 training
games, PIPE 1000; 20 test games per phase), the default reading: 800 trials.

The sample: one whole paper trial per (learner, team size, Pr) cell, seed ``SAMPLE_SEED`` (0),
40 trials, run two at a time in two worker processes (as the farm runs them on the 2-core
machine, so the per-trial CPU includes sharing the caches and memory bandwidth with the other
trial); each worker first plays a tiny trial of every learner and team size (numba cache loads,
not counted). A cell's figure is the CPU seconds (``time.process_time`` of the worker) of its
one trial; the cells are submitted the most expensive first (by a fixed prior guess), so the
two workers end close together.

Figures (``CELL`` = ``LEARNER.TvT.prNNN``, NNN the Pr in percent: ``cmac_model.3v3.pr100``):

* ``grid.cell.CELL_cpu_s``: the sampled trial's CPU seconds; ``grid.cell.CELL_restarts``: its
  restarts (a CMAC model restart empties the model and its sweeps start small again: how a
  trial went, which partly explains why two cells of one learner differ).
* ``grid.paper.LEARNER.TvT_cpu_s``: 20 x the sum of that learner's five cells: its share of
  the grid.
* ``grid.paper.cpu_s``: the whole grid's trial CPU, 20 x the sum over the 40 cells.
* ``grid.paper.wall_s_2cores``: the grid's wall time through the farm on 2 cores,
  ``fixed + cpu_s / scaling``, with the farm's fixed cost (``farm.fixed_cpu_s``) and its
  2-core over 1-core speed-up (``farm.scaling_2_over_1``) from the farm benchmark of the same
  ``python -m benchmarks`` run if it ran, else the README's Speed table (``FARM_README``:
  1.83-1.91x and 9.8-11.0 s, the midpoints). ``grid.farm.measured`` is 1 in the first case and
  0 in the second; ``grid.farm.scaling_2_over_1`` and ``grid.farm.fixed_cpu_s`` are the values
  used. The CPU here is already measured two at a time, which the speed-up (1 vs 2 workers)
  counts again, while the farm's per-trial MLflow and Ray cost (2-4% of the trial CPU) is left
  out: the two roughly offset. Not included: the queue's tail (the last long trial running
  alone: up to half a 3-player CMAC model trial).
* ``grid.sample.cpu_s``, ``grid.sample.wall_s``: the sample's trial CPU and the wall seconds of
  running it on the two workers; ``grid.sample.trials``: 40.
* ``learner.cmac_model.1v1.s_per_paper_trial``, ``learner.cmac_model.3v3.s_per_paper_trial``:
  the sampled whole trials of the CMAC model vs Opponent(1.0) (seed 0), CPU seconds: measured,
  not extrapolated from early games (``benchmarks.cmac_model`` reports that estimate for 1v1).

Uncertainty: each cell is one seed, one draw, not a mean. Seeds differ: the 3-player CMAC
model vs Opponent(1.0) took 185, 117 and 173 s of CPU for seeds 0, 1, 2 (2026-12-15, 15-21
restarts each), and its five Pr cells 56-185 s (seed 0). The grid total is a sum of 40 such
draws, about 77% of it the five 3-player CMAC model cells: if each of them varies by seed as
the three above (a standard deviation of ~23%) and independently, the total's is ~10%. To
sample more seeds, raise ``SAMPLE_SEEDS`` (the totals then use the per-cell means).

``--quick`` plays the same 40 cells, on the same two warmed-up workers, on a tiny protocol
(100-step games, a few of them) to check the machinery: the same code path as a full run, only
the protocol differs; its figures mean nothing.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

from benchmarks.registry import at_most, benchmark

LEARNERS = ("cmac_model", "cmac_q", "pipe", "random")
PRS = (0.0, 0.25, 0.5, 0.75, 1.0)
TEAM_SIZES = (1, 3)
GRID_SEEDS = 20  # the paper's seeds per cell
SAMPLE_SEEDS = (0,)
WORKERS = 2
#: the farm's figures from the README's Speed table (three runs of benchmarks/farm.py, 2-core VM)
FARM_README = {"scaling_2_over_1": 1.87, "fixed_cpu_s": 10.4}
#: a rough guess of each (learner, team size)'s cost, only to submit the longest trials first
PRIOR = {("cmac_model", 3): 100, ("pipe", 3): 11, ("cmac_model", 1): 9, ("cmac_q", 3): 8, ("random", 3): 5,
         ("pipe", 1): 3, ("cmac_q", 1): 1.5, ("random", 1): 1}
TINY = ["protocol=smoke", "protocol.t_end=100", "protocol.test_games=1"]


def cell_name(learner: str, team_size: int, pr: float) -> str:
    """``cmac_model.3v3.pr100``: a cell's part of the figure keys."""
    return f"{learner}.{team_size}v{team_size}.pr{round(100 * pr):03d}"


def _overrides(learner: str, team_size: int, pr: float, quick: bool) -> list[str]:
    base = [f"learner={learner}", f"team.size={team_size}", f"opponent.pr={pr}"]
    return base + (TINY if quick else ["protocol=paper"])


def warm_overrides(learner: str, team_size: int) -> list[str]:
    """The warm-up trial of ``learner``: the tiny protocol, one training game and one test phase
    (in ``protocol.schedules.<its schedule>``, the learner registry's entry)."""
    import learners

    schedule = learners.entry(learner).schedule
    return _overrides(learner, team_size, 1.0, True) + [f"protocol.schedules.{schedule}.train_games=1",
                                                        f"protocol.schedules.{schedule}.test_every=1"]


def _warm() -> None:
    """Pool initializer: one tiny trial of every learner and team size (loads numba's cache)."""
    from orchestration.config import compose, validate
    from orchestration.trial import run_trial

    for learner in LEARNERS:
        for team_size in TEAM_SIZES:
            cfg = compose(warm_overrides(learner, team_size))
            run_trial(validate(cfg), 0)


def measure_trial(overrides: list[str], seed: int) -> dict:
    """One trial of ``compose(overrides)`` in this process: CPU and wall seconds, restarts."""
    from orchestration.config import compose, validate
    from orchestration.trial import run_trial

    spec = validate(compose(overrides))
    c0, t0 = time.process_time(), time.perf_counter()
    record = run_trial(spec, seed)
    return {"cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - t0, "restarts": record["restarts"]}


def run_sample(quick: bool, workers: int = WORKERS) -> tuple[dict, float]:
    """Every cell's sampled trials on ``workers`` fresh processes, each warmed up first
    (:func:`_warm`): ((learner, team size, Pr) -> list of :func:`measure_trial` results, one per
    seed of ``SAMPLE_SEEDS``), wall seconds. ``quick``: the tiny protocol instead of the paper's."""
    cells = sorted(((ln, ts, pr) for ln in LEARNERS for ts in TEAM_SIZES for pr in PRS),
                   key=lambda c: -PRIOR[c[0], c[1]] * (1 + c[2]))
    jit = os.environ.pop("NUMBA_DISABLE_JIT", None)  # the workers run the compiled kernels
    try:
        t0 = time.perf_counter()
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_warm) as pool:
            futures = {pool.submit(measure_trial, _overrides(*c, quick), seed): c for c in cells for seed in SAMPLE_SEEDS}
            results: dict[tuple, list] = {c: [] for c in cells}
            for f in as_completed(futures):
                results[futures[f]].append(f.result())
        wall = time.perf_counter() - t0
    finally:
        if jit is not None:
            os.environ["NUMBA_DISABLE_JIT"] = jit
    return results, wall


def farm_figures() -> tuple[dict, bool]:
    """The farm's speed-up and fixed cost: from this run's farm benchmark if it ran, else the README's."""
    from benchmarks import farm

    if all(f"farm.{k}" in farm.MEASURED for k in FARM_README):
        return {k: farm.MEASURED[f"farm.{k}"] for k in FARM_README}, True
    return dict(FARM_README), False


@benchmark("grid", name="paper", targets={
    "grid.paper.wall_s_2cores": at_most(3600.0),
    "learner.cmac_model.1v1.s_per_paper_trial": at_most(60.0),
})
def grid(*, quick: bool = False) -> dict[str, float]:
    """The paper's 800-trial grid: CPU and 2-core wall time from one measured trial per cell."""
    results, wall = run_sample(quick)
    mean = {c: sum(r["cpu_s"] for r in rs) / len(rs) for c, rs in results.items()}
    out: dict[str, float] = {}
    for ln in LEARNERS:
        for ts in TEAM_SIZES:
            for pr in sorted(PRS, reverse=True):
                out[f"grid.cell.{cell_name(ln, ts, pr)}_cpu_s"] = mean[ln, ts, pr]
            for pr in sorted(PRS, reverse=True):
                rs = results[ln, ts, pr]
                out[f"grid.cell.{cell_name(ln, ts, pr)}_restarts"] = sum(r["restarts"] for r in rs) / len(rs)
    for ln in LEARNERS:
        for ts in TEAM_SIZES:
            out[f"grid.paper.{ln}.{ts}v{ts}_cpu_s"] = GRID_SEEDS * sum(mean[ln, ts, pr] for pr in PRS)
    cpu = GRID_SEEDS * sum(mean.values())
    farm, measured = farm_figures()
    out.update({
        "grid.paper.trials": GRID_SEEDS * len(mean),
        "grid.paper.cpu_s": cpu,
        "grid.paper.wall_s_2cores": farm["fixed_cpu_s"] + cpu / farm["scaling_2_over_1"],
        "grid.farm.measured": 1.0 if measured else 0.0,
        "grid.farm.scaling_2_over_1": farm["scaling_2_over_1"],
        "grid.farm.fixed_cpu_s": farm["fixed_cpu_s"],
        "grid.sample.trials": sum(len(rs) for rs in results.values()),
        "grid.sample.cpu_s": sum(r["cpu_s"] for rs in results.values() for r in rs),
        "grid.sample.wall_s": wall,
        "learner.cmac_model.1v1.s_per_paper_trial": mean["cmac_model", 1, 1.0],
        "learner.cmac_model.3v3.s_per_paper_trial": mean["cmac_model", 3, 1.0],
    })
    return out
