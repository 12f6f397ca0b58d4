"""The paper's task as a single-agent Gymnasium env (paper section 4 "Task"; docs/reading.md §5.2).

``gymnasium.make("soccer/Task-v0", team_size=1, opponent_pr=1.0)`` (registered on ``import
soccer``): the learner's whole team is the agent, one action per player per step, against the
scripted ``Opponent(pr)``; an episode is one game. A convenience for other RL code: the farm's
trials run the compiled game loops directly. Each step runs the compiled scripted policy and
the compiled step of :class:`soccer.Match` on uniforms drawn from the env's ``np_random``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from soccer import TASK_ID
from soccer import _kernels as K
from soccer import observation
from soccer.opponents import Opponent
from soccer.render import MatchViews, RgbArray, check_render_mode
from soccer.sim import Match


class SoccerTask(MatchViews, gym.Env):
    __doc__ = f"""The learner's team of ``team_size`` players (1 or 3) against ``Opponent(opponent_pr)``.

    ``gymnasium.make("{TASK_ID}", team_size=1, opponent_pr=1.0, render_mode=None, **overrides)``;
    ``overrides`` are ``sim.*`` keys (``catch="swept"``, ``learner_side="east"``, ...). The
    learner's team plays ``sim.learner_side`` (west by default); kick-off at t = 0 is the
    same every episode, all randomness (the order the players act in, shot noise, the
    opponent's random actions) comes from ``np_random`` (``reset(seed=...)``).

    ## Action space

    ``MultiDiscrete([4] * team_size)``: entry i is the action of the team's player i (its
    players in index order, the kick-off positions of ``sim.start``):

{observation.action_table("    ")}

    ## Observation space

    ``Box`` float32 ``(1, 16)`` for 1 player, ``(3, 24)`` for 3: row i is player i's input
    vector, in [low, high] of the table (:mod:`soccer.observation`).

{observation.doc((1, 3), "    ")}

    ## Rewards

    +1 when the learner's team scores, -1 when the opponent scores, else 0. After a goal every
    player and the ball return to the kick-off positions and the game goes on.

    ## Episode end

    Never terminated; truncated after ``sim.t_end`` steps (one 5000-step game).

    ## Info

    ``t`` (steps played), ``goals_for`` and ``goals_against`` (the learner's team's view;
    their difference is the episode's return).

    ## Rendering

    ``render_mode="rgb_array"``: ``render()`` returns the current frame, uint8 (276, 480, 3),
    the learner's team blue, time and score (west : east) on top.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, team_size: int = 1, opponent_pr: float = 1.0, render_mode: str | None = None,
                 **overrides):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self.opponent = Opponent(opponent_pr)
        self._match = m = Match(team_size, overrides or None)
        ts = m.team_size
        self.team_size = ts
        self.side = m.sim.side
        self._team = slice(self.side * ts, (self.side + 1) * ts)
        low, high = observation.bounds(ts)
        self.observation_space = spaces.Box(np.tile(low, (ts, 1)), np.tile(high, (ts, 1)), dtype=np.float32)
        self.action_space = spaces.MultiDiscrete([K.N_ACTIONS] * ts)
        self._frames = RgbArray(self._match.sim, self.team_size, self.side) if render_mode else None

    def _obs(self) -> np.ndarray:
        obs = self._match.observe()[self._team].astype(np.float32)
        np.minimum(obs, self.observation_space.high, out=obs)
        return obs

    def _info(self) -> dict:
        m = self._match
        goals_for, goals_against = m.score_of(self.side)
        return {"t": m.t, "goals_for": goals_for, "goals_against": goals_against}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new game at kick-off: (observation float32 (team_size, dim), info)."""
        super().reset(seed=seed)
        self._match.reset()
        return self._obs(), self._info()

    def step(self, action):
        """One step of the game with the team's actions int (team_size,), each in 0..3:
        (observation, reward, terminated, truncated, info)."""
        m = self._match
        a = np.asarray(action, np.int64).reshape(self.team_size)
        if a.min() < 0 or a.max() >= K.N_ACTIONS:
            raise ValueError(f"action: {action!r} is not allowed (allowed: {self.team_size} integers in 0..3)")
        if m.t >= m.t_end:
            raise RuntimeError("step() after the game ended: call reset()")
        u = self.np_random.random((m.n, K.N_U))
        acts = self.opponent.act(m, 1 - self.side, u)  # the opponent's players' entries of match.actions
        acts[self._team] = a
        goal = m.step(acts, u)
        reward = float(goal if self.side == 0 else -goal)
        return self._obs(), reward, False, m.t >= m.t_end, self._info()
