"""The layout of a player's input vector and actions (paper section 2, docs/reading.md §1.10).

One table of the input components (index, name, kind, range, meaning) for every team size.
Everything that depends on the layout derives from it: the ``Box`` bounds of the envs
(:mod:`soccer.env`, :mod:`soccer.task`), the filter kinds of the CMAC learners
(:func:`learners.filters.component_kinds`), the index lists of the tests, and the observation
tables in the envs' docstrings (:func:`table`). The compiled sensing that fills the vector is
:func:`soccer._kernels.sense_all`; a test checks that the two agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

TWO_PI = 2.0 * math.pi

#: value range of each kind: Booleans are 0.0 / 1.0; distances (÷ ``sim.dist_scale``) and the
#: ball speed (÷ ``sim.shot_speed``) are clipped to [0, 1]; angles are in [0, 2π) relative to
#: the player's orientation (the ball's direction of motion for the goals seen from the ball)
KIND_RANGE = {"bool": (0.0, 1.0), "dist": (0.0, 1.0), "angle": (0.0, TWO_PI)}

#: (name, kind, meaning) of the 14 components every player senses, in index order (docs/reading.md §1.10)
_FIXED = (
    ("has_ball", "bool", "this player owns the ball"),
    ("mate_has_ball", "bool", "a team-mate owns the ball"),
    ("opp_has_ball", "bool", "an opponent owns the ball"),
    ("own_goal_dist", "dist", "own goal: distance"),
    ("own_goal_angle", "angle", "own goal: angle"),
    ("opp_goal_dist", "dist", "opponent goal: distance"),
    ("opp_goal_angle", "angle", "opponent goal: angle"),
    ("ball_dist", "dist", "ball: distance"),
    ("ball_angle", "angle", "ball: angle"),
    ("ball_own_goal_dist", "dist", "own goal from the ball: distance"),
    ("ball_own_goal_angle", "angle", "own goal from the ball: angle to its direction"),
    ("ball_opp_goal_dist", "dist", "opponent goal from the ball: distance"),
    ("ball_opp_goal_angle", "angle", "opponent goal from the ball: angle to its direction"),
    ("ball_speed", "dist", "ball speed"),
)

#: the actions of every player (``Discrete(4)``; docs/reading.md §1.3): (name, meaning)
ACTIONS = (
    ("go_forward", "move sim.move_step along the orientation (with the ball, dribble)"),
    ("turn_to_ball", "face the ball (no-op while owning it)"),
    ("turn_to_goal", "face the opponent goal's centre"),
    ("shoot", "kick the owned ball along the orientation, with noise (no-op without it)"),
)

_ORDINAL = {1: "nearest", 2: "2nd nearest", 3: "3rd nearest"}


@dataclass(frozen=True)
class Component:
    """One input component: its ``index`` in the vector, ``kind`` (bool | dist | angle) and
    value range [``low``, ``high``] (angles stay below ``high``)."""

    index: int
    name: str
    kind: str
    low: float
    high: float
    meaning: str


def _others(team_size: int):
    """(name prefix, meaning prefix) of every other player in sensing order: team-mates first,
    then opponents, each group by distance to the player."""
    groups = (("mate", "team-mate", team_size - 1), ("opp", "opponent", team_size))
    for prefix, what, count in groups:
        for k in range(1, count + 1):
            rank = _ORDINAL.get(k, f"{k}th nearest") if count > 1 else "the"
            yield f"{prefix}{k}", f"{rank} {what}"


@lru_cache(maxsize=None)
def components(team_size: int) -> tuple[Component, ...]:
    """The input components of one player, in vector order: 16 for 1 player, 24 for 3."""
    if int(team_size) < 1:
        raise ValueError(f"team.size: {team_size!r} is not allowed (allowed: an integer >= 1)")
    rows = list(_FIXED)
    for name, who in _others(int(team_size)):
        rows += [(f"{name}_dist", "dist", f"{who}: distance"), (f"{name}_angle", "angle", f"{who}: angle")]
    return tuple(Component(i, name, kind, *KIND_RANGE[kind], meaning) for i, (name, kind, meaning) in enumerate(rows))


def dim(team_size: int) -> int:
    """Length of one player's input vector."""
    return len(components(team_size))


def kinds(team_size: int) -> list[str]:
    """The kind of every component, in vector order."""
    return [c.kind for c in components(team_size)]


def indices(team_size: int, kind: str) -> list[int]:
    """Indices of the components of one kind (bool | dist | angle)."""
    if kind not in KIND_RANGE:
        raise ValueError(f"kind: {kind!r} is not allowed (allowed: {' | '.join(KIND_RANGE)})")
    return [c.index for c in components(team_size) if c.kind == kind]


def bounds(team_size: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of one player's vector: float32 (dim,) each, for a ``gymnasium.spaces.Box``."""
    comps = components(team_size)
    return (np.array([c.low for c in comps], np.float32), np.array([c.high for c in comps], np.float32))


# ---- the docstring tables ---------------------------------------------------------------
OBS_HEADER = ("index", "name", "kind", "low", "high", "players", "meaning")


def fmt_value(x: float) -> str:
    """A range bound as the tables print it: ``0``, ``1``, ``2π``."""
    return "2π" if x == TWO_PI else f"{x:g}"


def _render(header, rows, indent: str) -> str:
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(len(header))]
    line = lambda r: "| " + " | ".join(str(v).ljust(w) for v, w in zip(r, widths)) + " |"  # noqa: E731
    rule = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join(indent + s for s in [line(header), rule, *map(line, rows)])


def observation_rows(team_sizes=(1, 3)) -> list[tuple]:
    """Rows of :func:`table`: a component shared by all ``team_sizes`` (same index, name, kind,
    range and meaning) is one row listing them all; the others get one row per team size."""
    rows: dict[tuple, list[int]] = {}
    for ts in team_sizes:
        for c in components(ts):
            rows.setdefault((c.index, c.name, c.kind, fmt_value(c.low), fmt_value(c.high), c.meaning), []).append(ts)
    # the shared rows first, then each team size's own rows, each in index order
    ordered = sorted(rows.items(), key=lambda kv: (len(kv[1]) < len(team_sizes), kv[1], kv[0][0]))
    return [(*key[:5], ", ".join(map(str, sizes)), key[5]) for key, sizes in ordered]


def table(team_sizes=(1, 3), indent: str = "") -> str:
    """The observation table (one player's vector) as aligned text, every line ``indent``-ed."""
    return _render(OBS_HEADER, observation_rows(team_sizes), indent)


_SCALING = """\
The vector is the player's own view (own goal and opponent goal, not west / east). Distances
are divided by the field diagonal (``sim.dist_scale``) and the ball speed by the shot speed,
both clipped to 1; angles are relative to the player's orientation (to the ball's direction of
motion for the goals seen from the ball), in [0, 2π). Other players come team-mates first, then
opponents, each group nearest first."""


def doc(team_sizes=(1, 3), indent: str = "") -> str:
    """What an env's docstring says about one player's vector: the scaling, then the table."""
    return "\n".join(indent + line for line in _SCALING.splitlines()) + "\n\n" + table(team_sizes, indent)


def action_table(indent: str = "") -> str:
    """The action table (index, name, meaning) as aligned text."""
    return _render(("action", "name", "meaning"), [(i, n, m) for i, (n, m) in enumerate(ACTIONS)], indent)
