"""Cost of the farm (:mod:`orchestration.farm`): CPU overhead of running trials as Ray tasks
tracked in MLflow, and how the wall time scales with the cores.

The grid (``BASE``): the CMAC model, 1 player, on the paper protocol (200 training games, 20
test phases of 20 games, whole 5000-step games), against ``GRID_PRS`` opponents x ``SEEDS``
seeds: the smallest sweep of the paper's grid a user runs (one configuration's 20 trials, here
split over two opponents so that the queue spans configurations), about 3 minutes of trial CPU.
The farm has a fixed cost of some seconds (starting Ray, importing Ray and MLflow, creating the
store, one interpreter per worker), so a grid of a few seconds of trials measures that fixed
cost rather than the farm; the split into ``driver``/``workers``/``system`` below shows it.
It runs the grid three times, each in a fresh interpreter
(:func:`benchmarks.measure.run_in_subprocess`), then ``plain`` and ``ray2`` once more on the
near-empty ``QUICK_BASE`` grid (for the fixed cost):

* ``plain``: the trials one after another with :func:`orchestration.trial.run_trial` in one
  process, no Ray, no MLflow;
* ``ray2`` / ``ray1``: :func:`orchestration.farm.run_sweep` on a private local Ray with
  ``ray.num_cpus=2`` / ``1``, each with a fresh temporary MLflow SQLite store (the real farm:
  parent and child runs, streamed phases, policy artifacts).

Figures:

* ``farm.plain.cpu_s``: CPU seconds of the plain process, from interpreter start (imports
  included) to the last trial; ``trials_cpu_s`` the trials alone; ``farm.plain.wall_s``: wall
  seconds of its trials.
* ``farm.ray2.cpu_s``: CPU seconds of the ``ray2`` process and every process below it (the
  Ray daemons, the workers, the queue actor), from interpreter start until the sweep returned:
  read from ``/proc`` before Ray shuts down. Split into ``driver_cpu_s`` (our process: Ray and
  MLflow clients, tracking), ``workers_cpu_s`` (the task workers: their imports and the trials)
  and ``system_cpu_s`` (Ray's own daemons and the queue actor).
* ``farm.overhead_cpu_s`` = ray2 - plain, and ``farm.overhead_cpu_pct`` the same in percent of
  plain (target <= 5%). Much of it is a fixed cost (starting Ray, importing Ray and MLflow,
  one interpreter per worker), so it shrinks relative to longer sweeps;
  ``farm.ray2.workers_extra_cpu_pct`` is the task workers' CPU over the plain trials' CPU
  (what each trial costs more in a worker, its share of the workers' start-up included).
* ``farm.fixed_cpu_s``: the farm's fixed cost, ``ray2`` minus ``plain`` on the near-empty
  ``QUICK_BASE`` grid (4 trials of 2 training games and 2 test phases of 2 games, of 100
  steps each): starting Ray's daemons and
  workers, importing Ray and MLflow, creating the store, the workers' imports and numba cache
  loads. ``farm.marginal_overhead_cpu_pct``: what the farm adds beyond that, in percent of the
  grid's trial CPU, ``((ray2 - ray2 on QUICK_BASE) - (plain - plain on QUICK_BASE)) / (plain -
  plain on QUICK_BASE)`` (per-trial MLflow records, streamed phases, Ray's daemons while the
  sweep runs, two trials sharing the machine); ``farm.grid_cpu_s_for_5pct``: the grid's trial
  CPU from which the whole overhead is <= 5% (``100 * fixed / (5 - marginal)``; absent
  if the marginal overhead itself is 5% or more).
* ``farm.ray1.*``: the same CPU figures for the one-worker run, whose trials run one at a time
  like the plain ones (in ``ray2`` two trials share the machine's caches and memory bandwidth,
  which makes each a little slower: part of ``ray2.workers_extra_cpu_pct`` is that, not the
  farm); its Ray daemons run twice as long.
* ``farm.ray2.start_s``: wall seconds to start the local Ray.
* ``farm.ray1.sweep_wall_s``, ``farm.ray2.sweep_wall_s``: wall seconds of ``run_sweep`` after
  Ray is up (``SweepResult.wall_s``); ``farm.scaling_2_over_1`` is their ratio (target >= 1.8
  on 2 cores) and ``farm.scaling_2_over_1_with_start`` the same with Ray's start-up included.

Ray runs its workers at niceness 15, so any other load on the machine slows the Ray runs and
not the plain one: read these figures with the load average of the table's caption. On the
2-core development VM the CPU time of one and the same trial varies by about +-10% from run to
run even on a quiet machine (seed 1 of the paper protocol: 6.4, 8.2, 7.0 s in one process),
which is more than the 5% target itself: compare several runs, not one.
``--quick`` runs only the plain process on a tiny grid (starting Ray takes several seconds);
tests/benchmarks runs the whole measurement (:func:`measure`) on a tiny grid in a slow test.
"""

from __future__ import annotations

import os
import resource
import time

from benchmarks.measure import run_in_subprocess
from benchmarks.registry import at_least, at_most, benchmark

GRID_PRS = (1.0, 0.5)
SEEDS = 10
QUICK_SEEDS = 2
#: the figures of this process's last full (not --quick) farm benchmark, for benchmarks.grid
MEASURED: dict[str, float] = {}
ENV = {"NUMBA_DISABLE_JIT": None}  # the subprocesses run the compiled kernels
BASE = ["protocol=paper", "learner=cmac_model", "team.size=1", f"seeds={SEEDS}"]
QUICK_BASE = ["protocol=smoke", "learner=cmac_model", "team.size=1", "protocol.t_end=100",
              "protocol.schedules.default.train_games=2", "protocol.schedules.default.test_every=1",
              f"seeds={QUICK_SEEDS}"]


def _configs(overrides: list[str], extra: list[str]):
    """The grid's configurations and their checked trial specs."""
    from orchestration.config import compose, validate

    cfgs = [compose(overrides + [f"opponent.pr={pr}"] + extra) for pr in GRID_PRS]
    return cfgs, [validate(c) for c in cfgs]


def _proc_table() -> dict[int, tuple[int, float, str]]:
    """pid -> (parent pid, CPU seconds of the process and its reaped children, name)."""
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:  # gone meanwhile
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        # fields[1] ppid; fields[11:15] utime, stime, cutime, cstime (clock ticks)
        out[int(entry)] = (int(fields[1]), sum(int(x) for x in fields[11:15]) / tick, name)
    return out


def _tree_cpu_s(root: int) -> dict[str, float]:
    """CPU seconds of ``root``'s process tree by role: driver (root), workers, system."""
    table = _proc_table()
    children: dict[int, list[int]] = {}
    for pid, (ppid, _, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    cpu = {"driver": 0.0, "workers": 0.0, "system": 0.0}
    stack = [root]
    while stack:
        pid = stack.pop()
        _, seconds, name = table[pid]
        if pid == root:
            role = "driver"
        elif name.startswith(("ray::IDLE", "ray::_worker_tr")):  # task workers (idle or busy)
            role = "workers"
        else:
            role = "system"
        cpu[role] += seconds
        stack.extend(children.get(pid, []))
    return cpu


# ---- subprocess workers ----------------------------------------------------------------------
def plain_worker(overrides: list[str]) -> dict:
    """The grid's trials one after another in this process (run in a fresh subprocess)."""
    from orchestration.trial import run_trial

    cfgs, specs = _configs(overrides, [])
    t0 = time.perf_counter()
    c0 = time.process_time()
    n = 0
    for c, spec in zip(cfgs, specs):
        for s in range(c.seeds):
            run_trial(spec, c.seed_base + s)
            n += 1
    wall = time.perf_counter() - t0
    trials_cpu = time.process_time() - c0
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return {"trials": n, "cpu_s": ru.ru_utime + ru.ru_stime, "trials_cpu_s": trials_cpu, "wall_s": wall}


def ray_worker(overrides: list[str], num_cpus: int) -> dict:
    """The grid through ``run_sweep`` on a private local Ray with ``num_cpus`` cores and a
    fresh temporary MLflow store (run in a fresh subprocess)."""
    import shutil
    import tempfile

    import ray

    from orchestration.farm import connect_ray, run_sweep

    store = tempfile.mkdtemp(prefix="benchmarks-farm-mlflow-")
    try:
        cfgs, specs = _configs(overrides, [f"ray.num_cpus={num_cpus}", "ray.address=local",
                                    f"mlflow.tracking_uri=sqlite:///{store}/mlflow.db",
                                    "mlflow.experiment=benchmark"])
        t0 = time.perf_counter()
        connect_ray(cfgs[0].ray)
        start = time.perf_counter() - t0
        result = run_sweep(cfgs, specs, progress=False)
        cpu = _tree_cpu_s(os.getpid())  # before shutdown: the workers and daemons still exist
        ray.shutdown()
    finally:
        shutil.rmtree(store, ignore_errors=True)
    if result.failed or result.done != sum(int(c.seeds) for c in cfgs):
        raise RuntimeError(f"sweep: {result.done} done, {result.failed} failed: {result.failures}")
    return {"trials": result.done, "start_s": start, "sweep_wall_s": result.wall_s,
            "max_running": result.max_running, "cpu_s": sum(cpu.values()),
            **{f"{role}_cpu_s": s for role, s in cpu.items()}}


# ---- the benchmark ---------------------------------------------------------------------------
@benchmark("farm", name="sweep", targets={
    "farm.overhead_cpu_pct": at_most(5.0),
    "farm.scaling_2_over_1": at_least(1.8),
})
def farm(*, quick: bool = False) -> dict[str, float]:
    """The farm's CPU overhead (Ray + MLflow vs plain trials) and its 1 -> 2 core scaling."""
    if quick:  # starting a Ray takes several seconds; tests/benchmarks runs measure() on a tiny grid
        return _plain_figures(run_in_subprocess("benchmarks.farm:plain_worker", {"overrides": QUICK_BASE},
                                                env=ENV))
    out = measure(BASE)
    MEASURED.update(out)
    return out


def _plain_figures(plain: dict) -> dict[str, float]:
    return {"farm.trials": plain["trials"], "farm.plain.cpu_s": plain["cpu_s"],
            "farm.plain.trials_cpu_s": plain["trials_cpu_s"], "farm.plain.wall_s": plain["wall_s"]}


def measure(overrides: list[str]) -> dict[str, float]:
    """The whole measurement (module docstring) of the grid ``overrides``: the plain process and
    the two Ray runs on it, then the plain process and ``ray2`` on ``QUICK_BASE``. The
    marginal-overhead figures need the grid's CPU above ``QUICK_BASE``'s (absent otherwise)."""
    env = ENV
    plain = run_in_subprocess("benchmarks.farm:plain_worker", {"overrides": overrides}, env=env)
    out = _plain_figures(plain)
    ray2 = run_in_subprocess("benchmarks.farm:ray_worker", {"overrides": overrides, "num_cpus": 2}, env=env)
    ray1 = run_in_subprocess("benchmarks.farm:ray_worker", {"overrides": overrides, "num_cpus": 1}, env=env)
    # the same two runs on the near-empty QUICK_BASE grid: what the farm costs before any trial
    plain0 = run_in_subprocess("benchmarks.farm:plain_worker", {"overrides": QUICK_BASE}, env=env)
    ray0 = run_in_subprocess("benchmarks.farm:ray_worker", {"overrides": QUICK_BASE, "num_cpus": 2}, env=env)
    fixed = ray0["cpu_s"] - plain0["cpu_s"]
    grid = plain["cpu_s"] - plain0["cpu_s"]
    out.update({
        "farm.ray2.cpu_s": ray2["cpu_s"],
        "farm.ray2.driver_cpu_s": ray2["driver_cpu_s"],
        "farm.ray2.workers_cpu_s": ray2["workers_cpu_s"],
        "farm.ray2.system_cpu_s": ray2["system_cpu_s"],
        "farm.ray2.start_s": ray2["start_s"],
        "farm.ray2.sweep_wall_s": ray2["sweep_wall_s"],
        "farm.ray1.start_s": ray1["start_s"],
        "farm.ray1.sweep_wall_s": ray1["sweep_wall_s"],
        "farm.ray1.cpu_s": ray1["cpu_s"],
        "farm.ray1.driver_cpu_s": ray1["driver_cpu_s"],
        "farm.ray1.workers_cpu_s": ray1["workers_cpu_s"],
        "farm.ray1.system_cpu_s": ray1["system_cpu_s"],
        "farm.ray1.overhead_cpu_pct": 100.0 * (ray1["cpu_s"] - plain["cpu_s"]) / plain["cpu_s"],
        "farm.ray1.workers_extra_cpu_pct": 100.0 * (ray1["workers_cpu_s"] / plain["trials_cpu_s"] - 1.0),
        "farm.overhead_cpu_s": ray2["cpu_s"] - plain["cpu_s"],
        "farm.overhead_cpu_pct": 100.0 * (ray2["cpu_s"] - plain["cpu_s"]) / plain["cpu_s"],
        "farm.ray2.workers_extra_cpu_pct": 100.0 * (ray2["workers_cpu_s"] / plain["trials_cpu_s"] - 1.0),
        "farm.fixed_cpu_s": fixed,
        "farm.scaling_2_over_1": ray1["sweep_wall_s"] / ray2["sweep_wall_s"],
        "farm.scaling_2_over_1_with_start": ((ray1["start_s"] + ray1["sweep_wall_s"])
                                             / (ray2["start_s"] + ray2["sweep_wall_s"])),
    })
    if grid > 0.0:  # else the grid is too small to tell its trials from the fixed cost
        marginal = 100.0 * ((ray2["cpu_s"] - ray0["cpu_s"]) - grid) / grid
        out["farm.marginal_overhead_cpu_pct"] = marginal
        if marginal < 5.0:  # else no grid is big enough
            out["farm.grid_cpu_s_for_5pct"] = 100.0 * fixed / (5.0 - marginal)
    return out
