"""The table of input components (soccer.observation, docs/reading.md §1.10): it matches that table as
written out by hand here, the compiled sensing, the CMAC filter kinds and the envs' docstrings."""

import math
import pydoc
import re

import numpy as np
import pytest

import soccer
from learners.filters import component_kinds
from soccer import _kernels as K
from soccer import observation as O

TEAM_SIZES = (1, 3)


# ---- the table against docs/reading.md §1.10, written out by hand -----------------------------
@pytest.mark.parametrize("team_size, angles", [
    (1, [4, 6, 8, 10, 12, 15]),
    (3, [4, 6, 8, 10, 12, 15, 17, 19, 21, 23]),
])
def test_kinds_are_spec_section_5(team_size, angles):
    d = 16 if team_size == 1 else 24
    assert O.dim(team_size) == d == K.obs_dim(team_size) == soccer.Match(team_size).obs_dim
    assert O.indices(team_size, "bool") == [0, 1, 2]
    assert O.indices(team_size, "angle") == angles
    # every other component is a distance (13 is the ball speed, also scaled to [0, 1])
    assert O.indices(team_size, "dist") == [i for i in range(3, d) if i not in angles]
    comps = O.components(team_size)
    assert [c.index for c in comps] == list(range(d))
    assert len({c.name for c in comps}) == d
    assert comps[13].name == "ball_speed"
    others = ["opp1"] if team_size == 1 else ["mate1", "mate2", "opp1", "opp2", "opp3"]
    assert [c.name for c in comps[14:]] == [f"{o}_{k}" for o in others for k in ("dist", "angle")]


@pytest.mark.parametrize("team_size", TEAM_SIZES)
def test_bounds_are_the_kinds_ranges(team_size):
    low, high = O.bounds(team_size)
    assert low.dtype == high.dtype == np.float32 and low.shape == (O.dim(team_size),)
    np.testing.assert_array_equal(low, 0.0)
    expected = np.ones(O.dim(team_size), np.float32)
    expected[O.indices(team_size, "angle")] = np.float32(2 * math.pi)
    np.testing.assert_array_equal(high, expected)


@pytest.mark.parametrize("team_size", [1, 2, 3])
def test_cmac_component_kinds_unchanged(team_size):
    # the hand-written list learners/cmac.py had before the table existed
    old = ["bool"] * 3 + ["dist", "angle"] * 5 + ["dist"] + ["dist", "angle"] * (2 * team_size - 1)
    assert component_kinds(team_size) == old == O.kinds(team_size)


def test_bad_arguments_name_the_key():
    with pytest.raises(ValueError, match="team.size"):
        O.components(0)
    with pytest.raises(ValueError, match="kind: 'speed' is not allowed"):
        O.indices(1, "speed")


# ---- the table against the compiled sensing ---------------------------------------------------
@pytest.mark.parametrize("team_size", TEAM_SIZES)
def test_sensed_values_stay_in_their_ranges(team_size):
    """Two random teams for 3000 steps: every component of every player within [low, high]
    (angles below high), Booleans exactly 0 or 1, and each possible Boolean seen both ways."""
    m = soccer.Match(team_size)
    rng = np.random.default_rng(11)
    comps = O.components(team_size)
    low = np.array([c.low for c in comps])
    high = np.array([c.high for c in comps])
    is_angle = np.array([c.kind == "angle" for c in comps])
    bools = O.indices(team_size, "bool")
    seen = np.zeros((len(bools), 2), bool)
    u = m.uniforms(rng)
    for t in range(3000):
        obs = m.observe()
        assert np.all(obs >= low)
        assert np.all(np.where(is_angle, obs < high, obs <= high))
        assert np.all((obs[:, bools] == 0.0) | (obs[:, bools] == 1.0))
        for k, b in enumerate(bools):
            seen[k, 0] |= bool((obs[:, b] == 0).any())
            seen[k, 1] |= bool((obs[:, b] == 1).any())
        m.step(rng.integers(0, K.N_ACTIONS, m.n), u[t])
    # with 1 player there is no team-mate to own the ball
    assert seen.tolist() == [[True, True], [True, team_size > 1], [True, True]]


# ---- the docstring tables are the table ---------------------------------------------------------
ROW = re.compile(r"^\|\s*(\d+)\s*\|\s*(\w+)\s*\|\s*(bool|dist|angle)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|"
                 r"\s*([\d, ]+?)\s*\|\s*(.*?)\s*\|$")
ACTION_ROW = re.compile(r"^\|\s*(\d+)\s*\|\s*(\w+)\s*\|\s*(.*?)\s*\|$")


def _value(text):
    return 2 * math.pi if text == "2π" else float(text)


def _documented(cls):
    """(observation rows per team size, action rows) read back from ``help(cls)``'s text."""
    text = pydoc.render_doc(cls, renderer=pydoc.plaintext)
    obs = {ts: [] for ts in TEAM_SIZES}
    actions = []
    for line in text.splitlines():
        line = re.sub(r"^ \|  ", "", line).strip()  # pydoc prefixes a class's lines with " |  "
        if (m := ROW.match(line)):
            i, name, kind, low, high, sizes, meaning = m.groups()
            for ts in (int(s) for s in sizes.split(",")):
                obs[ts].append((int(i), name, kind, _value(low), _value(high), meaning))
        elif (m := ACTION_ROW.match(line)):
            actions.append((int(m[1]), m[2], m[3]))
    return obs, actions


def _env_classes():
    from soccer.task import SoccerTask

    classes = [SoccerTask]
    try:
        classes.append(soccer.SoccerEnv)
    except ImportError:  # pragma: no cover - PettingZoo is in the test extra
        pass
    return classes


@pytest.mark.parametrize("cls", _env_classes(), ids=lambda c: c.__name__)
def test_env_docstring_tables_match_the_data(cls):
    obs, actions = _documented(cls)
    for ts in TEAM_SIZES:
        want = [(c.index, c.name, c.kind, c.low, c.high, c.meaning) for c in O.components(ts)]
        assert sorted(obs[ts]) == want
    assert actions == [(i, n, m) for i, (n, m) in enumerate(O.ACTIONS)]
    assert [n for n, _ in O.ACTIONS] == ["go_forward", "turn_to_ball", "turn_to_goal", "shoot"]
    assert K.GO_FORWARD == 0 and K.TURN_TO_BALL == 1 and K.TURN_TO_GOAL == 2 and K.SHOOT == 3
