"""The match: state arrays owned by Python, stepped by the compiled kernels (paper section 2).

:class:`Match` preallocates every array of one match (the geometry and state of docs/reading.md §1),
exposes the compiled step, sensing and whole-game loops of :mod:`soccer._kernels`. The game
loops (the scripted one here, the learners') take the match as one structure, ``state`` (a
:data:`soccer._kernels.MatchState`) with its work arrays ``scratch`` (a
:data:`soccer._kernels.Scratch`), and one :data:`soccer._kernels.Game` per game
(:meth:`Match.game` builds a learner's); the per-step calls from Python (:meth:`Match.step`,
:meth:`Match.observe`, ``Scripted.act``) pass the arrays themselves, which numba's dispatcher
types fastest (a namedtuple argument costs about 1 us more per call).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from soccer import _kernels as K
from soccer.config import SimConf, check_team_size, home_positions, sim_conf
from soccer.schema import pack


class Match:
    """Arrays of one match between two teams of ``team_size`` players.

    Attributes (all preallocated, float64 unless noted; n = 2 * team_size, west first):
    ``pos`` (n, 2), ``ori`` (n,), ``ball`` (4,) = x, y, direction, speed,
    ``ist`` int64 (4,) = owner, t, west goals, east goals, ``home`` (n + 1, 3),
    ``params`` (N_PARAMS,), ``obs`` (n, obs_dim). ``state`` and ``scratch`` bundle them for
    the kernels (the same arrays: they are only ever changed in place). ``sim``: the typed
    settings (:class:`~soccer.config.SimConf`) the arrays were built from; what a learner needs
    of the simulator it reads there.

    ``sim``: a :class:`~soccer.config.SimConf` (a trial's, checked once by the driver), or
    ``sim.*`` overrides of the defaults (a mapping, checked here), or None (the defaults).
    """

    def __init__(self, team_size: int = 1, sim: SimConf | Mapping | None = None):
        self.team_size = check_team_size(team_size)
        self.sim = sim_conf(sim)
        self.n = 2 * self.team_size
        self.params = pack(K.PARAMS, self.sim)
        self.home = home_positions(self.sim, self.team_size)
        self.t_end = self.sim.t_end
        self.obs_dim = K.obs_dim(self.team_size)
        self.pos = np.zeros((self.n, 2))
        self.ori = np.zeros(self.n)
        self.ball = np.zeros(4)
        self.ist = np.zeros(4, np.int64)
        self.obs = np.zeros((self.n, self.obs_dim))
        self.actions = np.zeros(self.n, np.int64)
        self._order = np.zeros(self.n, np.int64)
        self._sd = np.zeros(self.n)
        self._si = np.zeros(self.n, np.int64)
        self.frame_size = K.frame_size(self.n)
        self.no_trajectory = np.zeros((0, self.frame_size))  # what unrecorded games pass
        self.state = K.MatchState(self.pos, self.ori, self.ball, self.ist, self.home, self.params)
        self.scratch = K.Scratch(self.actions, self._order, self._sd, self._si, self.obs)
        self.reset()

    # ---- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        """A new game: kick-off positions, t = 0, score 0-0."""
        K.reset_game(self.pos, self.ori, self.ball, self.ist, self.home)

    @property
    def t(self) -> int:
        return int(self.ist[K.I_T])

    @property
    def score(self) -> tuple[int, int]:
        return int(self.ist[K.I_WEST]), int(self.ist[K.I_EAST])

    def score_of(self, side: int) -> tuple[int, int]:
        """(goals for, goals against) of the team ``side`` (0 west, 1 east)."""
        west, east = self.score
        return (west, east) if side == 0 else (east, west)

    @property
    def owner(self) -> int:
        return int(self.ist[K.I_OWNER])

    def snapshot(self) -> dict:
        """Copy of the state (``env.snapshot()``, docs/reading.md §5.2)."""
        return {
            "t": self.t,
            "score": self.score,
            "players": self.pos.copy(),
            "orientations": self.ori.copy(),
            "ball": self.ball[:2].copy(),
            "ball_speed": float(self.ball[3]),
            "owner": self.owner,
        }

    def trajectory(self, steps: int | None = None) -> np.ndarray:
        """A trajectory buffer for a recorded game: float64 (t_end, frame_size), NaN-filled."""
        return np.full((self.t_end if steps is None else steps, self.frame_size), np.nan)

    # ---- random draws --------------------------------------------------------------------
    def uniforms(self, rng: np.random.Generator, steps: int | None = None) -> np.ndarray:
        """The uniforms of ``steps`` steps (default a whole game): float64 (steps, n, 4)."""
        return rng.random((self.t_end if steps is None else steps, self.n, K.N_U))

    # ---- stepping ------------------------------------------------------------------------
    def step(self, actions: np.ndarray, u: np.ndarray) -> int:
        """One step with int64 (n,) actions and float64 (n, 4) uniforms; +1/-1/0 goal code."""
        return K.step(self.pos, self.ori, self.ball, self.ist, self.home, self.params,
                      np.asarray(actions, np.int64), u, self._order)

    def observe(self) -> np.ndarray:
        """Every player's observation into ``self.obs`` (n, obs_dim); returns it."""
        K.sense_all(self.pos, self.ori, self.ball, self.ist, self.params, self.obs, self._sd, self._si)
        return self.obs

    def _game(self, U, kinds, prs, side, sensed, traj) -> K.Game:
        first, stop = sensed
        return K.Game(U, (int(kinds[0]), int(kinds[1])), (float(prs[0]), float(prs[1])), int(side),
                      int(first), int(stop), self.no_trajectory if traj is None else traj)

    def game(self, side: int, opponent, U: np.ndarray, traj: np.ndarray | None = None) -> K.Game:
        """A learner's game for its compiled loop: the team ``side`` (0 west, 1 east) is the
        loop's own (its players sense after every step; rewards are its own), the other one
        plays the scripted ``opponent``. U float64 (t_end, n, 4); ``traj``: a
        :meth:`trajectory` to record, or None."""
        kinds, prs = [K.SCRIPT_NONE] * 2, [0.0] * 2
        kinds[1 - side], prs[1 - side] = opponent.kind, opponent.pr
        first = side * self.team_size
        return self._game(U, kinds, prs, side, (first, first + self.team_size), traj)

    def play_scripted(self, west, east, rng, sense: bool = False, traj: np.ndarray | None = None
                      ) -> tuple[int, int]:
        """A whole game of two scripted teams (:mod:`soccer.opponents`) in compiled code.

        ``rng``: a ``numpy.random.Generator`` (the game's uniforms are drawn from it) or the
        uniforms themselves, float64 (t_end, n, 4). With ``sense`` every player senses at the
        kick-off and after every step, into ``obs`` (benchmarks, tests). ``traj``: a
        :meth:`trajectory` to record."""
        U = rng if isinstance(rng, np.ndarray) else self.uniforms(rng)
        game = self._game(U, (west.kind, east.kind), (west.pr, east.pr), 0, (0, self.n if sense else 0), traj)
        K.play_scripted_game(self.state, self.scratch, game)
        return self.score


def play_match(west, east, team_size: int = 1, seed=None, sim=None, games: int = 1) -> np.ndarray:
    """Scores of ``games`` seeded games between two scripted teams: int64 (games, 2)."""
    match = Match(team_size, sim)
    rng = np.random.default_rng(seed)
    return np.array([match.play_scripted(west, east, rng) for _ in range(games)], np.int64)
