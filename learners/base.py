"""The interface every learner implements (paper section 2, "Policy-sharing"), and the typed
settings every learner is configured by (docs/reading.md §5.3).

A learner holds one policy shared by all players of its team. It plays whole games inside
compiled code; the trial (:mod:`orchestration.trial`) only calls these methods per game.

Settings: each learner declares a schema (a dataclass subclass of :class:`LearnerConf`) whose
fields carry their defaults, allowed values and documentation (:func:`~soccer.schema.number`,
:func:`~soccer.schema.choice`, ...); Hydra's ``learner=<name>`` is that schema with its
defaults (stored in Hydra's ConfigStore by :mod:`orchestration.config`). :meth:`LearnerConf.typed`
turns a ``learner.*`` mapping into the typed object by :func:`soccer.schema.check`, the one
check every section of the configuration passes; the kernels' parameter vectors are packed from
it by :func:`soccer.schema.pack`.
"""

from __future__ import annotations

import io
from abc import ABC, abstractmethod
from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from soccer import schema
from soccer.opponents import Scripted
from soccer.schema import MISSING, SettingError, per_team, text  # noqa: F401  (per_team: the learners' helper)
from soccer.sim import Match


class UnknownLearnerSetting(SettingError):
    """A ``learner.*`` key the learner does not have (``key``: dotted, without ``learner.``)."""

    def __init__(self, key: str, learner: str, allowed: list[str], origin: str = ""):
        self.learner, self.keys = learner, list(allowed)
        super().__init__(f"learner.{key}", None, ", ".join(allowed),
                         f"learner {learner!r} has no such setting{origin} (allowed: {', '.join(allowed)})")
        self.key = key


@dataclass
class LearnerConf:
    """The settings every learner has; a learner's schema subclasses it (with its defaults, the
    paper's values)."""

    name: str = text(MISSING, "the learner's name (learners.LEARNERS)")

    @classmethod
    def typed(cls, cfg, ignore: Collection[str] | bool = ()):
        """``cfg`` (a ``learner.*`` mapping) as this schema's object, every key, type and range
        checked (ValueError: one line naming the key and the allowed values); ``cfg`` itself if
        it is one already. ``ignore``: dotted keys to drop although the learner lacks them
        (True: every such key)."""
        if type(cfg) is cls:
            return cfg
        name = str(cfg.get("name", cls.__name__)) if hasattr(cfg, "get") else getattr(cfg, "name", cls.__name__)
        try:
            return schema.check(cls, cfg, ignore=ignore)
        except schema.UnknownSetting as exc:
            raise UnknownLearnerSetting(exc.key, name, exc.keys) from None
        except SettingError as exc:
            raise exc.under("learner.") from None

    def validate(self) -> None:
        """Checks across keys (each key's own range is its field's rule); raise SettingError."""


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
