"""The benchmark registry: named functions that each return a flat dict of figures.

A benchmark is a plain function ``f(*, quick: bool) -> dict[str, float]`` registered with
:func:`benchmark`::

    from benchmarks.registry import benchmark, at_most

    @benchmark("learner", name="cmac_model", targets={"learner.cmac_model.ms_per_update": at_most(1.0)})
    def cmac_model(*, quick: bool = False) -> dict[str, float]:
        ...
        return {"learner.cmac_model.ms_per_update": 0.4}

Its id is ``"<group>.<name>"`` (``name`` defaults to the function's name); ``--only PREFIX``
keeps the benchmarks whose id starts with PREFIX, so ``--only sim`` runs every ``sim.*`` one.
Keys are global and flat (``sim.1v1.env_steps_per_s``, ``compile_s.cold``): two benchmarks may
not report the same key. ``quick=True`` asks for a tiny configuration (few games, short runs)
that only checks the machinery; its figures are not meaningful.

Every non-underscore module of the :mod:`benchmarks` package is imported by :func:`discover`,
so a new benchmark is added by dropping a module beside :mod:`benchmarks.sim`.

This module imports only the standard library, so that a subprocess started by
:func:`run_in_subprocess` can time imports of the project from a clean interpreter.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import pkgutil
import platform
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

BenchFunc = Callable[..., Mapping[str, float]]

#: Modules of the package that :func:`discover` never imports (the machinery itself).
_NOT_BENCHMARKS = frozenset({"registry"})


# ---- targets ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Target:
    """A goal for one figure, shown in the table (a benchmark never fails on it)."""

    op: str  # "<=" or ">="
    value: float

    def met(self, x: float) -> bool:
        return x <= self.value if self.op == "<=" else x >= self.value

    def __str__(self) -> str:
        return f"{self.op} {self.value:g}"


def at_most(value: float) -> Target:
    return Target("<=", float(value))


def at_least(value: float) -> Target:
    return Target(">=", float(value))


# ---- registry -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Benchmark:
    group: str
    name: str
    func: BenchFunc
    targets: Mapping[str, Target] = field(default_factory=dict)

    @property
    def id(self) -> str:
        return f"{self.group}.{self.name}"

    @property
    def doc(self) -> str:
        return (self.func.__doc__ or "").strip().splitlines()[0] if self.func.__doc__ else ""


@dataclass
class Report:
    """What :meth:`Registry.run` measured."""

    figures: dict[str, float] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)  # benchmark id -> message
    targets: dict[str, Target] = field(default_factory=dict)  # key -> target
    wall_s: dict[str, float] = field(default_factory=dict)  # benchmark id -> seconds

    def to_json_dict(self, meta: Mapping[str, object] | None = None) -> dict[str, object]:
        """The flat JSON dict: ``meta`` (machine facts, run facts) then every figure."""
        out: dict[str, object] = dict(meta or {})
        out.update({f"run.wall_s.{bid}": round(s, 3) for bid, s in self.wall_s.items()})
        out.update(self.figures)
        return out


class Registry:
    """An ordered collection of benchmarks. :data:`REGISTRY` is the one ``python -m benchmarks``
    runs; tests build their own."""

    def __init__(self) -> None:
        self._items: dict[str, Benchmark] = {}

    def benchmark(self, group: str, *, name: str | None = None,
                  targets: Mapping[str, Target] | None = None) -> Callable[[BenchFunc], BenchFunc]:
        """Decorator registering ``f(*, quick) -> {key: float}`` under ``group.name``."""
        if not group or not isinstance(group, str):
            raise ValueError(f"benchmark group must be a non-empty string, got {group!r}")

        def register(func: BenchFunc) -> BenchFunc:
            b = Benchmark(group, name or func.__name__, func, dict(targets or {}))
            self._items[b.id] = b  # re-registering (a reloaded module) replaces
            return func

        return register

    def __iter__(self):
        return iter(self._items.values())

    def __len__(self) -> int:
        return len(self._items)

    def select(self, only: Iterable[str] | None = None) -> list[Benchmark]:
        """The benchmarks whose id starts with one of ``only`` (all when empty)."""
        prefixes = [p for p in (only or []) if p]
        if not prefixes:
            return list(self)
        chosen = [b for b in self if any(b.id.startswith(p) for p in prefixes)]
        if not chosen:
            known = ", ".join(b.id for b in self) or "none"
            raise ValueError(f"--only {' '.join(prefixes)} matches no benchmark (registered: {known})")
        return chosen

    def run(self, only: Iterable[str] | None = None, *, quick: bool = False,
            progress: Callable[[str], None] | None = None) -> Report:
        """Run the selected benchmarks in registration order. A benchmark that raises or
        returns a bad figure is recorded in ``Report.errors``; the others still run."""
        report = Report()
        for b in self.select(only):
            if progress is not None:
                progress(b.id)
            t0 = time.perf_counter()
            try:
                figures = b.func(quick=quick)
                checked = _check_figures(b, figures, report.figures)
            except Exception as exc:  # noqa: BLE001 - reported, the run goes on
                report.errors[b.id] = "".join(traceback.format_exception_only(exc)).strip()
                if os.environ.get("BENCHMARKS_TRACEBACK"):
                    traceback.print_exc()
                continue
            finally:
                report.wall_s[b.id] = time.perf_counter() - t0
            report.figures.update(checked)
            report.targets.update({k: t for k, t in b.targets.items() if k in checked})
        return report


def _check_figures(b: Benchmark, figures: Mapping[str, float], seen: Mapping[str, float]) -> dict[str, float]:
    if not isinstance(figures, Mapping):
        raise TypeError(f"{b.id} returned {type(figures).__name__}, expected a dict of figures")
    out = {}
    for key, value in figures.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"{b.id} returned a bad key {key!r}")
        if key in seen:
            raise ValueError(f"{b.id} reports {key!r}, which another benchmark already reported")
        if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
            raise TypeError(f"{b.id}: {key} = {value!r} is not a number")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{b.id}: {key} = {value} is not finite")
        out[key] = value
    return out


#: The registry of ``python -m benchmarks``.
REGISTRY = Registry()
#: ``@benchmark("group")`` registers into :data:`REGISTRY`.
benchmark = REGISTRY.benchmark


def discover(package: str = "benchmarks") -> list[str]:
    """Import every benchmark module of ``package`` (names not starting with ``_``)."""
    pkg = importlib.import_module(package)
    names = sorted(m.name for m in pkgutil.iter_modules(pkg.__path__)
                   if not m.name.startswith("_") and m.name not in _NOT_BENCHMARKS)
    for name in names:
        importlib.import_module(f"{package}.{name}")
    return names


# ---- helpers for benchmark modules ---------------------------------------------------------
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
