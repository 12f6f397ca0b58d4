"""Shared helpers for the simulator tests: hand-set states and hand-driven steps.

The ``rig`` fixture is the :class:`Rig` class: ``rig(team_size, **sim_overrides)`` builds a
``soccer.Match`` whose players are first parked in fixed far-away slots, so a test only places
the players it is about. (Test modules keep their own constants: conftest is not imported.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import soccer
from soccer import _kernels as K

# Far-away parking slots (corners and the bottom edge), one per player index.
PARKING = [(0.2, 0.2), (0.2, 1.8), (0.6, 0.2), (3.8, 1.8), (3.8, 0.2), (3.4, 0.2)]


class Rig:
    """A Match plus a few setters; every state it builds is set by hand."""

    def __init__(self, team_size: int = 1, **overrides):
        self.m = soccer.Match(team_size, overrides or None)
        self.n = self.m.n
        slots = PARKING if team_size == 3 else [PARKING[0], PARKING[3]]
        for i in range(self.n):
            self.place(i, *slots[i], ori=0.0)
        self.free_ball(2.0, 1.0)

    # ---- setters ---------------------------------------------------------------------
    def place(self, i: int, x: float, y: float, ori: float = 0.0) -> None:
        self.m.pos[i] = (x, y)
        self.m.ori[i] = ori

    def free_ball(self, x: float, y: float, direction: float = 0.0, speed: float = 0.0) -> None:
        self.m.ball[:] = (x, y, direction, speed)
        self.m.ist[K.I_OWNER] = -1

    def give(self, i: int, at: str = "front") -> None:
        """Player i owns the ball, placed by hand where docs/reading.md §1.5 puts it."""
        x, y = self.m.pos[i]
        o = self.m.ori[i]
        if at == "front":
            p = K.named(self.m.params)
            reach = p.player_radius + p.ball_radius
            self.m.ball[:] = (x + reach * math.cos(o), y + reach * math.sin(o), o, 0.0)
        else:
            self.m.ball[:] = (x, y, o, 0.0)
        self.m.ist[K.I_OWNER] = i

    # ---- stepping ----------------------------------------------------------------------
    def u(self, order=None, noise: float = 0.5) -> np.ndarray:
        """Uniforms of one step: players act in ``order`` (default index order); the coin and
        pick columns are unused by hand-given actions; noise 0.5 means a noiseless shot."""
        u = np.zeros((self.n, K.N_U))
        order = list(range(self.n)) if order is None else list(order)
        for rank, i in enumerate(order):
            u[i, K.U_ORDER] = (rank + 0.5) / self.n
        u[:, K.U_COIN] = 0.999
        u[:, K.U_NOISE] = noise
        return u

    def step(self, actions: dict | None = None, order=None, noise: float = 0.5) -> int:
        """One step; ``actions`` maps player index -> action, everyone else idles."""
        acts = np.full(self.n, K.IDLE, np.int64)
        for i, a in (actions or {}).items():
            acts[i] = a
        return self.m.step(acts, self.u(order, noise))

    @property
    def owner(self) -> int:
        return int(self.m.ist[K.I_OWNER])


@pytest.fixture
def rig():
    return Rig
