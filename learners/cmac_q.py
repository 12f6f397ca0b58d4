"""The CMAC-Q(lambda) learner (paper section 4, "Learning with Q(lambda)" and "CMAC Q(lambda)
set-up"; appendix "Q(lambda)-learning"; docs/reading.md §2.3, ``learner=cmac_q``).

Online Peng-Williams Q(lambda) with replacing traces over the filter/cell/action pairs of the
CMAC filters (:func:`learners.filters.make_filters`, n_c = 10 / 11 cells), a per-FCAP learning
rate alpha_c / n^beta, lambda chosen by team size (0.8 for 1 player, 0.5 for 3), gamma = 0.98,
Q = 0 initially, and Max-random exploration whose P_max rises linearly over the training
games. Training game g (0-based) of N uses

    P_max(g) = p_max_start + (p_max_end - p_max_start) * g / (N - 1)        (N > 1)

so the first game plays with 0.7 and the last with 1.0. Test games use "the current
exploration scheme" (paper): the P_max of the most recent training game (p_max_start before
any training), and do not learn.

The update rules, the lazy "fast online Q(lambda)" form and its rescaling, the multi-player
traces and the episode ends are documented in :mod:`learners._cmac_q`, whose compiled
:func:`~learners._cmac_q.play_game` plays a whole game; this class owns the arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from soccer.schema import MISSING

import numpy as np

from learners import _cmac_loop as CL
from learners import _cmac_q as QK
from learners.base import Learner
from learners.filters import CMACConf, make_filters
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.schema import by_team_size, choice, integer, number, pack, per_team
from soccer.sim import Match


def p_max_schedule(game: int, train_games: int, start: float, end: float) -> float:
    """P_max of training game ``game`` (0-based) of ``train_games``: linear from start to end."""
    if train_games <= 1:
        return float(end) if train_games == 1 and game >= 1 else float(start)
    frac = min(max(game / (train_games - 1), 0.0), 1.0)
    return float(start + (end - start) * frac)


@dataclass
class CMACQConf(CMACConf):
    """``learner=cmac_q`` (paper section 4 "CMAC Q(lambda) set-up" and appendix
    "Q(lambda)-learning"; docs/reading.md §2.3; schedule: 200 training games, tests every 20,
    conf/protocol). The YAML key ``lambda`` (a Python keyword) is the field ``lambda_``."""

    name: str = "cmac_q"
    n_c: int = integer(10, 2, "paper: 10 cells (11 for the offset distance/speed filters)")
    alpha_c: float = number(1.0, 0, lo_open=True, doc="paper: initial learning rate alpha_c")
    beta: float = number(0.3, 0, doc="paper: learning rate decay, alpha_n = alpha_c / n^beta (n-th update of an FCAP)")
    lambda_: Any = by_team_size({"team1": 0.8, "team3": 0.5}, number(MISSING, 0, 1),
                                "paper: lambda by team size (0.8 for 1-player teams, 0.5 for 3-player teams)")
    p_max_start: float = number(0.7, 0, 1, doc="paper: Max-random P_max in the first training game ...")
    p_max_end: float = number(1.0, 0, 1, doc="paper: ... rising linearly to 1.0 in the last one (tests use the "
                                              "current value)")
    traces: str = choice("fast", QK.Traces, "ours: fast (lazy fast online Q(lambda), Wiering & "
                         "Schmidhuber 1998) | plain (reference, O(table) per step)")
    rescale_below: float = number(1.0e-6, 0, 1, lo_open=True, hi_open=True,
                                  doc="ours: fast form: fold (gamma lambda)^t into the traces before it falls "
                                      "below this (rounding ~ 1e-16 / this)")
    alpha_table: int = integer(1048576, 1, "ours: alpha_c / n^beta is tabulated for n below this (a speed cache; "
                               "same numbers as computed)")


class CMACQ(Learner):
    """CMAC-Q(lambda) team. Arrays (z filters, C = max cells, A = 4 actions, P = team size):
    ``Q``, ``alpha``, ``nupd`` float64 (z, C, A); traces ``E`` float64 (P, z, C, A),
    ``dl`` float64 (P, z, C), ``Dl`` float64 (P, z); ``atab`` float64 (alpha_table,) tabulated
    rates; ``tstate`` float64 (N_TS,); ``lp`` float64 (N_LP,)."""

    name = "cmac_q"
    Conf = CMACQConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        cfg = self.cfg
        ts = match.team_size
        self.filters = make_filters(ts, cfg.n_c, cfg.filters, SK.distance_unit(match.sim))
        z = self.filters.z
        C = self.filters.max_cells
        A = SK.N_ACTIONS
        self.mode = QK.Traces[cfg.traces].value
        self.lam = float(per_team(cfg.lambda_, ts))
        self.p_max_start = float(cfg.p_max_start)
        self.p_max_end = float(cfg.p_max_end)
        self.lp = pack(QK.LP, cfg, ts, p_max=self.p_max_start)  # P_max: set per game (play)
        self.q_init = float(cfg.q_init)
        # every array of the learner, held as the one structure the kernels take (only ever
        # changed in place)
        self.tables = QK.Tables(Q=np.full((z, C, A), self.q_init), alpha=np.zeros((z, C, A)),
                                nupd=np.zeros((z, C, A)), E=np.zeros((ts, z, C, A)), dl=np.zeros((ts, z, C)),
                                Dl=np.zeros((ts, z)), atab=np.zeros(int(cfg.alpha_table)),
                                tstate=np.zeros(QK.N_TS), lp=self.lp)
        QK.alpha_table(float(cfg.alpha_c), float(cfg.beta), self.tables.atab)
        self.tables.tstate[QK.TS_PHI] = 1.0
        self.filter_table = self.filters.table()
        self.work = CL.Work(np.zeros((ts, z), np.int64), np.zeros((ts, z), np.int64), np.zeros(A))
        self.loaded_p_max: float | None = None  # set by load_policy_state (replays)
        self._no_rec = self._record(0)

    @property
    def Q(self) -> np.ndarray:
        """The action values Q, float64 (z, C, A): filter, cell, action (``self.tables.Q``)."""
        return self.tables.Q

    def _record(self, T: int) -> QK.Record:
        """Buffers of a recorded stream of T steps (T = 0: no recording)."""
        P, z = self.team_size, self.filters.z
        return QK.Record(np.zeros((T + 1 if T else 0, P, z), np.int64), np.zeros((T, P), np.int64), np.zeros(T),
                         np.zeros(T, np.bool_))

    # ---- exploration schedule --------------------------------------------------------------
    def p_max(self, game: int | None = None) -> float:
        """P_max of training game ``game`` (0-based; default: the next one)."""
        g = self.games_trained if game is None else game
        return p_max_schedule(g, self.train_games, self.p_max_start, self.p_max_end)

    def test_p_max(self) -> float:
        """The current exploration rule: the P_max of the latest training game."""
        if self.loaded_p_max is not None:
            return self.loaded_p_max
        if self.games_trained == 0:
            return self.p_max_start
        return self.p_max(self.games_trained - 1)

    # ---- games -----------------------------------------------------------------------------
    def play(self, match: Match, opponent: Scripted, U: np.ndarray, learn: bool, p_max: float,
             record: bool = False, traj: np.ndarray | None = None):
        """One game in compiled code. Returns (goals for, goals against), plus with ``record``
        the stream dict ``cells`` int64 (t_end + 1, P, z), ``actions`` int64 (t_end, P),
        ``rewards`` float64 (t_end,), ``goals`` bool (t_end,)."""
        QK.LP.fields(self.lp).p_max = p_max
        rec = self._record(match.sim.t_end) if record else self._no_rec
        gf, ga = QK.play_game(match.state, match.scratch, match.game(self.side, opponent, U, traj), learn,
                              self.mode, self.filter_table, self.tables, self.work, rec)
        score = (int(gf), int(ga))
        if record:
            return score, rec._asdict()
        return score

    def train_game(self, match, opponent, U):
        score = self.play(match, opponent, U, True, self.p_max())
        self.games_trained += 1
        return score

    def test_game(self, match, opponent, U, traj=None):
        return self.play(match, opponent, U, False, self.test_p_max(), traj=traj)

    def replay(self, stream: dict, mode: int | None = None) -> None:
        """Learn from a recorded stream (as :meth:`play` records it) with the fast or plain form."""
        QK.replay(self.mode if mode is None else mode, QK.Record(**stream), self.tables)

    def reset(self) -> None:
        self.tables.Q.fill(self.q_init)
        for a in (self.tables.alpha, self.tables.nupd, self.tables.E, self.tables.dl, self.tables.Dl, self.tables.tstate):
            a.fill(0.0)
        self.tables.tstate[QK.TS_PHI] = 1.0

    @property
    def rescales(self) -> int:
        """Rescaling events of the fast form so far."""
        return int(self.tables.tstate[QK.TS_RESCALES])

    def policy_state(self):
        """Q and the exploration rule of the test games (alpha and counts for completeness)."""
        return {"Q": self.Q.copy(), "alpha": self.tables.alpha.copy(), "nupd": self.tables.nupd.copy(),
                "p_max": np.array(self.test_p_max())}

    def load_policy_state(self, state):
        self.Q[:] = state["Q"]
        self.tables.alpha[:] = state["alpha"]
        self.tables.nupd[:] = state["nupd"]
        self.loaded_p_max = float(state["p_max"])
