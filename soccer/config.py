"""The simulator's settings (``sim.*``): the schema with every default, allowed value and
meaning beside its field (docs/reading.md §1, its switches §1.13), and the compiled parameters.

:class:`SimConf` is the whole declaration: Hydra's ``sim=default`` is this schema with its
defaults (stored in Hydra's ConfigStore by :mod:`orchestration.config`), the checks are
:func:`soccer.schema.check`'s, and the kernels' float64 vector is packed from it by the layout
:data:`soccer._kernels.PARAMS` (the kernels read it by name, ``p.friction``). Paper values are
marked "paper"; everything else is our declared default (docs/deviations.md). Every key is
sweepable: ``-m sim.catch=end_of_step,swept``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List

import numpy as np
from omegaconf import DictConfig

from soccer import _kernels as K
from soccer.schema import TEAM_SIZES, Rule, SettingError, check, choice, flag, integer, number, pack, section, setting

__all__ = ["OpponentConf", "SimConf", "TEAM_SIZES", "TeamConf", "check_pr", "check_team_size", "home_positions",
           "sim_conf", "sim_params", "validate_sim"]


@dataclass
class FieldConf:
    length: float = number(4.0, 0, lo_open=True, doc="default: x in [0, length]")
    width: float = number(2.0, 0, lo_open=True, doc="default: y in [0, width]")


def _points(n: int | None) -> Rule:
    what = "one [x, y] point" if n is None else f"{n} [x, y] points"
    return Rule(f"{what} inside the field")  # checked against sim.field by SimConf.validate


@dataclass
class StartConf:
    """Kick-off positions of the west team (the east team mirrored x -> length - x). Lists are
    typed Any: OmegaConf would reject the int 1 where a float is declared."""

    ball: List[Any] = setting([2.0, 1.0], _points(None), "default")
    team1: List[Any] = setting([[0.5, 1.0]], _points(1), "default")
    team3: List[Any] = setting([[0.5, 1.0], [1.4, 0.6], [1.4, 1.4]], _points(3), "default")


@dataclass
class SimConf:
    """``sim.*``: the simulator (docs/reading.md §1)."""

    field: FieldConf = section(FieldConf, "the field")
    goal_width: float = number(0.5, 0, lo_open=True, doc="default: mouth y in [width/2 - 0.25, width/2 + 0.25]")
    player_radius: float = number(0.05, 0, lo_open=True, doc="default, calibrated (docs/reading.md §1.12)")
    ball_radius: float = number(0.05, 0, lo_open=True, doc="default, calibrated (docs/reading.md §1.12)")
    t_end: int = integer(5000, 1, doc="paper: a game is t = 0 .. 5000")
    move_step: float = number(0.025, 0, lo_open=True, doc="paper: go_forward moves 0.025")
    shot_speed: float = number(0.12, 0, lo_open=True, doc="paper: initial ball speed of a shot")
    friction: float = number(0.005, 0, lo_open=True, doc="paper: speed lost per step (a free ball travels at most 1.5)")
    shot_noise_deg: float = number(5.0, 0, 180, doc="paper: shot direction += U[-5, 5] degrees")
    facing_tol_deg: float = number(1.0, 0, 180, doc="default: the good program 'faces' a target within 1 degree")
    catch: str = choice("end_of_step", K.Catch, "when a player gets a free ball (docs/reading.md §1.5)")
    owned_ball: str = choice("front", K.OwnedBall, "where an owned ball sits")
    steal_on_touch: bool = flag(False, "an opponent touching an owned ball takes it")
    mates_block: bool = flag(True, "team-mates collide with each other")
    learner_side: str = choice("west", K.Side, "the side the learning team plays")
    dist_scale: str = choice("diagonal", K.DistScale,
                             "what distances are divided by (speed: by shot_speed)")
    ball_start_direction_deg: float = number(0.0, doc="default: direction a ball at rest has before anyone touched it")
    start: StartConf = section(StartConf, "default kick-off positions")

    @property
    def side(self) -> int:
        """The learning team's side as the kernels number it: 0 west, 1 east."""
        return K.Side[self.learner_side].value

    def validate(self) -> None:
        """Checks across keys: the goal fits the field, the kick-off positions are inside it."""
        if self.goal_width > self.field.width:
            raise SettingError("goal_width", self.goal_width, f"at most sim.field.width = {self.field.width}")

        def point(p) -> bool:
            return (isinstance(p, (list, tuple)) and len(p) == 2
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)
                    and 0 < p[0] < self.field.length and 0 < p[1] < self.field.width)

        for name, n in (("team1", 1), ("team3", 3)):
            pts = getattr(self.start, name)
            if not isinstance(pts, list) or len(pts) != n or not all(point(p) for p in pts):
                raise SettingError(f"start.{name}", pts, _points(n).text)
        if not point(self.start.ball):
            raise SettingError("start.ball", self.start.ball, _points(None).text)


def sim_conf(sim=None) -> SimConf:
    """The typed ``sim`` settings: ``sim`` itself if it is a :class:`SimConf`, else the defaults
    merged with ``sim`` (a ``DictConfig``, a nested dict or dotted keys, with or without
    ``sim.``), checked (ValueError: one line naming the key)."""
    if isinstance(sim, SimConf):
        return sim
    if isinstance(sim, DictConfig):
        return validate_sim(sim)
    nested: dict = {}
    for key, value in dict(sim or {}).items():
        key = key[4:] if key.startswith("sim.") else key
        node = nested
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return validate_sim(nested)


def validate_sim(sim) -> SimConf:
    """``sim`` checked: the typed :class:`SimConf` (ValueError: one line naming the key)."""
    return check(SimConf, sim, "sim.")


@dataclass
class OpponentConf:
    """``opponent.*``: the scripted opponent (paper section 4)."""

    pr: float = number(1.0, 0, 1, doc="Opponent(Pr): a random action with probability pr, else the good program "
                                      "(paper section 4; the paper's grid: pr in {0, 0.25, 0.5, 0.75, 1})")


@dataclass
class TeamConf:
    """``team.*``: the teams."""

    size: int = choice(1, TEAM_SIZES, "players per team (paper: 1 or 3)")


def check_team_size(team_size: int) -> int:
    """``team_size`` checked by :class:`TeamConf` (ValueError: one line, ``team.size: ...``)."""
    return check(TeamConf, {"size": team_size}, "team.").size


def check_pr(pr: float) -> float:
    """``pr`` checked by :class:`OpponentConf` (ValueError: one line, ``opponent.pr: ...``)."""
    return check(OpponentConf, {"pr": pr}, "opponent.").pr


def sim_params(sim) -> np.ndarray:
    """The compiled step's parameter vector, float64 (N_PARAMS,), packed by
    :data:`soccer._kernels.PARAMS` from ``sim`` (a :class:`SimConf`, or settings it checks)."""
    return pack(K.PARAMS, sim_conf(sim))


def home_positions(sim, team_size: int) -> np.ndarray:
    """Kick-off x, y, orientation of the west players, the east players (mirrored), then the
    ball: float64 (2 * team_size + 1, 3), from the typed ``sim`` (:class:`SimConf`). Everyone
    faces the opponent's goal."""
    check_team_size(team_size)
    west = np.asarray(getattr(sim.start, f"team{team_size}"), np.float64)
    L = sim.field.length
    home = np.zeros((2 * team_size + 1, 3), np.float64)
    home[:team_size, :2] = west
    home[team_size : 2 * team_size, 0] = L - west[:, 0]
    home[team_size : 2 * team_size, 1] = west[:, 1]
    home[team_size : 2 * team_size, 2] = math.pi
    home[-1, :2] = sim.start.ball
    home[-1, 2] = math.radians(sim.ball_start_direction_deg) % (2 * math.pi)
    return home
