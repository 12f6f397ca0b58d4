"""PettingZoo ParallelEnv over the compiled simulator (paper section 2; docs/reading.md §5.2).

A convenience for other RL code: trials run the compiled game loops directly. Each
``step`` draws the step's uniforms from the env's own ``numpy.random.Generator``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from soccer import _kernels as K
from soccer import observation
from soccer.render import MatchViews, RgbArray, check_render_mode
from soccer.sim import Match


class SoccerEnv(MatchViews, ParallelEnv):
    __doc__ = f"""Two teams of ``team_size`` players; agents ``west_0..``, ``east_0..``.

    ``overrides`` are ``sim.*`` keys (``catch="swept"``, ``field={{"length": 5.0}}``, ...).
    Rewards are +1 / -1 per agent on a goal for / against its team; a game truncates at
    ``t_end`` (5000 steps). ``render_mode="rgb_array"``: ``render()`` returns the current
    frame, uint8 (276, 480, 3), west blue, east red. ``seed`` seeds the step's random draws
    (so does ``reset(seed=...)``).

    Actions (``Discrete(4)`` per agent):

{observation.action_table("    ")}

    Observations (``Box`` float32 (16,) for 1 player, (24,) for 3, per agent), in
    [low, high] of the table (:mod:`soccer.observation`):

{observation.doc((1, 3), "    ")}
    """

    metadata = {"name": "soccer_v0", "render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, team_size: int = 1, seed=None, render_mode: str | None = None, **overrides):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self._match = Match(team_size, overrides or None)
        ts = self._match.team_size
        self.team_size = ts
        self.render_mode = render_mode
        self.possible_agents = [f"west_{i}" for i in range(ts)] + [f"east_{i}" for i in range(ts)]
        self.agents = []
        self._obs_space = spaces.Box(*observation.bounds(ts), dtype=np.float32)
        self._act_space = spaces.Discrete(K.N_ACTIONS)
        self._rng = np.random.default_rng(seed)
        self._u = np.zeros((self._match.n, K.N_U))
        self._frames = RgbArray(self._match.sim, self.team_size) if render_mode else None

    def observation_space(self, agent):
        return self._obs_space

    def action_space(self, agent):
        return self._act_space

    def _observations(self):
        obs = self._match.observe().astype(np.float32)
        # float32 rounding can lift an angle just below 2*pi onto the bound; keep it inside.
        np.minimum(obs, self._obs_space.high, out=obs)
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._match.reset()
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions):
        m = self._match
        acts = np.array([int(actions[a]) for a in self.possible_agents], np.int64)
        self._u[:] = self._match.uniforms(self._rng, 1)[0]
        goal = m.step(acts, self._u)
        ts = self.team_size
        rewards = {a: float(goal if i < ts else -goal) for i, a in enumerate(self.possible_agents)}
        done = m.t >= m.t_end
        obs = self._observations()
        terminations = {a: False for a in self.possible_agents}
        truncations = {a: done for a in self.possible_agents}
        infos = {a: {} for a in self.possible_agents}
        if done:
            self.agents = []
        return obs, rewards, terminations, truncations, infos
