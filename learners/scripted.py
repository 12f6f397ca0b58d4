"""Scripted teams that never learn, run through the same protocol as the learners.

Not methods of the paper: ``random`` (uniformly random actions) is the baseline any learning
claim must beat (SPEC 1.2: 0.92 points against Opponent(1.0)); ``still`` (never moves) and
``forward`` (always goes forward) measure the simulator facts of SPEC 1.1 against the good
program (``opponent.pr=0``) under any rule set. Games run in the simulator's compiled scripted
loop.
"""

from __future__ import annotations

from learners.base import Learner, LearnerConf
from soccer.opponents import Opponent, Scripted, forward, still


class ScriptedTeam(Learner):
    """A team playing the scripted policy ``team()``; training games learn nothing."""

    team = staticmethod(lambda: Opponent(1.0))
    #: scripted teams have no settings but ``name``; the registry lets them ignore a reading's
    #: ``learner.*`` keys (they take its ``sim.*`` keys)
    Conf = LearnerConf

    def _play(self, match, opponent, U, traj=None):
        me: Scripted = self.team()
        if self.side == 0:
            return match.play_scripted(me, opponent, U, traj=traj)
        west, east = match.play_scripted(opponent, me, U, traj=traj)
        return east, west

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
