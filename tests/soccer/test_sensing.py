"""Sensory input (docs/reading.md §1.10), checked component by component from hand-set states.

Index order: 0-2 owns / team-mate owns / opponent owns; 3,4 own goal; 5,6 opponent goal;
7,8 ball; 9,10 own goal seen from the ball; 11,12 opponent goal seen from the ball; 13 ball
speed; 14.. other players, team-mates first then opponents, each group by distance.
Distances / field diagonal, speed / 0.12, angles in [0, 2 pi) relative to the orientation
(the player's; the ball's direction of motion for 9-12).
"""

import math

import numpy as np
import pytest

import soccer
from soccer import observation

PI = math.pi
D = math.sqrt(4.0**2 + 2.0**2)  # field diagonal
GO, TO_BALL, TO_GOAL, SHOOT = 0, 1, 2, 3


def _assert_obs(got, expected):
    assert got.shape == (len(expected),)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    team_size = 1 if len(got) == observation.dim(1) else 3
    angles = observation.indices(team_size, "angle")
    assert np.all((got[angles] >= 0.0) & (got[angles] < 2 * PI))


def test_observation_dims():
    assert soccer.Match(1).observe().shape == (2, 16)
    assert soccer.Match(3).observe().shape == (6, 24)


def test_1v1_on_axis_state(rig):
    r = rig(1)
    r.place(0, 1.0, 1.0, PI / 2)  # west, facing north
    r.place(1, 3.0, 1.0, PI)  # east, facing west
    r.free_ball(2.0, 1.0, PI / 4, 0.06)
    obs = r.m.observe()
    _assert_obs(obs[0], [
        0, 0, 0,
        1 / D, PI / 2,  # own goal (0, 1): straight west = 90 deg left of north
        3 / D, 3 * PI / 2,  # opponent goal (4, 1): east
        1 / D, 3 * PI / 2,  # ball (2, 1): east
        2 / D, 3 * PI / 4,  # own goal from the ball, relative to its direction 45 deg
        2 / D, 7 * PI / 4,  # opponent goal from the ball
        0.5,  # 0.06 / 0.12
        2 / D, 3 * PI / 2,  # the opponent at (3, 1)
    ])
    _assert_obs(obs[1], [
        0, 0, 0,
        1 / D, PI,  # own goal is the east one (4, 1): behind
        3 / D, 0.0,  # opponent goal (0, 1): dead ahead (exactly 0, not 2 pi)
        1 / D, 0.0,  # ball ahead
        2 / D, 7 * PI / 4,  # own (east) goal from the ball
        2 / D, 3 * PI / 4,
        0.5,
        2 / D, 0.0,  # the opponent at (1, 1)
    ])


def test_1v1_off_axis_state(rig):
    r = rig(1)
    r.place(0, 1.0, 0.5, PI / 6)
    r.place(1, 3.0, 0.5, PI)
    r.free_ball(2.0, 1.5, 3 * PI / 2, 0.12)  # moving south at full shot speed
    obs = r.m.observe()
    _assert_obs(obs[0], [
        0, 0, 0,
        math.sqrt(1.25) / D, 5 * PI / 6 - math.atan(0.5),  # (0, 1) - (1, 0.5) = (-1, 0.5)
        math.sqrt(9.25) / D, 2 * PI + math.atan(1 / 6) - PI / 6,  # (3, 0.5)
        math.sqrt(2) / D, PI / 12,  # (1, 1): 45 deg - 30 deg
        math.sqrt(4.25) / D, 3 * PI / 2 + math.atan(0.25),  # (-2, -0.5) vs 270 deg
        math.sqrt(4.25) / D, PI / 2 - math.atan(0.25),  # (2, -0.5) vs 270 deg
        1.0,
        2 / D, 11 * PI / 6,  # opponent (2, 0) vs 30 deg
    ])


def test_3v3_orders_team_mates_then_opponents_by_distance(rig):
    r = rig(3)
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 1.0, 1.6, 0.5)  # mate, 0.6 away, to the left
    r.place(2, 1.3, 1.0, 0.5)  # mate, 0.3 away, ahead
    r.place(3, 1.0, 0.2, PI / 2)  # opponent, 0.8 away, to the right
    r.place(4, 0.6, 1.0, PI)  # opponent, 0.4 away, behind
    r.place(5, 1.5, 1.5, PI)  # opponent, sqrt(0.5) away, 45 deg left
    r.free_ball(3.0, 1.0, PI / 2, 0.12)
    obs = r.m.observe()
    _assert_obs(obs[0], [
        0, 0, 0,
        1 / D, PI,
        3 / D, 0.0,
        2 / D, 0.0,
        3 / D, PI / 2,  # own goal from the ball (-3, 0) vs 90 deg
        1 / D, 3 * PI / 2,  # opponent goal from the ball (1, 0) vs 90 deg
        1.0,
        0.3 / D, 0.0,  # mate 2
        0.6 / D, PI / 2,  # mate 1
        0.4 / D, PI,  # opponent 4
        math.sqrt(0.5) / D, PI / 4,  # opponent 5
        0.8 / D, 3 * PI / 2,  # opponent 3
    ])
    # an east player: its mates (4, 5) first, then the west players (0, 2, 1) by distance
    o3 = obs[3]
    np.testing.assert_allclose(
        o3[14::2], np.array([math.sqrt(0.8), math.sqrt(1.94), 0.8, math.sqrt(0.73), 1.4]) / D,
        rtol=0, atol=1e-12)
    assert o3[15 + 2 * 2] == pytest.approx(0.0, abs=1e-12)  # player 0 straight ahead (north)
    assert o3[3] == pytest.approx(math.hypot(3.0, 0.8) / D, abs=1e-12)  # own goal = east
    assert o3[5] == pytest.approx(math.hypot(1.0, 0.8) / D, abs=1e-12)  # opponent goal = west


@pytest.mark.parametrize("team_size", [1, 3])
def test_ownership_booleans(rig, team_size):
    r = rig(team_size)
    ts = team_size
    obs = r.m.observe()
    assert np.all(obs[:, :3] == 0)  # free ball
    r.give(0)
    obs = r.m.observe()
    for i in range(r.n):
        if i == 0:
            assert list(obs[i, :3]) == [1, 0, 0]
        elif i < ts:
            assert list(obs[i, :3]) == [0, 1, 0]
        else:
            assert list(obs[i, :3]) == [0, 0, 1]
    r.give(r.n - 1)  # an east player owns it
    obs = r.m.observe()
    for i in range(r.n):
        if i == r.n - 1:
            assert list(obs[i, :3]) == [1, 0, 0]
        elif i >= ts:
            assert list(obs[i, :3]) == [0, 1, 0]
        else:
            assert list(obs[i, :3]) == [0, 0, 1]


def test_dist_scale_length_divides_by_field_length(rig):
    for scale, overrides in ((D, {}), (4.0, {"dist_scale": "length"})):
        r = rig(1, **overrides)
        r.place(0, 1.0, 1.0, 0.0)
        r.place(1, 3.0, 1.5, PI)
        r.free_ball(2.0, 1.0)
        o = r.m.observe()[0]
        assert o[3] == pytest.approx(1.0 / scale, abs=1e-12)
        assert o[5] == pytest.approx(3.0 / scale, abs=1e-12)
        assert o[7] == pytest.approx(1.0 / scale, abs=1e-12)
        assert o[14] == pytest.approx(math.hypot(2.0, 0.5) / scale, abs=1e-12)
        assert o[4] == pytest.approx(PI, abs=1e-12)  # angles are unchanged


def test_ball_direction_at_rest_and_when_owned(rig):
    """A ball at rest keeps its last direction; an owned ball has its owner's."""
    r = rig(1)
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 3.0, 0.3, PI)
    r.free_ball(2.0, 1.4, PI / 2 + 0.2, 0.01)  # slow ball, rolling north-west
    r.step()
    r.step()
    assert r.m.ball[3] == 0.0 and r.m.ball[2] == PI / 2 + 0.2
    o = r.m.observe()[0]
    bx, by = r.m.ball[:2]
    assert o[10] == pytest.approx((math.atan2(1.0 - by, 0.0 - bx) - (PI / 2 + 0.2)) % (2 * PI), abs=1e-12)
    # player 0 picks it up: the ball now points where its owner does
    r.place(0, bx - 0.12, by, 0.0)
    r.step({0: GO})
    assert r.owner == 0 and r.m.ball[2] == r.m.ori[0] == 0.0
    r.step({0: TO_GOAL})
    assert r.m.ball[2] == r.m.ori[0]
    o = r.m.observe()[0]
    # ball, owner and goal centre are in line: the goal is dead ahead of the ball
    assert min(o[12], 2 * PI - o[12]) == pytest.approx(0.0, abs=1e-12)
