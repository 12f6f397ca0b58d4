"""Scripted teams that never learn, run through the same protocol as the learners.

Not methods of the paper: ``random`` (uniformly random actions) is the baseline any learning
claim must beat (docs/reading.md §1.11); ``still`` (never moves) and
``forward`` (always goes forward) measure the simulator facts of docs/reading.md §1.12 against the good
program (``opponent.pr=0``) under any rule set. Games run in the simulator's compiled scripted
loop.
"""

from __future__ import annotations

import numpy as np

from learners import _cmac_loop as CL
from learners import _world_model as WM
from learners.base import Learner, LearnerConf
from learners.cmac_model import CMACModelConf
from learners.filters import make_filters
from soccer import _kernels as SK
from soccer.observation import components
from soccer.schema import pack
from soccer.opponents import Opponent, Scripted, forward, still


class ScriptedTeam(Learner):
    """A team playing the scripted policy ``team()``; training games learn nothing."""

    team = staticmethod(lambda: Opponent(1.0))
    #: scripted teams have no settings but ``name``; the registry lets them ignore a reading's
    #: ``learner.*`` keys (they take its ``sim.*`` keys)
    Conf = LearnerConf

    def _play(self, match, opponent, U, traj=None):
        me: Scripted = self.team()
        west, east = (me, opponent) if self.side == 0 else (opponent, me)
        match.play_scripted(west, east, U, traj=traj)
        return match.score_of(self.side)

    def train_game(self, match, opponent, U):
        self.games_trained += 1
        return self._play(match, opponent, U)

    def test_game(self, match, opponent, U, traj=None):
        return self._play(match, opponent, U, traj)

    def reset(self) -> None:
        pass


class RandomTeam(ScriptedTeam):
    name = "random"
    team = staticmethod(lambda: Opponent(1.0))


class StillTeam(ScriptedTeam):
    name = "still"
    team = staticmethod(still)


class ForwardTeam(ScriptedTeam):
    name = "forward"
    team = staticmethod(forward)


class HandSetTeam(ScriptedTeam):
    """A hand-set Q-table in the paper's own form (docs/reading.md §2.5): the mean over the 32 / 48
    single-component filters with n_c = 20 (:func:`learners.filters.make_filters`, the default
    design), greedy, ties at random, non-zero only in three filters' entries:

    * both own-ball filters (``has_ball``): without the ball, turn_to_goal and shoot get -10;
      with it, go_forward and turn_to_ball get -10;
    * the rotated ball-angle filter (cell 0 is [-9, 9) deg): go_forward +1 there, turn_to_ball
      +1 in every other cell;
    * the rotated opponent-goal-angle filter: shoot +1 in cell 0, turn_to_goal +1 elsewhere.

    That is the good program with a 9-degree facing tolerance, written as CMAC Q-values: it shows
    that the paper's representation can express a winning policy, so a CMAC model that does not
    find one fails in learning, not in representing. Played by the CMAC model's compiled game
    loop (:func:`learners._cmac_loop.play_game`, no learning)."""

    name = "handset"
    PENALTY = 10.0
    N_C = 20  # the CMAC model's paper value

    def __init__(self, cfg, match, side, rng, train_games):
        super().__init__(cfg, match, side, rng, train_games)
        self.filters = make_filters(match.team_size, self.N_C, "single")
        index = {c.name: c.index for c in components(match.team_size)}
        z, C = self.filters.z, self.filters.max_cells + 1
        # the CMAC model's paper settings: greedy (P_max = 1), ties at random, Q the mean over all
        # filters; nothing is learned, so the learning parameters are never read
        self.model = WM.new_model(z, C, pack(WM.LP, CMACModelConf(), match.team_size), S=1, P=1)
        Q = self.model.Q
        fwd, ttb, ttg, shoot = SK.GO_FORWARD, SK.TURN_TO_BALL, SK.TURN_TO_GOAL, SK.SHOOT
        for k in (2 * index["has_ball"], 2 * index["has_ball"] + 1):
            Q[k, 0, [ttg, shoot]] = -self.PENALTY
            Q[k, 1, [fwd, ttb]] = -self.PENALTY
        ball, goal = 2 * index["ball_angle"] + 1, 2 * index["opp_goal_angle"] + 1  # the rotated filters
        Q[ball, 0, fwd] = 1.0
        Q[ball, 1:self.N_C, ttb] = 1.0
        Q[goal, 0, shoot] = 1.0
        Q[goal, 1:self.N_C, ttg] = 1.0
        self.filter_table = self.filters.table()
        self.work = CL.Work(np.zeros((match.team_size, z), np.int64), np.zeros((match.team_size, z), np.int64),
                            np.zeros(SK.N_ACTIONS))

    def _play(self, match, opponent, U, traj=None):
        gf, ga, _, _ = CL.play_game(match.state, match.scratch, match.game(self.side, opponent, U, traj), False,
                                    self.filter_table, self.model, self.work, 0)
        return int(gf), int(ga)

    def policy_state(self):
        return {"Q": self.model.Q.copy()}
