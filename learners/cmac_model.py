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

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from learners import _cmac_loop as CL
from learners import _world_model as WM
from learners.base import (Learner, LearnerConf, Rule, by_team_size, choice, flag, integer, number,
                           per_team, setting)
from learners.filters import DESIGNS, make_filters
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.sim import Match


#: the readings the paper leaves open (learner.* keys; docs/reading.md §2.5): allowed values, the
#: first is the project's default
READINGS = {
    "ties": ("random", "first"),
    "combine": ("mean", "tried"),
    "v_untried": ("include", "exclude"),
    "goal": ("terminal", "bootstrap"),
    "last_step": ("transition", "terminal", "drop"),
}
#: restart check: "recent" = the opponent scored in the most recent game (paper); "window" = in any
#: of the last ``no_goal_games`` games
RESTART_RULES = ("recent", "window")


@dataclass
class RestartConf:
    """``learner.restart.*``: the multiple-restarts rule."""

    enabled: bool = flag()
    every: int = integer(1)
    no_goal_games: int = integer(1)
    rule: str = choice(*RESTART_RULES)


@dataclass
class CMACModelConf(LearnerConf):
    """``learner=cmac_model``: the schema of ``conf/learner/cmac_model.yaml`` (the values)."""

    gamma: float = number(0, 1)
    n_c: int = integer(2)
    epsilon: float = number(0, lo_open=True)
    u_max: int = integer(1)
    p_max: float = number(0, 1)
    z_alpha: float = number(0)
    non_pessimistic: Any = by_team_size(flag())
    restart: RestartConf = field(default_factory=RestartConf)
    ties: str = choice(*READINGS["ties"])
    combine: str = choice(*READINGS["combine"])
    v_untried: str = choice(*READINGS["v_untried"])
    goal: str = choice(*READINGS["goal"])
    last_step: str = choice(*READINGS["last_step"])
    q_init: float = number()
    q_floor: float = number(0)
    filters: Any = setting(Rule(" | ".join(DESIGNS) + " | a list of filter specifications"))  # checked by make_filters

    def validate(self) -> None:
        make_filters(3, self.n_c, self.filters)  # its one-line errors (3 players: every component name)


class CMACModel(Learner):
    name = "cmac_model"
    Conf = CMACModelConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        cfg = self.cfg
        ts = match.team_size
        self.filters = make_filters(ts, cfg.n_c, cfg.filters, float(match.params[SK.P_DIST_SCALE]))
        self.q_init = float(cfg.q_init)
        z = self.filters.z
        C = self.filters.max_cells + 1  # + the terminal cell of goal transitions
        A = SK.N_ACTIONS
        self.lp = np.zeros(WM.N_LP)
        self.lp[WM.LP_GAMMA] = cfg.gamma
        self.lp[WM.LP_EPS] = cfg.epsilon
        self.lp[WM.LP_UMAX] = cfg.u_max
        self.lp[WM.LP_NONPESS] = float(bool(per_team(cfg.non_pessimistic, ts)))
        self.lp[WM.LP_Z] = cfg.z_alpha
        self.lp[WM.LP_PMAX] = cfg.p_max
        self.lp[WM.LP_QFLOOR] = cfg.q_floor
        # readings the paper leaves open: each value's index in READINGS is its code
        for key, index in (("ties", WM.LP_TIES), ("combine", WM.LP_COMBINE), ("v_untried", WM.LP_V_UNTRIED),
                           ("goal", WM.LP_GOAL), ("last_step", WM.LP_LAST)):
            self.lp[index] = READINGS[key].index(getattr(cfg, key))
        # every array of the model (Q, V, counts, queue, successor rows), held as the one
        # structure the kernels take; changed in place, but for growing (_play)
        self.model = WM.new_model(z, C, self.lp)
        self._init_values()
        self.layout = self.filters.layout()
        self.work = CL.Work(np.zeros((ts, z), np.int64), np.zeros((ts, z), np.int64), np.zeros(A))
        self.updates = 0
        self.history: list[tuple[int, int]] = []  # (goals for, against) of each training game
        self.restart_every = cfg.restart.every
        self.restart_window = cfg.restart.no_goal_games
        self.restart_enabled = cfg.restart.enabled
        self.restart_rule = cfg.restart.rule

    def __getattr__(self, name):
        """The model's arrays by name (``self.Q`` is ``self.model.Q``, ...)."""
        model = self.__dict__.get("model")
        if model is not None and name in WM.Model._fields:
            return getattr(model, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _init_values(self) -> None:
        """Q = V = q_init (the paper: 0) in every cell but the terminal one (V = 0 there).
        Untried pairs keep their initial Q: the Q-update only touches tried (cell, action)."""
        self.Q.fill(self.q_init)
        self.V.fill(self.q_init)
        self.Q[:, -1, :] = 0.0
        self.V[:, -1] = 0.0

    def _play(self, match: Match, opponent: Scripted, U: np.ndarray, learn: bool,
              traj: np.ndarray | None = None) -> tuple[int, int]:
        game = match.game(self.side, opponent, U, traj)
        t = 0
        while True:
            gf, ga, n, t = CL.play_game(match.state, match.scratch, game, learn, self.layout, self.model, self.work, t)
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
