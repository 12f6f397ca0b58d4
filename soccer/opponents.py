"""Scripted teams: the paper's Opponent(Pr) (section 4, "Task") and two calibration teams.

Each is a small value object naming a compiled policy of :mod:`soccer._kernels`
(``scripted_actions``): the policy itself runs inside compiled game loops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from soccer import _kernels as K
from soccer.config import check_pr


@dataclass(frozen=True)
class Scripted:
    kind: int
    pr: float = 0.0

    def act(self, match, team: int, u: np.ndarray) -> np.ndarray:
        """Write this team's actions for one step into ``match.actions``; returns it."""
        K.scripted_actions(match.pos, match.ori, match.ball, match.ist, match.params,
                           team, self.kind, self.pr, u, match.actions)
        return match.actions


class Opponent(Scripted):
    """Opponent(Pr): each player, each step, a uniformly random action with probability Pr,
    else the good program (turn to the ball / go forward; owning it, turn to goal / shoot)."""

    def __init__(self, pr: float):
        super().__init__(K.SCRIPT_OPPONENT, check_pr(pr))

    def __repr__(self) -> str:
        return f"Opponent({self.pr:g})"


def still() -> Scripted:
    """A team that never moves (it still picks up a ball that reaches it)."""
    return Scripted(K.SCRIPT_STILL)


def forward() -> Scripted:
    """A team that always goes forward."""
    return Scripted(K.SCRIPT_FORWARD)
