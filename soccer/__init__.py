"""The compiled 2D soccer simulator of Wiering, Salustowicz & Schmidhuber (1999), section 2.

``soccer.Match`` (arrays + compiled step), ``soccer.Opponent`` (the scripted Opponent(Pr)),
``soccer.SoccerEnv`` (PettingZoo ParallelEnv; needs the ``env`` or ``test`` extra), and the
Gymnasium env ``gymnasium.make("soccer/Task-v0", team_size=1, opponent_pr=1.0)``
(``soccer.SoccerTask``, the paper's task; registered here).
"""

from soccer import _numba_cache  # noqa: F401  (first: decides where compiled kernels are cached)
from soccer.opponents import Opponent, forward, still
from soccer.sim import Match, play_match

__all__ = ["Match", "Opponent", "SoccerEnv", "forward", "play_match", "still"]

TASK_ID = "soccer/Task-v0"

try:
    import gymnasium as _gym
except ImportError:  # pragma: no cover - gymnasium is a dependency; kept optional for import
    _gym = None
# the entry point is imported only by gymnasium.make, so ``import soccer`` stays light
if _gym is not None and TASK_ID not in _gym.registry:
    _gym.register(id=TASK_ID, entry_point="soccer.task:SoccerTask")


def __getattr__(name):
    # the envs are imported only when asked for (PettingZoo is optional)
    if name == "SoccerTask":
        from soccer.task import SoccerTask

        return SoccerTask
    if name == "SoccerEnv":
        try:
            from soccer.env import SoccerEnv
        except ImportError as exc:  # pragma: no cover - depends on the install
            raise ImportError("soccer.SoccerEnv needs PettingZoo: pip install -e '.[env]'") from exc
        return SoccerEnv
    raise AttributeError(name)
