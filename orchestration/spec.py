"""A trial's settings, checked: the one typed, frozen object a trial runs from (docs/reading.md §4).

The driver checks each composed configuration once (:func:`orchestration.config.validate`)
into a :class:`TrialSpec`; the farm sends it to the Ray workers as it is (it pickles), and
:func:`orchestration.trial.run_trial` builds the match, the opponent and the learner from its
typed parts, checking nothing again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from orchestration.identity import key_of

if TYPE_CHECKING:
    from learners.base import LearnerConf
    from orchestration.config import ScheduleConf
    from soccer.config import SimConf


@dataclass(frozen=True)
class TrialSpec:
    """What one configuration's trials compute, typed and checked.

    ``sim``: the simulator's settings with the protocol's game length applied. ``learner``: the
    learner's typed settings (its schema's object). ``schedule``: its training games and test
    interval. ``identity``: the configuration part of its trial keys
    (:func:`orchestration.identity.identity`, canonical JSON), so a key is a hash away."""

    sim: SimConf
    learner: LearnerConf
    team_size: int
    opponent_pr: float
    schedule: ScheduleConf
    test_games: int
    test_at_start: bool
    protocol: str
    reading: str
    identity: str

    def trial_key(self, seed: int) -> str:
        """The trial key of this configuration and ``seed`` (16 hex digits)."""
        return key_of(self.identity, seed)

    @property
    def side(self) -> int:
        """The learning team's side: 0 west, 1 east."""
        return self.sim.side
