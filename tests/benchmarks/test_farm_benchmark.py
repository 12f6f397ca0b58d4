"""The farm benchmark's machinery (benchmarks/farm.py): process-tree CPU accounting, and its
plain and Ray workers on a tiny grid. Never asserts on timings."""

import os
import subprocess
import sys
import time

import pytest

from benchmarks import farm as F
from benchmarks.measure import run_in_subprocess


def tree_cpu_with_a_spinning_child() -> dict:
    """This process's tree CPU (``F._tree_cpu_s``) once a child has spun 0.3 s of CPU (run in a
    fresh process: no Ray of the test session among its children)."""
    spin = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.3: pass\ntime.sleep(30)"
    child = subprocess.Popen([sys.executable, "-c", spin])
    try:
        deadline = time.time() + 20
        while F._tree_cpu_s(os.getpid())["system"] < 0.25 and time.time() < deadline:
            time.sleep(0.05)
        return F._tree_cpu_s(os.getpid())
    finally:
        child.kill()
        child.wait()


def test_tree_cpu_counts_live_children():
    cpu = run_in_subprocess("tests.benchmarks.test_farm_benchmark:tree_cpu_with_a_spinning_child")
    assert cpu["system"] >= 0.25  # the child (not a Ray worker) is counted, once
    assert cpu["driver"] > 0 and cpu["workers"] == 0


def test_plain_worker_runs_the_grid():
    out = run_in_subprocess("benchmarks.farm:plain_worker", {"overrides": F.QUICK_BASE})
    assert out["trials"] == len(F.GRID_PRS) * F.QUICK_SEEDS and out["cpu_s"] > 0 and out["wall_s"] > 0


@pytest.mark.slow
def test_ray_worker_runs_the_grid_through_the_farm():
    out = run_in_subprocess("benchmarks.farm:ray_worker", {"overrides": F.QUICK_BASE, "num_cpus": 2})
    assert out["trials"] == len(F.GRID_PRS) * F.QUICK_SEEDS and out["max_running"] >= 1
    assert out["workers_cpu_s"] > 0 and out["system_cpu_s"] > 0 and out["driver_cpu_s"] > 0
    assert out["cpu_s"] == pytest.approx(out["workers_cpu_s"] + out["system_cpu_s"] + out["driver_cpu_s"])


@pytest.mark.slow
def test_the_whole_measurement_runs_on_a_tiny_grid():
    """The full benchmark's code path (plain, ray2 and ray1 on the grid, then plain and ray2 on
    the near-empty grid) on QUICK_BASE itself."""
    import math

    out = F.measure(F.QUICK_BASE)
    for key in ("farm.overhead_cpu_pct", "farm.fixed_cpu_s", "farm.scaling_2_over_1", "farm.ray1.cpu_s",
                "farm.ray2.workers_extra_cpu_pct", "farm.scaling_2_over_1_with_start"):
        assert key in out
    assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in out.values())
    assert out["farm.trials"] == len(F.GRID_PRS) * F.QUICK_SEEDS
