"""The CMAC model learner (paper section 3; appendices "Prioritized Sweeping" and
"Non-Pessimistic Value Functions"; SPEC section 2, ``learner=cmac_model``).

An independent world model per filter (transition counts and reward sums between the
filter's cells), Q-values by "Our Prioritized Sweeping" after every learning player's action,
non-pessimistic probabilities for 3-player teams, and multiple restarts: every
``restart.every`` training games, if the team has not scored for ``restart.no_goal_games``
games and the opponent scored in the most recent one, all Q-functions and models are reset.
The compiled parts are in :mod:`learners._cmac`; this class owns the arrays.
"""

from __future__ import annotations

import numpy as np
from omegaconf import DictConfig

from learners import _cmac as CK
from learners.base import Learner, per_team
from learners.cmac import make_filters
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.sim import Match


#: the readings of issue 9 (learner.* keys): allowed values, the first is the project's default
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


def reading_code(cfg: DictConfig, key: str) -> int:
    value = str(cfg[key])
    if value not in READINGS[key]:
        raise ValueError(f"learner.{key}: {value!r} is not allowed (allowed: {' | '.join(READINGS[key])})")
    return READINGS[key].index(value)


class CMACModel(Learner):
    name = "cmac_model"

    def __init__(self, cfg: DictConfig, match: Match, side: int, rng: np.random.Generator,
                 train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        ts = match.team_size
        self.filters = make_filters(ts, int(cfg.n_c), str(cfg.filters))
        self.q_init = float(cfg.q_init)
        z = self.filters.z
        C = self.filters.max_cells + 1  # + the terminal cell of goal transitions
        A = SK.N_ACTIONS
        self.lp = np.zeros(CK.N_LP)
        self.lp[CK.LP_GAMMA] = cfg.gamma
        self.lp[CK.LP_EPS] = cfg.epsilon
        self.lp[CK.LP_UMAX] = cfg.u_max
        self.lp[CK.LP_NONPESS] = float(bool(per_team(cfg.non_pessimistic, ts)))
        self.lp[CK.LP_Z] = cfg.z_alpha
        self.lp[CK.LP_PMAX] = cfg.p_max
        # readings the paper leaves open (issue 9): each value's index in READINGS is its code
        for key, index in (("ties", CK.LP_TIES), ("combine", CK.LP_COMBINE), ("v_untried", CK.LP_V_UNTRIED),
                           ("goal", CK.LP_GOAL), ("last_step", CK.LP_LAST)):
            self.lp[index] = reading_code(cfg, key)
        # every array of the model (Q, V, counts, queue, sweep caches), held as the one
        # structure the kernels take; only ever changed in place
        self.model = CK.new_model(z, C, self.lp)
        self._init_values()
        self.layout = CK.Layout(self.filters.comp, self.filters.kind, self.filters.n_c)
        self.work = CK.Work(np.zeros((ts, z), np.int64), np.zeros((ts, z), np.int64), np.zeros(A))
        self.updates = 0
        self.history: list[tuple[int, int]] = []  # (goals for, against) of each training game
        self.restart_every = int(cfg.restart.every)
        self.restart_window = int(cfg.restart.no_goal_games)
        self.restart_enabled = bool(cfg.restart.enabled)
        self.restart_rule = str(cfg.restart.rule)
        if self.restart_rule not in RESTART_RULES:
            raise ValueError(f"learner.restart.rule: {self.restart_rule!r} is not allowed "
                             f"(allowed: {' | '.join(RESTART_RULES)})")

    def __getattr__(self, name):
        """The model's arrays by name (``self.Q`` is ``self.model.Q``, ...)."""
        model = self.__dict__.get("model")
        if model is not None and name in CK.Model._fields:
            return getattr(model, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _init_values(self) -> None:
        """Q = V = q_init (the paper: 0) in every cell but the terminal one (V = 0 there).
        Untried pairs keep their initial Q: the Q-update only touches tried (cell, action)."""
        self.Q.fill(self.q_init)
        self.V.fill(self.q_init)
        self.Q[:, -1, :] = 0.0
        self.V[:, -1] = 0.0

    @classmethod
    def check_config(cls, cfg: DictConfig) -> None:
        for key in READINGS:
            reading_code(cfg, key)
        make_filters(1, int(cfg.n_c), str(cfg.filters))  # its one-line errors for learner.n_c / .filters
        if not isinstance(cfg.q_init, (int, float)) or isinstance(cfg.q_init, bool):
            raise ValueError(f"learner.q_init: {cfg.q_init!r} is not allowed (allowed: a number)")
        if str(cfg.restart.rule) not in RESTART_RULES:
            raise ValueError(f"learner.restart.rule: {cfg.restart.rule!r} is not allowed "
                             f"(allowed: {' | '.join(RESTART_RULES)})")

    def _play(self, match: Match, opponent: Scripted, U: np.ndarray, learn: bool,
              traj: np.ndarray | None = None) -> tuple[int, int]:
        gf, ga, n = CK.play_game(match.state, match.scratch, match.game(self.side, opponent, U, traj), learn,
                                 self.layout, self.model, self.work)
        self.updates += n
        return int(gf), int(ga)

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
        for a in (self.Delta, self.n_ia, self.n_iaj, self.r_iaj, self.succ_n, self.pred_n, self.lst, self.wil):
            a.fill(0)
        self._init_values()
        self.hpos.fill(-1)
        self.hsize.fill(0)

    def policy_state(self):
        """Greedy test play needs only the Q-functions (the world model is for learning)."""
        return {"Q": self.Q.copy()}

    def load_policy_state(self, state):
        self.Q[:] = state["Q"]
