"""The PettingZoo wrapper (docs/reading.md §5.2)."""

import math

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

import soccer  # noqa: E402
from soccer import observation  # noqa: E402


@pytest.mark.parametrize("team_size", [1, 3])
def test_parallel_api(team_size):
    parallel_api_test(soccer.SoccerEnv(team_size, seed=0), num_cycles=1000)


@pytest.mark.parametrize("team_size", [1, 3])
def test_parallel_seed(team_size):
    """PettingZoo's own determinism check: two envs reset with the same seed, fed the same
    sampled actions, give the same observations, rewards and ends."""
    parallel_seed_test(lambda: soccer.SoccerEnv(team_size), num_cycles=300)


@pytest.mark.parametrize("team_size, dim", [(1, 16), (3, 24)])
def test_spaces_and_agents(team_size, dim):
    env = soccer.SoccerEnv(team_size)
    names = [f"west_{i}" for i in range(team_size)] + [f"east_{i}" for i in range(team_size)]
    assert env.possible_agents == names
    for a in names:
        assert env.observation_space(a).shape == (dim,)
        assert env.action_space(a).n == 4


@pytest.mark.parametrize("team_size", [1, 3])
def test_random_game_observations_in_bounds_rewards_and_truncation(team_size):
    env = soccer.SoccerEnv(team_size, seed=3)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    space = env.observation_space(env.possible_agents[0])
    ts = team_size
    angles = observation.indices(ts, "angle")
    dists = observation.indices(ts, "dist")
    ret = {a: 0.0 for a in env.possible_agents}
    steps = 0
    while env.agents:
        for a, o in obs.items():
            assert space.contains(o), (a, o)
        raw = env._match.obs  # the float64 vector before the float32 cast
        bools = observation.indices(ts, "bool")
        assert np.all((raw[:, bools] == 0) | (raw[:, bools] == 1))
        assert np.all((raw[:, dists] >= 0) & (raw[:, dists] <= 1))
        assert np.all((raw[:, angles] >= 0) & (raw[:, angles] < 2 * math.pi))
        actions = {a: int(rng.integers(4)) for a in env.agents}
        obs, rew, term, trunc, _ = env.step(actions)
        steps += 1
        for a, r in rew.items():
            ret[a] += r
        assert not any(term.values())
    assert steps == 5000 and all(trunc.values())  # truncated exactly at t_end
    snap = env.snapshot()
    west, east = snap["score"]
    assert snap["t"] == 5000
    for i, a in enumerate(env.possible_agents):
        assert ret[a] == (west - east if i < ts else east - west)


def test_snapshot_contract():
    env = soccer.SoccerEnv(3, seed=1)
    env.reset()
    snap = env.snapshot()
    assert set(snap) == {"t", "score", "players", "orientations", "ball", "ball_speed", "owner"}
    assert snap["t"] == 0 and snap["score"] == (0, 0) and snap["owner"] == -1
    assert snap["players"].shape == (6, 2) and snap["orientations"].shape == (6,)
    np.testing.assert_array_equal(snap["ball"], [2.0, 1.0])
    assert snap["ball_speed"] == 0.0


def test_same_seed_same_episode():
    def run(seed):
        env = soccer.SoccerEnv(1, seed=seed)
        obs, _ = env.reset(seed=seed)
        out = []
        for t in range(400):
            obs, *_ = env.step({"west_0": t % 4, "east_0": (t // 3) % 4})
            out.append(np.concatenate([obs["west_0"], obs["east_0"]]))
        return np.array(out)

    np.testing.assert_array_equal(run(5), run(5))
    assert not np.array_equal(run(5), run(6))


def test_env_overrides_are_sim_keys():
    env = soccer.SoccerEnv(1, catch="swept", field={"length": 5.0})
    assert env._match.sim.catch == "swept" and env._match.sim.field.length == 5.0
    with pytest.raises(ValueError, match="sim.catch"):
        soccer.SoccerEnv(1, catch="sometimes")


def test_rgb_array_render():
    env = soccer.SoccerEnv(1, seed=0, render_mode="rgb_array")
    assert "rgb_array" in env.metadata["render_modes"] and env.metadata["render_fps"] > 0
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.shape == (276, 480, 3)  # the docstring's size
    np.testing.assert_array_equal(env.render(), first)  # same state, same frame
    ball = env.snapshot()["ball"]
    for _ in range(200):  # west walks forward into the ball and dribbles it
        env.step({"west_0": 0, "east_0": 1})
    assert not np.array_equal(env.snapshot()["ball"], ball)
    moved = env.render()
    assert moved.shape == first.shape and not np.array_equal(moved, first)
    env.close()
    assert soccer.SoccerEnv(1).render() is None  # no render_mode: nothing drawn
    with pytest.raises(ValueError, match="render_mode: 'human' is not allowed"):
        soccer.SoccerEnv(1, render_mode="human")
