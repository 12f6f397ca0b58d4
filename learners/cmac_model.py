"""The CMAC model learner (paper section 3; appendices "Prioritized Sweeping" and
"Non-Pessimistic Value Functions"; docs/reading.md §2.2, ``learner=cmac_model``).

An independent world model per filter (transition counts and reward sums between the
filter's cells), Q-values by "Our Prioritized Sweeping" after every learning player's action,
non-pessimistic probabilities for 3-player teams, and multiple restarts: every
``restart.every`` training games, if the team has not scored for ``restart.no_goal_games``
games and the opponent scored in the most recent one, all Q-functions and models are reset.
The compiled parts are in :mod:`learners._cmac_loop` (the game) and the kernel
modules it imports; this class owns the arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from soccer.schema import MISSING

import numpy as np

from learners import _cmac_loop as CL
from learners import _world_model as WM
from learners.base import Learner
from learners.filters import CMACConf, make_filters
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.schema import by_team_size, choice, flag, integer, number, pack, section
from soccer.sim import Match


@dataclass
class RestartConf:
    """``learner.restart.*``: the multiple-restarts rule (paper)."""

    enabled: bool = flag(True, "paper: multiple restarts")
    every: int = integer(5, 1, "paper: check every 5 training games ...")
    no_goal_games: int = integer(5, 1, "paper: ... whether the team has not scored for 5 successive games")
    rule: str = choice("recent", ("recent", "window"), "paper: ... and the opponent scored in the most recent "
                       "game (recent) | window: in any of them")


@dataclass
class CMACModelConf(CMACConf):
    """``learner=cmac_model`` (paper section 3 and section 4 "CMAC model set-up"; docs/reading.md
    §2.2). The readings the paper leaves open (docs/reading.md §2.5; the fidelity study sweeps
    them) have the project's reading as their first option and default."""

    name: str = "cmac_model"
    n_c: int = integer(20, 2, "paper: 20 cells (21 for the offset distance/speed filters)")
    epsilon: float = number(0.01, 0, lo_open=True, doc="paper: the prioritized sweep's cutoff")
    u_max: int = integer(1000, 1, "paper: at most 1000 updates per sweep")
    p_max: float = number(1.0, 0, 1, doc="paper: greedy (Max-random with P_max = 1)")
    z_alpha: float = number(1.96, 0, doc="paper: z of the non-pessimistic (Wilson) bound")
    non_pessimistic: Any = by_team_size({"team1": False, "team3": True}, flag(MISSING),
                                        "paper: non-pessimistic value functions only for 3-player teams")
    restart: RestartConf = section(RestartConf, "paper: multiple restarts")
    ties: str = choice("random", CL.Ties, "argmax ties: random | first")
    combine: str = choice("mean", CL.Combine,
                          "Q(x, a): mean over all filters (paper) | tried: over the filters that tried (f_k, a)")
    v_untried: str = choice("include", CL.VUntried,
                            "V_k(c) = max over all actions, untried Q = 0 | exclude: over tried actions")
    goal: str = choice("terminal", CL.Goal, "a goal transition: terminal | bootstrap (from the kick-off state)")
    last_step: str = choice("transition", CL.LastStep, "the game's last transition: transition | terminal | drop")
    q_init: float = number(0.0, doc="paper: Q-values are initially zero (untried pairs keep it; > 0 = optimistic)")
    q_floor: float = number(0.0, 0, doc="ours: 0 = exact arithmetic | e.g. 1e-200: |Q| below it stored as 0 "
                                        "(long runs stay out of slow subnormal floats)")


class CMACModel(Learner):
    name = "cmac_model"
    Conf = CMACModelConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        cfg = self.cfg
        ts = match.team_size
        self.filters = make_filters(ts, cfg.n_c, cfg.filters, SK.distance_unit(match.sim))
        self.q_init = float(cfg.q_init)
        z = self.filters.z
        C = self.filters.max_cells + 1  # + the terminal cell of goal transitions
        A = SK.N_ACTIONS
        self.lp = pack(WM.LP, cfg, ts)
        # every array of the model (Q, V, counts, queue, successor rows), held as the one
        # structure the kernels take; changed in place, but for growing (_play)
        self.model = WM.new_model(z, C, self.lp)
        self._init_values()
        self.filter_table = self.filters.table()
        self.work = CL.Work(np.zeros((ts, z), np.int64), np.zeros((ts, z), np.int64), np.zeros(A))
        self.updates = 0
        self.history: list[tuple[int, int]] = []  # (goals for, against) of each training game
        self.restart_every = cfg.restart.every
        self.restart_window = cfg.restart.no_goal_games
        self.restart_enabled = cfg.restart.enabled
        self.restart_rule = cfg.restart.rule

    @property
    def Q(self) -> np.ndarray:
        """The action values Q, float64 (z, C, A): filter, cell (the last: terminal), action (``self.model.Q``)."""
        return self.model.Q

    def _init_values(self) -> None:
        """Q = V = q_init (the paper: 0) in every cell but the terminal one (V = 0 there).
        Untried pairs keep their initial Q: the Q-update only touches tried (cell, action)."""
        self.Q.fill(self.q_init)
        self.model.V.fill(self.q_init)
        self.Q[:, -1, :] = 0.0
        self.model.V[:, -1] = 0.0

    def _play(self, match: Match, opponent: Scripted, U: np.ndarray, learn: bool,
              traj: np.ndarray | None = None) -> tuple[int, int]:
        game = match.game(self.side, opponent, U, traj)
        t = 0
        while True:
            gf, ga, n, t = CL.play_game(match.state, match.scratch, game, learn, self.filter_table, self.model, self.work, t)
            self.updates += n
            if t >= match.t_end:
                return int(gf), int(ga)
            self.model = WM.grown(self.model, self.team_size)  # the model outgrew its rows: resume at t

    def train_game(self, match, opponent, U):
        score = self._play(match, opponent, U, True)
        self.games_trained += 1
        self.history.append(score)
        if self.restart_enabled and self.games_trained % self.restart_every == 0 and self.should_restart(self.history):
            self.reset()
            self.restarts += 1
        return score

    def should_restart(self, history: list[tuple[int, int]]) -> bool:
        """The paper's rule: no goal scored in the last ``no_goal_games`` games and the opponent
        scored in the most recent one."""
        if len(history) < self.restart_window:
            return False
        recent = history[-self.restart_window:]
        conceded = recent[-1][1] > 0 if self.restart_rule == "recent" else any(ga > 0 for _, ga in recent)
        return all(gf == 0 for gf, _ in recent) and conceded

    def test_game(self, match, opponent, U, traj=None):
        return self._play(match, opponent, U, False, traj)

    def reset(self) -> None:
        WM.clear_model(self.model)
        self._init_values()

    def policy_state(self):
        """Greedy test play needs only the Q-functions (the world model is for learning)."""
        return {"Q": self.Q.copy()}

    def load_policy_state(self, state):
        self.Q[:] = state["Q"]
