"""Each rule switch of docs/reading.md §1.13 changes behaviour as named (hand-set states).

Defaults: sim.catch=end_of_step, sim.owned_ball=front, sim.steal_on_touch=false,
sim.mates_block=true, sim.learner_side=west, sim.dist_scale=diagonal (tested with sensing),
geometry field 4 x 2, goal_width 0.5, radii 0.05.
"""

import math

import numpy as np
import pytest

import soccer
from soccer import _kernels as K

PI = math.pi
GO, TO_BALL, TO_GOAL, SHOOT = 0, 1, 2, 3
SHOT = 0.12


# ---- sim.catch ---------------------------------------------------------------------------
@pytest.mark.parametrize("catch, caught", [("end_of_step", False), ("swept", True)])
def test_catch_swept_catches_a_shot_end_of_step_lets_through(rig, catch, caught):
    r = rig(1, catch=catch)
    r.place(0, 0.9, 1.0, 0.0)
    r.give(0)  # ball at (1.0, 1.0); the noiseless shot ends this step at (1.12, 1.0)
    # the catcher stands midway, 0.09 off the line: 0.108 from both end-of-step ball
    # positions (no contact there) but in contact with the path in between
    r.place(1, 1.06, 1.09, PI)
    assert math.hypot(0.06, 0.09) > 0.1 > 0.09
    r.step({0: SHOOT})
    if caught:
        assert r.owner == 1
        np.testing.assert_allclose(r.m.ball, [1.06 - 0.1, 1.09, PI, 0.0], atol=1e-12)
    else:
        assert r.owner == -1
        np.testing.assert_allclose(r.m.ball, [1.12, 1.0, 0.0, SHOT - 0.005], atol=1e-12)


@pytest.mark.parametrize("catch, caught", [("end_of_step", False), ("swept", True)])
def test_catch_swept_catches_a_rolling_ball(rig, catch, caught):
    r = rig(3, catch=catch)
    r.free_ball(1.5, 1.0, 0.0, SHOT)  # from x = 1.5 to x = 1.62 this step
    r.place(4, 1.56, 0.91, PI)  # 0.09 below the path, midway
    r.step()
    assert r.owner == (4 if caught else -1)
    if not caught:
        assert r.m.ball[0] == pytest.approx(1.62, abs=1e-12)


def test_catch_swept_does_not_let_the_shooter_catch_its_own_shot(rig):
    r = rig(1, catch="swept")
    r.place(0, 0.9, 1.0, 0.0)
    r.give(0)
    r.step({0: SHOOT})
    assert r.owner == -1 and r.m.ball[0] == pytest.approx(1.12, abs=1e-12)


# ---- sim.steal_on_touch -------------------------------------------------------------------
@pytest.mark.parametrize("steal", [False, True])
def test_steal_on_touch_thief_walks_into_the_owned_ball(rig, steal):
    r = rig(1, steal_on_touch=steal)
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0)  # ball at (1.1, 1.0)
    r.place(1, 1.22, 1.0, PI)  # one step brings it to 1.195: 0.095 from the ball
    r.step({1: GO})
    assert r.m.pos[1, 0] == pytest.approx(1.195, abs=1e-12)  # players 0.195 apart: no block
    if steal:
        assert r.owner == 1
        np.testing.assert_allclose(r.m.ball[:2], [1.095, 1.0], atol=1e-12)
    else:
        assert r.owner == 0
        np.testing.assert_allclose(r.m.ball[:2], [1.1, 1.0], atol=1e-12)


@pytest.mark.parametrize("steal", [False, True])
def test_steal_on_touch_owner_carries_the_ball_into_an_opponent(rig, steal):
    r = rig(1, steal_on_touch=steal)
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0)
    r.place(1, 1.22, 1.0, PI)  # standing still; the carried ball reaches 1.125
    # Only the acting player steals: the owner walking the ball into the opponent keeps it
    # this step; the opponent takes it at its own action of the next step.
    r.step({0: GO}, order=[1, 0])
    assert r.owner == 0
    r.step({}, order=[0, 1])
    assert r.owner == (1 if steal else 0)
    if steal:
        # the old owner, touching the ball now in front of the thief, takes it back at its own
        # next action: between two touching players the ball changes hands at most once per
        # action, to whoever of them acts
        np.testing.assert_allclose(r.m.ball[:2], [1.22 - 0.1, 1.0], atol=1e-12)
        r.step({}, order=[1, 0])
        assert r.owner == 0


def test_steal_on_touch_never_takes_from_a_team_mate(rig):
    r = rig(3, steal_on_touch=True)
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0)
    r.place(1, 1.22, 1.0, PI)  # a team-mate
    r.step({1: GO})
    assert r.owner == 0


# ---- sim.owned_ball -------------------------------------------------------------------
@pytest.mark.parametrize("owned, offset", [("front", 0.1), ("centre", 0.0)])
def test_owned_ball_placement(rig, owned, offset):
    r = rig(1, owned_ball=owned)
    r.place(0, 1.88, 1.0, 0.0)
    r.step({0: GO})  # picks up the ball at (2, 1)
    assert r.owner == 0
    np.testing.assert_allclose(r.m.ball, [1.905 + offset, 1.0, 0.0, 0.0], atol=1e-12)
    r.step({0: TO_GOAL})  # turn to (4, 1): still east
    r.m.ori[0] = PI / 2
    r.step({0: GO})  # carried north
    np.testing.assert_allclose(r.m.ball[:2], [1.905, 1.025 + offset], atol=1e-12)
    assert r.m.ball[2] == PI / 2


def test_owned_ball_centre_shooter_does_not_pick_up_its_own_shot(rig):
    """At the owner's centre the ball touches the shooter when it leaves: only the
    shooter rule keeps it from being caught again in the shot's step."""
    r = rig(1, owned_ball="centre")
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0, at="centre")
    r.step({0: SHOOT})
    assert r.owner == -1
    np.testing.assert_allclose(r.m.ball, [1.12, 1.0, 0.0, SHOT - 0.005], atol=1e-12)


# ---- sim.mates_block ------------------------------------------------------------------
@pytest.mark.parametrize("mates_block", [True, False])
def test_mates_block(rig, mates_block):
    r = rig(3, mates_block=mates_block)
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 1.12, 1.0, PI)  # a team-mate one step ahead
    r.step({0: GO})
    if mates_block:
        assert tuple(r.m.pos[0]) == (1.0, 1.0)
    else:
        assert r.m.pos[0, 0] == pytest.approx(1.025, abs=1e-15)  # passes through
    # opponents block either way
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 0.2, 1.8)
    r.place(3, 1.12, 1.0, PI)
    r.step({0: GO})
    assert tuple(r.m.pos[0]) == (1.0, 1.0)


@pytest.mark.parametrize("mates_block", [True, False])
def test_mates_block_hands_the_ball_to_a_team_mate_only_when_blocking(rig, mates_block):
    r = rig(3, mates_block=mates_block)
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0)
    r.place(2, 1.12, 1.0, PI)
    r.step({0: GO})
    assert r.owner == (2 if mates_block else 0)


# ---- sim.learner_side -----------------------------------------------------------------
def test_learner_side_is_configuration_only():
    east = soccer.Match(1, {"learner_side": "east"})
    assert east.sim.learner_side == "east"
    np.testing.assert_array_equal(east.params, soccer.Match(1).params)  # no rule changes
    with pytest.raises(ValueError, match="sim.learner_side"):
        soccer.Match(1, {"learner_side": "north"})


# ---- geometry: sim.field, sim.goal_width, sim.player_radius, sim.ball_radius ---------------
def test_field_size_moves_walls_goals_and_kick_off(rig):
    r = rig(1, field={"length": 5.0, "width": 3.0})
    np.testing.assert_allclose(r.m.home[:2], [[0.5, 1.0, 0.0], [4.5, 1.0, PI]])  # x -> 5 - x
    r.place(0, 2.0, 2.0, 1.0)
    r.step({0: TO_GOAL})  # the opponent goal centre is (5, 1.5)
    assert r.m.ori[0] == pytest.approx(2 * PI + math.atan2(-0.5, 3.0), abs=1e-12)
    # x = 3.95 is open field now: the ball rolls on; it reflects at 5 - 0.05
    r.free_ball(3.9, 0.5, 0.0, SHOT)
    r.step()
    assert r.m.ball[0] == pytest.approx(4.02, abs=1e-12)
    r.free_ball(4.9, 0.5, 0.0, SHOT)
    assert r.step() == 0
    assert r.m.ball[0] == pytest.approx(2 * 4.95 - 5.02, abs=1e-12)
    # the mouth is centred on y = 1.5: y = 1.7 scores, y = 1.0 (the default centre) does not
    r.free_ball(4.9, 1.7, 0.0, SHOT)
    assert r.step() == 1
    r.free_ball(4.9, 1.0, 0.0, SHOT)
    assert r.step() == 0
    # players stay inside the larger field and reach its far corner
    r.place(0, 4.94, 2.94, PI / 4)
    r.free_ball(1.0, 1.0)
    r.step({0: GO})
    np.testing.assert_allclose(r.m.pos[0], [5.0 - 0.05, 3.0 - 0.05], rtol=0, atol=1e-15)


@pytest.mark.parametrize("goal_width, scores", [(0.5, False), (1.0, True)])
def test_goal_width(rig, goal_width, scores):
    r = rig(1, goal_width=goal_width)
    r.free_ball(3.9, 0.6, 0.0, SHOT)  # outside [0.75, 1.25], inside [0.5, 1.5]
    assert r.step() == (1 if scores else 0)


@pytest.mark.parametrize("radius, blocked", [(0.05, False), (0.1, True)])
def test_player_radius_sets_contact_distance(rig, radius, blocked):
    r = rig(1, player_radius=radius)
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 1.22, 1.0, PI)  # after a step 0.195 apart: < 0.2 but > 0.1
    r.step({0: GO})
    assert (tuple(r.m.pos[0]) == (1.0, 1.0)) == blocked


@pytest.mark.parametrize("radius, picked, wall_x", [(0.05, False, 3.92), (0.1, True, 3.88)])
def test_ball_radius_sets_reach_and_wall_distance(rig, radius, picked, wall_x):
    r = rig(1, ball_radius=radius)
    r.place(0, 1.83, 1.0, 0.0)  # after a step 0.145 from the ball: < 0.15 but > 0.1
    r.step({0: GO})
    assert (r.owner == 0) == picked
    if picked:  # the ball sits r_player + r_ball in front
        assert r.m.ball[0] == pytest.approx(1.855 + 0.15, abs=1e-12)
    r.free_ball(3.8, 0.5, 0.0, SHOT)  # the centre reaches 3.92: past 4 - 0.1, short of 4 - 0.05
    r.place(0, 1.0, 1.0)
    r.step()
    assert r.m.ball[0] == pytest.approx(wall_x, abs=1e-12)


# ---- switches are parameters, not code ----------------------------------------------------
def test_switch_values_do_not_recompile_the_step(rig):
    variants = [{}, {"catch": "swept"}, {"owned_ball": "centre"}, {"steal_on_touch": True},
                {"mates_block": False}, {"goal_width": 1.0}, {"field": {"length": 5.0}}]
    counts = []
    for v in variants:
        r = rig(1, **v)
        r.step({0: GO})
        counts.append(len(getattr(K.step, "signatures", [])))
    assert len(set(counts)) == 1
