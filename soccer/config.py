"""Simulator configuration: the ``sim.*`` schema, its validation, and the compiled parameters.

The values live in ``conf/sim/default.yaml`` (docs/reading.md §1, its switches §1.13); this module holds the
schema (types only), the allowed values of every switch, and the translation into the float64
parameter vector read by :mod:`soccer._kernels`.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, List

import numpy as np
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from soccer import _kernels as K



def _conf_dir() -> Path:
    """The folder of the package ``conf`` (the YAML files; package data of the install)."""
    folder = Path(str(importlib.resources.files("conf")))
    if not (folder / "config.yaml").is_file():
        raise ImportError(f"the package 'conf' at {folder} is not soccer-farm's (no config.yaml): "
                          "another package of that name comes first on sys.path")
    return folder


CONF_DIR = _conf_dir()

TEAM_SIZES = (1, 3)

#: allowed values of the string/boolean switches (docs/reading.md §1.13)
SIM_CHOICES = {
    "catch": ("end_of_step", "swept"),
    "owned_ball": ("front", "centre"),
    "learner_side": ("west", "east"),
    "dist_scale": ("diagonal", "length"),
}


@dataclass
class FieldConf:
    length: float = MISSING
    width: float = MISSING


@dataclass
class StartConf:
    # nested lists are typed Any: OmegaConf would reject the int 1 where a float is declared;
    # validate_sim checks that every entry is a number inside the field
    ball: List[Any] = MISSING
    team1: List[Any] = MISSING
    team3: List[Any] = MISSING


@dataclass
class SimConf:
    """Schema of ``sim.*``; the values are in ``conf/sim/default.yaml``."""

    field: FieldConf = dataclasses.field(default_factory=FieldConf)
    goal_width: float = MISSING
    player_radius: float = MISSING
    ball_radius: float = MISSING
    t_end: int = MISSING
    move_step: float = MISSING
    shot_speed: float = MISSING
    friction: float = MISSING
    shot_noise_deg: float = MISSING
    facing_tol_deg: float = MISSING
    catch: str = MISSING
    owned_ball: str = MISSING
    steal_on_touch: bool = MISSING
    mates_block: bool = MISSING
    learner_side: str = MISSING
    dist_scale: str = MISSING
    ball_start_direction_deg: float = MISSING
    start: StartConf = dataclasses.field(default_factory=StartConf)


def _fail(key: str, value: Any, allowed: str) -> None:
    raise ValueError(f"sim.{key}: {value!r} is not allowed (allowed: {allowed})")


def load_sim(overrides: dict | DictConfig | None = None) -> DictConfig:
    """The default ``sim`` config merged with ``overrides`` (nested dict or dotted keys).

    Raises ValueError naming the key for an unknown key or a value of the wrong type."""
    base = OmegaConf.merge(OmegaConf.structured(SimConf), OmegaConf.load(CONF_DIR / "sim" / "default.yaml"))
    if overrides:
        if not isinstance(overrides, DictConfig):
            nested: dict = {}
            for key, value in dict(overrides).items():
                key = key[4:] if key.startswith("sim.") else key
                node = nested
                parts = key.split(".")
                for p in parts[:-1]:
                    node = node.setdefault(p, {})
                node[parts[-1]] = value
            overrides = OmegaConf.create(nested)
        _check_keys(base, overrides, "")
        try:
            base = OmegaConf.merge(base, overrides)
        except Exception as exc:  # omegaconf ValidationError: report one line
            key = getattr(exc, "full_key", "?")
            raise ValueError(f"sim.{key}: {getattr(exc, 'msg', exc)}".splitlines()[0]) from None
    validate_sim(base)
    return base


def _check_keys(base: DictConfig, over: DictConfig, prefix: str) -> None:
    for key in over:
        if key not in base:
            allowed = ", ".join(str(k) for k in base)
            raise ValueError(f"sim.{prefix}{key}: unknown key (allowed: {allowed})")
        if isinstance(base[key], DictConfig) and isinstance(over[key], DictConfig):
            _check_keys(base[key], over[key], f"{prefix}{key}.")


def validate_sim(sim: DictConfig) -> None:
    """Raise ValueError (one line, naming the key and the allowed values) on bad sim values."""
    for key, allowed in SIM_CHOICES.items():
        if sim[key] not in allowed:
            _fail(key, sim[key], " | ".join(allowed))
    for key in ("goal_width", "player_radius", "ball_radius", "move_step", "shot_speed", "friction"):
        if not sim[key] > 0:
            _fail(key, sim[key], "a number > 0")
    for key in ("length", "width"):
        if not sim.field[key] > 0:
            _fail(f"field.{key}", sim.field[key], "a number > 0")
    if sim.goal_width > sim.field.width:
        _fail("goal_width", sim.goal_width, f"at most sim.field.width = {sim.field.width}")
    if sim.t_end < 1:
        _fail("t_end", sim.t_end, "an integer >= 1")
    for key in ("shot_noise_deg", "facing_tol_deg"):
        if not 0 <= sim[key] <= 180:
            _fail(key, sim[key], "degrees in [0, 180]")
    def point(p) -> bool:
        return (isinstance(p, (list, tuple, ListConfig)) and len(p) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)
                and 0 < p[0] < sim.field.length and 0 < p[1] < sim.field.width)

    for name, n in (("team1", 1), ("team3", 3)):
        pts = sim.start[name]
        if not isinstance(pts, (list, tuple, ListConfig)) or len(pts) != n or not all(point(p) for p in pts):
            _fail(f"start.{name}", OmegaConf.to_container(pts) if isinstance(pts, ListConfig) else pts,
                  f"{n} [x, y] points inside the field")
    if not point(sim.start.ball):
        _fail("start.ball", OmegaConf.to_container(sim.start.ball), "one [x, y] point inside the field")


def check_team_size(team_size: int) -> int:
    if team_size not in TEAM_SIZES:
        raise ValueError(f"team.size: {team_size!r} is not allowed (allowed: 1 | 3)")
    return int(team_size)


def check_pr(pr: float) -> float:
    try:
        value = float(pr)
    except (TypeError, ValueError):
        value = math.nan
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"opponent.pr: {pr!r} is not allowed (allowed: a number in [0, 1])")
    return value


def sim_params(sim: DictConfig) -> np.ndarray:
    """The compiled step's parameter vector, float64 (N_PARAMS,)."""
    p = np.zeros(K.N_PARAMS, np.float64)
    p[K.P_LENGTH] = sim.field.length
    p[K.P_WIDTH] = sim.field.width
    p[K.P_GOAL_WIDTH] = sim.goal_width
    p[K.P_PLAYER_R] = sim.player_radius
    p[K.P_BALL_R] = sim.ball_radius
    p[K.P_MOVE] = sim.move_step
    p[K.P_SHOT_SPEED] = sim.shot_speed
    p[K.P_FRICTION] = sim.friction
    p[K.P_SHOT_NOISE] = math.radians(sim.shot_noise_deg)
    p[K.P_FACING_TOL] = math.radians(sim.facing_tol_deg)
    p[K.P_CATCH] = SIM_CHOICES["catch"].index(sim.catch)
    p[K.P_OWNED] = SIM_CHOICES["owned_ball"].index(sim.owned_ball)
    p[K.P_STEAL] = float(bool(sim.steal_on_touch))
    p[K.P_MATES_BLOCK] = float(bool(sim.mates_block))
    p[K.P_T_END] = sim.t_end
    if sim.dist_scale == "diagonal":
        p[K.P_DIST_SCALE] = math.hypot(sim.field.length, sim.field.width)
    else:
        p[K.P_DIST_SCALE] = sim.field.length
    p[K.P_SPEED_SCALE] = sim.shot_speed
    return p


def home_positions(sim: DictConfig, team_size: int) -> np.ndarray:
    """Kick-off x, y, orientation of the west players, the east players (mirrored), then the
    ball: float64 (2 * team_size + 1, 3). Everyone faces the opponent's goal."""
    check_team_size(team_size)
    west = np.asarray(sim.start[f"team{team_size}"], np.float64)
    L = sim.field.length
    home = np.zeros((2 * team_size + 1, 3), np.float64)
    home[:team_size, :2] = west
    home[team_size : 2 * team_size, 0] = L - west[:, 0]
    home[team_size : 2 * team_size, 1] = west[:, 1]
    home[team_size : 2 * team_size, 2] = math.pi
    home[-1, :2] = sim.start.ball
    home[-1, 2] = math.radians(sim.ball_start_direction_deg) % (2 * math.pi)
    return home
