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

The benchmark modules are :data:`MODULES`, imported in that order by :func:`load`: a new
benchmark module is one more name there. Timing helpers (a fresh interpreter, best and median,
the machine's facts) are :mod:`benchmarks.measure`.

This module imports only the standard library, so that a subprocess started by
:func:`benchmarks.measure.run_in_subprocess` can time imports of the project from a clean
interpreter.
"""

from __future__ import annotations

import importlib
import math
import os
import time
import traceback
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

BenchFunc = Callable[..., Mapping[str, float]]

#: The benchmark modules of the package, in the order their figures are shown.
MODULES = ("cmac_model", "cmac_q", "farm", "grid", "pipe", "sim", "sweep")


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


def load() -> tuple[str, ...]:
    """Import the benchmark modules (:data:`MODULES`), which register into :data:`REGISTRY`."""
    for name in MODULES:
        importlib.import_module(f"benchmarks.{name}")
    return MODULES
