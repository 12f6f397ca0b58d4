"""The paper's task as a Gymnasium env (soccer/Task-v0, docs/reading.md §5.2): Gymnasium's
env checker, seeding, games equal to the compiled scripted loop, known outcomes, rendering."""

import copy
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import soccer  # noqa: E402
from soccer import Match, Opponent, forward, observation  # noqa: E402
from soccer import _kernels as K  # noqa: E402
from soccer.task import SoccerTask  # noqa: E402


def make(**kw):
    return gym.make(soccer.TASK_ID, **kw)


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("team_size", [1, 3])
def test_gymnasium_env_checker(team_size, render_mode):
    env = make(team_size=team_size, opponent_pr=0.5, render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker reports problems as warnings: none allowed
        check_env(env.unwrapped)


@pytest.mark.parametrize("team_size", [1, 3])
def test_registered_spaces(team_size):
    assert soccer.TASK_ID == "soccer/Task-v0" and soccer.TASK_ID in gym.registry
    env = make(team_size=team_size)
    assert isinstance(env.unwrapped, SoccerTask) and soccer.SoccerTask is SoccerTask
    assert env.action_space == gym.spaces.MultiDiscrete([4] * team_size)
    d = observation.dim(team_size)
    space = env.observation_space
    assert space.shape == (team_size, d) and space.dtype == np.float32
    low, high = observation.bounds(team_size)
    np.testing.assert_array_equal(space.low, np.tile(low, (team_size, 1)))
    np.testing.assert_array_equal(space.high, np.tile(high, (team_size, 1)))
    obs, info = env.reset(seed=0)
    assert obs.shape == (team_size, d) and info == {"t": 0, "goals_for": 0, "goals_against": 0}


def _episode(seed, team_size=1, steps=None, **kw):
    """(observations, rewards, final info) of an episode with actions from a seeded policy."""
    env = make(team_size=team_size, opponent_pr=1.0, **kw)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed + 100)
    out, rewards, trunc, t = [obs], [], False, 0
    while not trunc and (steps is None or t < steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert not term
        out.append(obs)
        rewards.append(r)
        t += 1
    return np.array(out), np.array(rewards), info


def test_same_seed_same_episode():
    obs, rew, info = _episode(5)
    assert obs.shape == (5001, 1, 16) and info["t"] == 5000  # one whole game, truncated at t_end
    again = _episode(5)
    np.testing.assert_array_equal(obs, again[0])
    np.testing.assert_array_equal(rew, again[1])
    assert info == again[2]
    assert rew.sum() == info["goals_for"] - info["goals_against"]
    assert np.abs(rew).sum() > 0  # random play against Opponent(1) scores now and then
    other = _episode(6, steps=500)[0]
    assert not np.array_equal(obs[:501], other)


def test_same_seed_same_episode_3_players():
    a = _episode(2, team_size=3, steps=1500)
    b = _episode(2, team_size=3, steps=1500)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


def _play(env, policy):
    """Play the episode to its end; returns the rewards' sum and the final info."""
    total, trunc = 0.0, False
    while not trunc:
        _, r, _, trunc, info = env.step(policy())
        total += r
    return total, info


@pytest.mark.parametrize("side", ["west", "east"])
@pytest.mark.parametrize("team_size, pr", [(1, 0.0), (1, 1.0), (3, 0.0), (3, 1.0)])
def test_a_forward_team_plays_the_compiled_scripted_game(team_size, pr, side):
    """A team that always goes forward, stepped through the env, plays exactly the game of the
    compiled scripted loop (soccer.forward() vs Opponent(pr)) on the uniforms the env draws;
    against the good program (pr = 0) that game is the calibration's blocked 0-0 (docs/reading.md §1.12)."""
    env = make(team_size=team_size, opponent_pr=pr, learner_side=side)
    env.reset(seed=3)
    U = Match(team_size).uniforms(copy.deepcopy(env.unwrapped.np_random))  # the env's next draws
    total, info = _play(env, lambda: np.zeros(team_size, np.int64))
    ref = Match(team_size, {"learner_side": side})
    if side == "west":
        goals_for, goals_against = ref.play_scripted(forward(), Opponent(pr), U)
    else:
        goals_against, goals_for = ref.play_scripted(Opponent(pr), forward(), U)
    assert (info["goals_for"], info["goals_against"]) == (goals_for, goals_against)
    assert total == goals_for - goals_against
    np.testing.assert_array_equal(env.unwrapped._match.pos, ref.pos)
    np.testing.assert_array_equal(env.unwrapped._match.ball, ref.ball)
    if pr == 0.0:
        assert (goals_for, goals_against) == (0, 0)


@pytest.mark.parametrize("side", ["west", "east"])
def test_the_good_program_beats_a_random_opponent(side):
    """The learner's team plays the good program (Opponent(0), which draws no random numbers)
    against Opponent(1): the same game as the compiled loop, a clear win (docs/reading.md §1.12:
    17.6-0 a game), rewards summing to the goal difference on either side."""
    env = make(team_size=1, opponent_pr=1.0, learner_side=side)
    env.reset(seed=4)
    U = Match(1).uniforms(copy.deepcopy(env.unwrapped.np_random))
    m = env.unwrapped._match
    me = env.unwrapped.side
    good = Opponent(0.0)
    total, info = _play(env, lambda: good.act(m, me, np.ones((m.n, K.N_U)))[me:me + 1].copy())
    ref = Match(1, {"learner_side": side})
    if side == "west":
        goals_for, goals_against = ref.play_scripted(good, Opponent(1.0), U)
    else:
        goals_against, goals_for = ref.play_scripted(Opponent(1.0), good, U)
    assert (info["goals_for"], info["goals_against"]) == (goals_for, goals_against)
    assert total == goals_for - goals_against
    assert goals_for >= 5 and goals_for > 2 * goals_against


def test_rgb_array_frames():
    env = make(team_size=3, opponent_pr=0.0, render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.dtype == np.uint8 and first.shape == (276, 480, 3)  # the docstring's size
    np.testing.assert_array_equal(env.render(), first)
    u = env.unwrapped
    pitch = u._frames.pitch
    ax = pitch.ball.axes

    def pixel(x, y):  # the frame's pixel at field point (x, y)
        px, py = ax.transData.transform((x, y))
        return env.render()[int(round(first.shape[0] - py)), int(round(px))]

    assert pixel(*u._match.ball[:2]).max() < 60  # the ball is drawn black where it is
    start = u._match.ball[:2].copy()
    for _ in range(300):  # the good program takes the ball and shoots; the learner walks forward
        env.step(np.zeros(3, np.int64))
        if np.linalg.norm(u._match.ball[:2] - start) > 0.3:
            break
    assert np.linalg.norm(u._match.ball[:2] - start) > 0.3
    moved = env.render()
    assert moved.shape == first.shape and not np.array_equal(moved, first)
    assert pixel(*u._match.ball[:2]).max() < 60
    assert pixel(*start).max() > 100  # the ball is not drawn where it was
    env.close()
    plain = make()  # rendering is opt-in
    plain.reset(seed=0)
    assert plain.render() is None


def test_bad_input_names_the_argument():
    # (gymnasium.make itself turns "human" into "rgb_array" plus its HumanRendering wrapper)
    with pytest.raises(ValueError, match="render_mode: 'human' is not allowed"):
        SoccerTask(render_mode="human")
    with pytest.warns(UserWarning, match="not in the possible render_modes"), \
            pytest.raises(ValueError, match="render_mode: 'ansi' is not allowed"):
        make(render_mode="ansi")
    with pytest.raises(ValueError, match="opponent.pr"):
        make(opponent_pr=1.5)
    with pytest.raises(ValueError, match="team.size"):
        make(team_size=2)
    with pytest.raises(ValueError, match="sim.catch"):
        make(catch="sometimes")
    env = make(team_size=3)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: .* is not allowed"):
        env.unwrapped.step([0, 4, 0])
    with pytest.raises(ValueError):
        env.unwrapped.step([0, 1])


def test_step_after_the_game_is_an_error():
    env = make(t_end=3)
    env.reset(seed=0)
    ends = [env.step(np.zeros(1, np.int64))[3] for _ in range(3)]
    assert ends == [False, False, True]
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(np.zeros(1, np.int64))
    env.reset()
    assert env.step(np.zeros(1, np.int64))[4]["t"] == 1


def test_readme_example_runs_as_printed():
    """The README's Python API example, run as written: it prints the info it shows."""
    import contextlib
    import io
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    code = next(b for b in re.findall(r"```python\n(.*?)```", readme, re.S) if soccer.TASK_ID in b)
    shown = re.search(r"print\(info\)\s+# (\{.*\})", code)[1]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert out.getvalue().strip() == shown


@pytest.mark.parametrize("side, index", [("west", 0), ("east", 1)])
def test_the_learners_side_and_its_score(side, index):
    """``sim.learner_side`` as the kernels count sides, and a side's (for, against) of the west-first score."""
    m = Match(1, {"learner_side": side})
    m.ist[K.I_WEST], m.ist[K.I_EAST] = 3, 1
    assert m.sim.side == index
    assert m.score_of(0) == (3, 1) and m.score_of(1) == (1, 3)
