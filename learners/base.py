"""The interface every learner implements (paper section 2, "Policy-sharing"), and the typed
settings every learner is configured by (docs/reading.md §5.3).

A learner holds one policy shared by all players of its team. It plays whole games inside
compiled code; the trial (:mod:`orchestration.trial`) only calls these methods per game.

Settings: each learner declares a schema (a dataclass subclass of :class:`LearnerConf`) whose
fields carry their allowed values (:func:`number`, :func:`integer`, :func:`choice`, ...); the
values live in ``conf/learner/<name>.yaml``. :meth:`LearnerConf.typed` turns a ``learner.*``
mapping into the typed object, checking every key, type and range, and raises ValueError with
one line naming the key and the allowed values: the driver calls it before any work starts.
"""

from __future__ import annotations

import dataclasses
import io
import keyword
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import MissingMandatoryValue, ValidationError

from soccer.config import TEAM_SIZES
from soccer.opponents import Scripted
from soccer.sim import Match


def per_team(value, team_size: int):
    """A paper value that depends on the team size: ``{team1: x, team3: y}`` -> x or y."""
    if isinstance(value, (dict, DictConfig)) and f"team{team_size}" in value:
        return value[f"team{team_size}"]
    return value


# ---- allowed values of a setting -------------------------------------------------------------
@dataclass(frozen=True)
class Rule:
    """The allowed values of one setting: ``text`` for the error line, ``ok`` the test."""

    text: str
    ok: Callable[[Any], bool] = lambda value: True


def setting(rule: Rule) -> Any:
    """A schema field without a default (its value is in the conf file) and with its rule."""
    return field(default=MISSING, metadata={"rule": rule})


def is_number(value) -> bool:
    """A finite int or float (not a Boolean)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def number(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False) -> Any:
    """A finite number in [lo, hi] (either end open or absent)."""
    if lo is not None and hi is not None:
        text = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    elif lo is not None:
        text = f"a number {'>' if lo_open else '>='} {lo:g}"
    else:
        text = "a number"

    def ok(v) -> bool:
        return (is_number(v) and (lo is None or (v > lo if lo_open else v >= lo))
                and (hi is None or (v < hi if hi_open else v <= hi)))

    return setting(Rule(text, ok))


def integer(lo: int) -> Any:
    """An integer >= lo."""
    return setting(Rule(f"an integer >= {lo}", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= lo))


def choice(*options: str) -> Any:
    """One of the strings ``options``."""
    return setting(Rule(" | ".join(options), lambda v: v in options))


def flag() -> Any:
    """A Boolean."""
    return setting(Rule("true | false", lambda v: isinstance(v, bool)))


def by_team_size(inner: dataclasses.Field) -> Any:
    """A value allowed by the setting ``inner`` (e.g. ``number(0, 1)``), or one per team size
    ``{team1: ..., team3: ...}`` (a paper value that depends on the team size, read with
    :func:`per_team`)."""
    rule: Rule = inner.metadata["rule"]
    sizes = {f"team{n}" for n in TEAM_SIZES}
    keys = ", ".join(f"team{n}: ..." for n in TEAM_SIZES)

    def ok(v) -> bool:
        if isinstance(v, Mapping):
            return set(v) == sizes and all(rule.ok(x) for x in v.values())
        return rule.ok(v)

    return setting(Rule(f"{rule.text}, or one per team size {{{keys}}}", ok))


def fail(key: str, value, allowed: str) -> None:
    """Raise the one-line error of a bad ``learner.<key>`` value."""
    raise ValueError(f"learner.{key}: {value!r} is not allowed (allowed: {allowed})")


class UnknownSetting(ValueError):
    """A ``learner.*`` key the learner does not have (``key``: dotted, without ``learner.``)."""

    def __init__(self, key: str, learner: str, allowed: list[str], origin: str = ""):
        self.key, self.learner, self.allowed = key, learner, allowed
        super().__init__(f"learner.{key}: learner {learner!r} has no such setting{origin} "
                         f"(allowed: {', '.join(allowed)})")


# YAML keys that are Python keywords (the paper's ``lambda``) are fields with a trailing "_"
def _field_name(key: str) -> str:
    return f"{key}_" if keyword.iskeyword(key) else key


def _key_name(name: str) -> str:
    return name[:-1] if name.endswith("_") and keyword.iskeyword(name[:-1]) else name


def _yaml_key(dotted: str) -> str:
    return ".".join(_key_name(p) for p in dotted.split("."))


def _rule_at(schema: type, dotted: str) -> Rule:
    """The rule of the field at ``dotted`` (field names) of ``schema``."""
    owner: type | None = schema
    parts = dotted.split(".")
    for i, part in enumerate(parts):
        f = next((f for f in dataclasses.fields(owner) if f.name == part), None) if owner else None
        if f is None:
            return Rule("?")
        owner = _nested(f)
        if i == len(parts) - 1:
            if "rule" in f.metadata:
                return f.metadata["rule"]
            return Rule(f"a mapping of {', '.join(_keys(owner))}" if owner else "?")
    return Rule("?")


def _nested(f: dataclasses.Field) -> type | None:
    """The dataclass of a nested-settings field (a ``default_factory`` dataclass), else None."""
    factory = f.default_factory
    return factory if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory) else None


def _keys(schema: type) -> list[str]:
    return [_key_name(f.name) for f in dataclasses.fields(schema)]


def _check_keys(schema: type, data: Mapping, prefix: str, name: str, ignore) -> dict:
    """``data`` with field names for keys; raises UnknownSetting (or drops the keys in
    ``ignore``, or every unknown key if ``ignore is True``)."""
    fields = {f.name: f for f in dataclasses.fields(schema)}
    out = {}
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        f = fields.get(_field_name(str(key)))
        if f is None:
            if ignore is True or dotted in ignore:
                continue
            raise UnknownSetting(dotted, name, _keys(schema))
        sub = _nested(f)
        if sub is not None:
            if not isinstance(value, Mapping):
                fail(dotted, value, f"a mapping of {', '.join(_keys(sub))}")
            value = _check_keys(sub, value, f"{dotted}.", name, ignore)
        out[f.name] = value
    return out


def _check_rules(obj, prefix: str) -> None:
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        dotted = f"{prefix}{_key_name(f.name)}"
        if dataclasses.is_dataclass(value):
            _check_rules(value, f"{dotted}.")
        elif "rule" in f.metadata and not f.metadata["rule"].ok(value):
            fail(dotted, value, f.metadata["rule"].text)


@dataclass
class LearnerConf:
    """The settings every learner has; a learner's schema subclasses it. Fields hold types and
    allowed values only: the values are in ``conf/learner/<name>.yaml``."""

    name: str = setting(Rule("a learner's name (conf/learner/<name>.yaml)"))

    @classmethod
    def typed(cls, cfg, ignore: Collection[str] | bool = ()):
        """``cfg`` (a ``learner.*`` mapping) as this schema's object, every key, type and range
        checked (ValueError: one line naming the key and the allowed values); ``cfg`` itself if
        it is one already. ``ignore``: dotted keys to drop although the learner lacks them
        (True: every such key)."""
        if type(cfg) is cls:
            return cfg
        if isinstance(cfg, DictConfig):
            data = OmegaConf.to_container(cfg, resolve=True)
        else:
            data = dataclasses.asdict(cfg) if dataclasses.is_dataclass(cfg) else dict(cfg)
        data = _check_keys(cls, data, "", str(data.get("name", cls.__name__)), ignore)
        try:
            obj = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), data))
        except MissingMandatoryValue as exc:
            raise ValueError(f"learner.{_yaml_key(str(exc.full_key))}: missing (allowed: "
                             f"{_rule_at(cls, str(exc.full_key)).text})") from None
        except ValidationError as exc:  # a value of the wrong type
            fail(_yaml_key(str(exc.full_key)), exc.value, _rule_at(cls, str(exc.full_key)).text)
        _check_rules(obj, "")
        obj.validate()
        return obj

    def validate(self) -> None:
        """Checks across keys (each key's own range is its field's rule); raise with :func:`fail`."""


class Learner(ABC):
    """One shared team policy.

    ``cfg``: the settings, an object of :attr:`Conf` (or a ``learner.*`` mapping, typed and
    checked here). ``side``: 0 west, 1 east. ``rng``: the learner's own stream (for draws outside games).
    ``restarts``: cumulative count of policy resets (CMAC model's multiple restarts).
    """

    name: str = "?"
    #: the schema of the learner's settings (``learner.*``)
    Conf: type[LearnerConf] = LearnerConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        self.cfg = self.Conf.typed(cfg)
        self.team_size = match.team_size
        self.side = side
        self.rng = rng
        self.train_games = train_games
        self.games_trained = 0
        self.restarts = 0

    @abstractmethod
    def train_game(self, match: Match, opponent: Scripted, U: np.ndarray) -> tuple[int, int]:
        """Play one training game with uniforms U (t_end, n, 4) and learn from it.
        Returns (goals for, goals against) of the learning team."""

    @abstractmethod
    def test_game(self, match: Match, opponent: Scripted, U: np.ndarray, traj: np.ndarray | None = None
                  ) -> tuple[int, int]:
        """Play one test game without learning. Returns (goals for, goals against).
        ``traj``: float64 (t_end, frame size) filled with one frame per step
        (:meth:`soccer.sim.Match.trajectory`), or None."""

    @abstractmethod
    def reset(self) -> None:
        """Forget everything learnt (the policy of a fresh learner)."""

    def policy_state(self) -> dict[str, np.ndarray]:
        """The arrays that define the current test-game policy (for saving and replays)."""
        return {}

    def load_policy_state(self, state: dict[str, np.ndarray]) -> None:
        """Act from now on (in test games) as the policy ``state`` of :meth:`policy_state`."""
        if state:
            raise ValueError(f"learner: {self.name!r} has no policy to load")


def pack_policy(state: dict[str, np.ndarray]) -> bytes:
    """A policy (name -> array) as compressed npz bytes."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **state)
    return buf.getvalue()


def unpack_policy(blob: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(blob)) as z:
        return {k: z[k] for k in z.files}
