"""What benchmark modules measure with: a function called in a fresh interpreter (its own
imports and compilation timed), one call's wall time, the best and the median of samples, and
the machine's facts that go beside every figure.

Only the standard library is imported, so that :func:`run_in_subprocess`'s child can time the
project's imports from a clean interpreter.
"""

from __future__ import annotations

import importlib
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Iterable, Mapping

RESULT_MARK = "BENCHMARK-RESULT "


def run_in_subprocess(target: str, kwargs: Mapping[str, object] | None = None, *,
                      env: Mapping[str, str | None] | None = None, timeout: float = 600.0) -> dict:
    """Call ``"package.module:function"(**kwargs)`` in a fresh interpreter; return its dict.

    ``env`` overrides the environment (a ``None`` value removes the variable). The function
    must return a JSON-serialisable dict; the child prints it on a marked stdout line.
    """
    child_env = dict(os.environ)
    for k, v in (env or {}).items():
        if v is None:
            child_env.pop(k, None)
        else:
            child_env[k] = v
    root = str(Path(__file__).resolve().parent.parent)  # so the child finds this checkout
    child_env["PYTHONPATH"] = os.pathsep.join(p for p in (root, child_env.get("PYTHONPATH")) if p)
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks._child", target, json.dumps(dict(kwargs or {}))],
        env=child_env, capture_output=True, text=True, timeout=timeout,
    )
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(RESULT_MARK)]
    if proc.returncode != 0 or not lines:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-15:])
        raise RuntimeError(f"subprocess {target} failed (exit {proc.returncode}):\n{tail}")
    return json.loads(lines[-1][len(RESULT_MARK):])


def timed(fn: Callable[[], object]) -> float:
    """Wall seconds of one call of ``fn``."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def best_and_median(samples: Iterable[float]) -> tuple[float, float]:
    s = sorted(samples)
    if not s:
        raise ValueError("no samples")
    mid = len(s) // 2
    return s[0], (s[mid] if len(s) % 2 else 0.5 * (s[mid - 1] + s[mid]))


# ---- machine facts -------------------------------------------------------------------------
def machine_facts() -> dict[str, object]:
    """Facts about the machine and the run, as flat ``machine.*`` keys."""
    facts: dict[str, object] = {
        "machine.cpus": os.cpu_count() or 0,
        "machine.python": platform.python_version(),
        "machine.implementation": platform.python_implementation(),
        "machine.platform": platform.platform(),
    }
    if hasattr(os, "sched_getaffinity"):
        facts["machine.cpus_usable"] = len(os.sched_getaffinity(0))
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                facts["machine.cpu_model"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        facts["machine.cpu_model"] = platform.processor()
    if hasattr(os, "getloadavg"):
        facts["machine.loadavg_1m"] = round(os.getloadavg()[0], 2)
    for mod in ("numpy", "numba", "llvmlite"):
        try:
            facts[f"machine.{mod}"] = importlib.import_module(mod).__version__
        except Exception:  # noqa: BLE001 - a missing module is a fact too
            facts[f"machine.{mod}"] = None
    for var in ("NUMBA_DISABLE_JIT", "NUMBA_NUM_THREADS", "NUMBA_CACHE_DIR"):
        if os.environ.get(var):
            facts[f"machine.env.{var}"] = os.environ[var]
    return facts
