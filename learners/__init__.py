"""The registry of learners and scripted teams (paper sections 3 and 4; docs/reading.md §2, §3).

A new learner is its module (the :class:`~learners.base.Learner` subclass, its settings schema
``Conf`` with every default, range and meaning, and its compiled kernel) and one :data:`LEARNERS`
entry here; this registry is the only list of learners. Everything else derives from the entry:
the command line's ``learner`` choices (Hydra's ``learner=<name>``: the schema with its
defaults, stored in Hydra's ConfigStore by :mod:`orchestration.config`) and settings checks,
each protocol's schedule (an entry names the schedule ``protocol.schedules.<schedule>`` it
trains and tests by; ``default`` unless it needs its own), the report's order, roles and looks
(:func:`order`, :func:`scripted_teams`, :func:`fact_teams`, :func:`baselines`,
:func:`paper_methods`; an entry's ``title``, ``style``, ``own_axis``, ``final_greedy``), which
of the paper's claims judge it (:func:`paper_methods`), the fingerprints and the tests' matrices
over learners.

This module imports no learner (nor numba) until a learner class is asked for, so code that only
needs the names and roles (the report, the MLflow code) stays light; every kernel module imports
:mod:`soccer` first, which decides where the compiled kernels are cached.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from importlib import import_module

KINDS = ("learner", "baseline", "facts")


@dataclass(frozen=True)
class Entry:
    """One ``learner=<name>`` option.

    ``path``: ``"module:Class"`` of its Learner subclass. ``kind``: ``learner`` (learns; a method
    of the paper), ``baseline`` (scripted; the line every learner must beat, shown beside them)
    or ``facts`` (scripted; measures the simulator facts of docs/reading.md §1.12, not shown as a learner).
    ``schedule``: the key of ``protocol.schedules`` giving its training games and test interval.

    The report's: ``title``, its name in prose (the claims' numbers; default ``name``);
    ``style``, the colour and marker of its figure lines (None: a colour of its own, a diamond);
    ``paper``, a method of the paper (the paper's claims about "all methods" include it);
    ``own_axis``, it trains many more games than the others: drawn on their x scale with its
    games on a top axis (the paper's "varying x-axis scalings"); ``final_greedy``, its final test
    is its only greedy one (the tables show its last phases beside the final).
    """

    path: str
    kind: str = "learner"
    schedule: str = "default"
    title: str = ""
    style: tuple[str, str] | None = None
    paper: bool = False
    own_axis: bool = False
    final_greedy: bool = False

    @property
    def scripted(self) -> bool:
        """Never learns: takes a reading's ``sim.*`` keys and ignores its ``learner.*`` keys."""
        return self.kind != "learner"


#: ``learner.name`` -> its entry, in the report's order
LEARNERS: dict[str, Entry] = {
    # paper: 200 games, test every 10
    "cmac_model": Entry("learners.cmac_model:CMACModel", title="CMAC model", style=("tab:blue", "o"), paper=True),
    # paper: 200 games, test every 20; P_max reaches 1 at the last training game
    "cmac_q": Entry("learners.cmac_q:CMACQ", schedule="cmac_q", title="CMAC-Q", style=("tab:orange", "s"),
                    paper=True, final_greedy=True),
    # paper: 1000 games, test every 50
    "pipe": Entry("learners.pipe:PIPE", schedule="pipe", title="PIPE", style=("tab:green", "D"), paper=True,
                  own_axis=True),
    # the CMAC model's schedule
    "random": Entry("learners.scripted:RandomTeam", "baseline", title="random team", style=("0.45", "")),
    "still": Entry("learners.scripted:StillTeam", "facts", "facts"),
    "forward": Entry("learners.scripted:ForwardTeam", "facts", "facts"),
    "handset": Entry("learners.scripted:HandSetTeam", "facts", "facts"),  # the paper's form, set by hand
}


def names(*kinds: str) -> tuple[str, ...]:
    """The registered names (of the given kinds; all if none), in registry order."""
    return tuple(n for n, e in LEARNERS.items() if not kinds or e.kind in kinds)


def order() -> tuple[str, ...]:
    """The learners and baselines in the report's order (its figures' lines, its tables' rows)."""
    return names("learner", "baseline")


def scripted_teams() -> tuple[str, ...]:
    """The scripted teams (baselines and fact teams). (Not ``scripted``: that is the module
    :mod:`learners.scripted`.)"""
    return names("baseline", "facts")


def baselines() -> tuple[str, ...]:
    """The scripted baselines every learning claim must beat (``random``)."""
    return names("baseline")


def fact_teams() -> tuple[str, ...]:
    """The scripted teams that measure simulator facts, not learning."""
    return names("facts")


def paper_methods() -> tuple[str, ...]:
    """The learners that are methods of the paper (its claims about "all methods")."""
    return tuple(n for n in names("learner") if LEARNERS[n].paper)


def title(name: str) -> str:
    """``name``'s name in prose ("CMAC model"); an unregistered name as it is."""
    got = LEARNERS.get(name)
    return got.title or name if got is not None else name


def entry(name: str) -> Entry:
    """The entry of ``name``; ValueError (one line) for an unknown one."""
    if name not in LEARNERS:
        raise ValueError(f"learner: {name!r} is not allowed (allowed: {' | '.join(LEARNERS)})")
    return LEARNERS[name]


def learner_class(name: str):
    """The Learner subclass of ``name``."""
    module, cls = entry(name).path.split(":")
    try:
        return getattr(import_module(module), cls)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"learner: {name!r} is not available ({exc})") from None


def settings(cfg, reading: str | None = None, reading_keys: Collection[str] | None = None):
    """``cfg`` (``learner.*``) as the typed settings object of the learner ``cfg.name``, every key,
    type and range checked (ValueError: one line naming the key and the allowed values).

    ``reading_keys``: the dotted ``learner.*`` keys that the configuration's reading (named
    ``reading``) sets. A scripted team drops those (a reading's learner settings are not for it)
    and, if ``reading_keys`` is None (a worker, after the driver's check), any key it lacks; for a
    learner a key it lacks is an error, naming the reading if the reading set it."""
    from learners.base import UnknownLearnerSetting

    name = str(cfg.name)
    schema = learner_class(name).Conf
    ignore: Collection[str] | bool = ()
    if entry(name).scripted:
        ignore = True if reading_keys is None else reading_keys
    try:
        return schema.typed(cfg, ignore=ignore)
    except UnknownLearnerSetting as exc:
        if reading_keys and exc.key in reading_keys:
            raise UnknownLearnerSetting(exc.key, name, exc.allowed, f" (set by reading {reading!r})") from None
        raise


def make_learner(cfg, match, side, rng, train_games):
    """The learner named ``cfg.name`` (its ``learner.*`` settings) for ``match``'s team size,
    playing ``side`` (0 west)."""
    return learner_class(cfg.name)(settings(cfg), match, side, rng, train_games)
