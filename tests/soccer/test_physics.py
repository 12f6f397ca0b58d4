"""The physics of docs/reading.md §1, each rule from a hand-set state with a hand-computed oracle.

Default geometry (soccer.config.SimConf): field [0, 4] x [0, 2], mouth y in [0.75, 1.25],
player and ball radius 0.05, go_forward 0.025, shot 0.12, friction 0.005.
"""

import math

import numpy as np
import pytest

import soccer
from soccer import _kernels as K

L, W = 4.0, 2.0
R = 0.05  # player radius = ball radius
REACH = 0.10  # pick-up distance = player contact distance
MOVE = 0.025
SHOT = 0.12
FRICTION = 0.005
GO, TO_BALL, TO_GOAL, SHOOT = 0, 1, 2, 3
TWO_PI = 2 * math.pi

HOME = {  # docs/reading.md §1.8 kick-off (x, y, orientation), west first
    1: [(0.5, 1.0, 0.0), (3.5, 1.0, math.pi)],
    3: [(0.5, 1.0, 0.0), (1.4, 0.6, 0.0), (1.4, 1.4, 0.0),
        (3.5, 1.0, math.pi), (2.6, 0.6, math.pi), (2.6, 1.4, math.pi)],
}


def _run_until_rest(r, max_steps=100):
    """Idle steps until the free ball stops; returns the ball centres, shot step included."""
    pts = [r.m.ball[:2].copy()]
    for _ in range(max_steps):
        if r.m.ball[3] == 0.0:
            break
        assert r.step() == 0
        pts.append(r.m.ball[:2].copy())
    return np.array(pts)


# ---- shots and friction ----------------------------------------------------------------
@pytest.mark.parametrize("noise", [0.5, 0.0, 0.25, 0.999])
def test_free_shot_travels_1_5_units_on_open_field(rig, noise):
    r = rig(1)
    r.place(0, 1.0, 1.0, 0.0)
    r.give(0)  # ball at (1.1, 1.0)
    x0, y0 = r.m.ball[:2].copy()
    assert r.step({0: SHOOT}, noise=noise) == 0
    assert r.owner == -1
    # the shot direction is the shooter's orientation plus U[-5, 5] degrees (u = 0.5: none)
    dev = (2 * noise - 1) * math.radians(5.0)
    assert r.m.ori[0] == pytest.approx(dev % TWO_PI, abs=1e-12)
    assert r.m.ball[2] == r.m.ori[0]
    assert r.m.ball[3] == pytest.approx(SHOT - FRICTION, abs=1e-15)
    pts = np.vstack([[x0, y0], _run_until_rest(r)])
    path = np.hypot(*np.diff(pts, axis=0).T).sum()
    assert path == pytest.approx(1.5, abs=0.01)
    assert math.hypot(pts[-1, 0] - x0, pts[-1, 1] - y0) == pytest.approx(1.5, abs=0.01)
    assert len(pts) - 1 == 24  # 0.12, 0.115, ..., 0.005: 24 moving steps
    # at rest the ball stays put and keeps its last direction
    rest = r.m.ball.copy()
    for _ in range(5):
        r.step()
    np.testing.assert_array_equal(r.m.ball, rest)


def test_free_ball_speed_drops_exactly_by_friction_including_bounces(rig):
    """Ball energy, hand-set: a free ball bouncing off walls loses 0.005 per step, exactly."""
    r = rig(1)
    r.place(0, 1.0, 1.0)
    r.place(1, 2.0, 0.3, math.pi)
    r.free_ball(3.7, 1.7, direction=0.9, speed=SHOT)  # heads into the north-east corner
    expected = SHOT
    directions = set()
    for _ in range(30):
        assert r.step() == 0
        expected = max(expected - FRICTION, 0.0)
        assert r.m.ball[3] == expected
        directions.add(round(r.m.ball[2], 9))
    assert r.m.ball[3] == 0.0 and r.owner == -1
    assert len(directions) >= 3  # it did bounce (twice) on the way


# ---- moving and turning ----------------------------------------------------------------
@pytest.mark.parametrize("ori", [0.0, 0.7, math.pi / 2, 2.4, math.pi, 4.1, 5.9])
def test_go_forward_moves_exactly_0_025_along_orientation(rig, ori):
    r = rig(1)
    r.place(0, 2.0, 1.0, ori)
    r.free_ball(3.0, 0.3)
    start = r.m.pos[0].copy()
    for k in range(1, 11):
        before = r.m.pos[0].copy()
        r.step({0: GO})
        d = r.m.pos[0] - before
        assert math.hypot(*d) == pytest.approx(MOVE, abs=1e-15)
        assert d[0] == pytest.approx(MOVE * math.cos(ori), abs=1e-15)
        assert d[1] == pytest.approx(MOVE * math.sin(ori), abs=1e-15)
        assert r.m.ori[0] == ori
    assert math.hypot(*(r.m.pos[0] - start)) == pytest.approx(10 * MOVE, abs=1e-12)


@pytest.mark.parametrize(
    "rel, expected",
    [((0.3, 0.4), math.atan(4 / 3)), ((-0.3, -0.4), math.pi + math.atan(4 / 3)),
     ((0.0, -0.5), 1.5 * math.pi), ((-0.5, 0.0), math.pi), ((0.5, 0.0), 0.0)],
)
@pytest.mark.parametrize("team_size, i", [(1, 0), (1, 1), (3, 4)])
def test_turn_to_ball_points_exactly_at_the_ball(rig, rel, expected, team_size, i):
    r = rig(team_size)
    r.place(i, 1.5, 1.0, ori=2.0)
    bx, by = 1.5 + rel[0], 1.0 + rel[1]
    r.free_ball(bx, by)
    r.step({i: TO_BALL})
    assert 0.0 <= r.m.ori[i] < TWO_PI
    assert r.m.ori[i] == pytest.approx(expected, abs=1e-12)
    dist = math.hypot(*rel)
    px, py = r.m.pos[i]
    assert (px, py) == (1.5, 1.0)  # turning does not move
    assert px + dist * math.cos(r.m.ori[i]) == pytest.approx(bx, abs=1e-12)
    assert py + dist * math.sin(r.m.ori[i]) == pytest.approx(by, abs=1e-12)


@pytest.mark.parametrize(
    "team_size, i, xy, goal, expected",
    [(1, 0, (3.5, 1.5), (4.0, 1.0), 1.75 * math.pi),  # west attacks x = 4
     (1, 0, (1.0, 1.0), (4.0, 1.0), 0.0),
     (1, 1, (0.5, 0.5), (0.0, 1.0), 0.75 * math.pi),  # east attacks x = 0
     (1, 1, (1.0, 1.0), (0.0, 1.0), math.pi),
     (3, 2, (3.5, 0.5), (4.0, 1.0), 0.25 * math.pi),
     (3, 5, (0.5, 1.5), (0.0, 1.0), 1.25 * math.pi)],
)
@pytest.mark.parametrize("owns", [False, True])
def test_turn_to_goal_points_exactly_at_opponent_goal_centre(rig, team_size, i, xy, goal, expected, owns):
    r = rig(team_size)
    r.place(i, *xy, ori=2.0)
    if owns:
        r.give(i)
    r.step({i: TO_GOAL})
    o = r.m.ori[i]
    assert 0.0 <= o < TWO_PI
    assert o == pytest.approx(expected, abs=1e-12)
    dist = math.hypot(goal[0] - xy[0], goal[1] - xy[1])
    assert xy[0] + dist * math.cos(o) == pytest.approx(goal[0], abs=1e-12)
    assert xy[1] + dist * math.sin(o) == pytest.approx(goal[1], abs=1e-12)
    if owns:  # the carried ball swings round to the new front, direction = orientation
        assert r.owner == i
        assert r.m.ball[0] == pytest.approx(xy[0] + REACH * math.cos(expected), abs=1e-12)
        assert r.m.ball[1] == pytest.approx(xy[1] + REACH * math.sin(expected), abs=1e-12)
        assert r.m.ball[2] == o


def test_pick_up_puts_the_ball_in_front_and_it_moves_with_its_owner(rig):
    r = rig(1)
    r.place(0, 1.88, 1.0, 0.0)  # 0.12 from the ball at (2, 1): not touching
    r.step({0: GO})  # now 0.095 away: touching
    assert r.owner == 0
    np.testing.assert_allclose(r.m.ball, [1.905 + REACH, 1.0, 0.0, 0.0], atol=1e-12)
    r.step({0: GO})
    np.testing.assert_allclose(r.m.ball, [1.93 + REACH, 1.0, 0.0, 0.0], atol=1e-12)


def test_no_pick_up_without_intersection(rig):
    r = rig(1)
    r.place(0, 1.87, 1.0, 0.0)
    r.step({0: GO})  # 0.105 from the ball centre: circles apart
    assert r.owner == -1


# ---- player collisions -----------------------------------------------------------------
@pytest.mark.parametrize("mover", [0, 1])
@pytest.mark.parametrize("had_ball", ["nobody", "mover", "other"])
def test_step_into_another_player_stays_and_hands_the_ball_over(rig, mover, had_ball):
    r = rig(1)
    other = 1 - mover
    # west at (1.0, 1.0) facing east, east at (1.12, 1.0) facing west: one step closes the
    # gap to 0.095 < 0.10, so the mover's circle would intersect the other's.
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 1.12, 1.0, math.pi)
    r.free_ball(3.0, 0.3)
    if had_ball == "mover":
        r.give(mover)
    elif had_ball == "other":
        r.give(other)
    pos0 = r.m.pos.copy()
    r.step({mover: GO})
    np.testing.assert_array_equal(r.m.pos, pos0)  # the mover stayed where it was
    expected_owner = {"nobody": -1, "mover": other, "other": mover}[had_ball]
    assert r.owner == expected_owner
    if expected_owner >= 0:  # the ball sits in front of its new owner
        x, y = pos0[expected_owner]
        o = r.m.ori[expected_owner]
        assert r.m.ball[0] == pytest.approx(x + REACH * math.cos(o), abs=1e-12)
        assert r.m.ball[1] == pytest.approx(y + REACH * math.sin(o), abs=1e-12)
    else:
        assert tuple(r.m.ball[:2]) == (3.0, 0.3)


def test_step_that_keeps_circles_apart_is_not_blocked(rig):
    r = rig(1)
    r.place(0, 1.0, 1.0, 0.0)
    r.place(1, 1.13, 1.0, math.pi)  # after the step 0.105 apart
    r.give(0)
    r.step({0: GO})
    assert r.m.pos[0, 0] == pytest.approx(1.0 + MOVE, abs=1e-15)
    assert r.owner == 0


# ---- walls ---------------------------------------------------------------------------
def _reflect_case(x0, y0, d, wall):
    """Hand oracle of one step of a 0.12 ball reflected off ``wall``."""
    x, y = x0 + SHOT * math.cos(d), y0 + SHOT * math.sin(d)
    vx, vy = math.cos(d), math.sin(d)
    if "east" in wall:
        x, vx = 2 * (L - R) - x, -vx
    if "west" in wall:
        x, vx = 2 * R - x, -vx
    if "north" in wall:
        y, vy = 2 * (W - R) - y, -vy
    if "south" in wall:
        y, vy = 2 * R - y, -vy
    return x, y, vx, vy


@pytest.mark.parametrize(
    "x0, y0, d, wall",
    [(3.9, 0.4, math.pi / 6, "east"),
     (0.1, 1.6, 5 * math.pi / 6, "west"),
     (2.5, 1.9, math.pi / 3, "north"),
     (1.5, 0.1, 4 * math.pi / 3, "south"),
     (3.9, 1.9, math.pi / 4, "north-east"),
     (0.1, 0.1, 1.25 * math.pi, "south-west")],
)
def test_free_ball_reflects_off_walls(rig, x0, y0, d, wall):
    r = rig(1)
    r.place(0, 1.0, 1.0)
    r.place(1, 3.0, 1.0, math.pi)
    r.free_ball(x0, y0, d, SHOT)
    assert r.step() == 0
    ex, ey, vx, vy = _reflect_case(x0, y0, d, wall)
    assert r.m.ball[0] == pytest.approx(ex, abs=1e-12)
    assert r.m.ball[1] == pytest.approx(ey, abs=1e-12)
    # angle of incidence = angle of reflection: the velocity component normal to the wall
    # flips, the tangential one is kept
    assert math.cos(r.m.ball[2]) == pytest.approx(vx, abs=1e-12)
    assert math.sin(r.m.ball[2]) == pytest.approx(vy, abs=1e-12)
    assert 0.0 <= r.m.ball[2] < TWO_PI
    assert r.m.ball[3] == pytest.approx(SHOT - FRICTION, abs=1e-15)
    assert r.m.score == (0, 0) and r.owner == -1
    # it goes on along the reflected direction
    r.step()
    assert r.m.ball[0] == pytest.approx(ex + (SHOT - FRICTION) * vx, abs=1e-12)
    assert r.m.ball[1] == pytest.approx(ey + (SHOT - FRICTION) * vy, abs=1e-12)


# ---- goals -------------------------------------------------------------------------------
@pytest.mark.parametrize("team_size", [1, 3])
@pytest.mark.parametrize("scorer", ["west", "east"])
def test_ball_through_the_mouth_scores_and_resets_everything(rig, team_size, scorer):
    r = rig(team_size)  # every player parked away from its kick-off position
    for i in range(r.n):
        r.m.ori[i] = 1.0 + 0.3 * i
    r.m.ist[K.I_T] = 1234
    r.m.ist[K.I_WEST], r.m.ist[K.I_EAST] = 2, 3
    if scorer == "west":
        r.free_ball(3.95, 1.1, 0.0, 0.1)  # centre reaches x = 4.05 at y = 1.1
    else:
        r.free_ball(0.05, 0.9, math.pi, 0.1)
    g = r.step()
    assert g == (1 if scorer == "west" else -1)
    assert r.m.score == ((3, 3) if scorer == "west" else (2, 4))
    assert r.m.t == 1235  # t keeps running
    home = np.array(HOME[team_size])
    np.testing.assert_allclose(r.m.pos, home[:, :2], atol=1e-15)
    np.testing.assert_allclose(r.m.ori, home[:, 2], atol=1e-15)
    np.testing.assert_array_equal(r.m.ball, [2.0, 1.0, 0.0, 0.0])
    assert r.owner == -1
    assert r.step() == 0
    assert r.m.t == 1236 and r.m.score == ((3, 3) if scorer == "west" else (2, 4))


def test_carried_ball_scores_and_the_step_ends(rig):
    r = rig(1)
    r.place(0, 3.88, 1.0, 0.0)
    r.give(0)  # ball at (3.98, 1.0)
    r.place(1, 3.0, 1.5, math.pi)
    g = r.step({0: GO, 1: GO}, order=[0, 1])  # ball centre reaches 4.005: goal
    assert g == 1 and r.m.score == (1, 0)
    # the goal ended the step: player 1's go_forward was not executed after the reset
    np.testing.assert_array_equal(r.m.pos, [[0.5, 1.0], [3.5, 1.0]])


def test_goal_counts_where_the_centre_crosses_the_line(rig):
    r = rig(1)
    # crosses x = 4 at y = 1.23 (inside the mouth) although it ends at y = 1.285 (outside)
    r.free_ball(3.97, 1.2, math.pi / 4, SHOT)
    assert r.step() == 1


@pytest.mark.parametrize("y", [0.3, 0.6, 0.74, 1.26, 1.6])
@pytest.mark.parametrize("side", ["east", "west"])
def test_ball_hitting_the_wall_outside_the_mouth_does_not_score(rig, y, side):
    r = rig(1)
    r.place(0, 2.0, 0.5)
    r.place(1, 2.0, 1.5, math.pi)
    if side == "east":
        r.free_ball(3.9, y, 0.0, SHOT)
        ex = 2 * (L - R) - (3.9 + SHOT)
    else:
        r.free_ball(0.1, y, math.pi, SHOT)
        ex = 2 * R - (0.1 - SHOT)
    assert r.step() == 0
    assert r.m.score == (0, 0)
    assert r.m.ball[0] == pytest.approx(ex, abs=1e-12)
    assert r.m.ball[1] == y


def test_carried_ball_outside_the_mouth_stays_in_the_field(rig):
    r = rig(1)
    r.place(0, L - R, 0.5, 0.0)  # against the east wall, below the mouth, facing it
    r.give(0)
    assert r.step({0: GO}) == 0
    assert tuple(r.m.pos[0]) == (L - R, 0.5)  # players cannot leave the field
    assert r.owner == 0 and r.m.score == (0, 0)
    assert r.m.ball[0] == pytest.approx(L - R, abs=1e-15)
    assert r.m.ball[1] == 0.5


# ---- nothing leaves the field ----------------------------------------------------------
GEOMETRIES = {
    "default": ({}, (4.0, 2.0, 0.5, 0.05, 0.05)),
    "wide": ({"field": {"length": 5.0, "width": 3.0}, "goal_width": 0.8,
              "player_radius": 0.08, "ball_radius": 0.03}, (5.0, 3.0, 0.8, 0.08, 0.03)),
}


def _check_inside(m, geom):
    Lg, Wg, gw, rp, rb = geom
    eps = 1e-12
    x, y = m.pos[:, 0], m.pos[:, 1]
    assert np.all((x >= rp) & (x <= Lg - rp) & (y >= rp) & (y <= Wg - rp)), m.pos
    # solid circles: no two players ever intersect (team-mates block by default)
    d = np.hypot(*(m.pos[:, None, :] - m.pos[None, :, :]).transpose(2, 0, 1))
    assert np.all(d[~np.eye(m.n, dtype=bool)] >= 2 * rp - eps)
    bx, by, bd, bs = m.ball
    assert rb - eps <= by <= Wg - rb + eps, m.ball
    if abs(by - Wg / 2) <= gw / 2:  # in front of a mouth the ball may reach the goal line
        assert 0.0 <= bx <= Lg, m.ball
    else:
        assert rb - eps <= bx <= Lg - rb + eps, m.ball
    assert 0.0 <= bd < TWO_PI and 0.0 <= bs <= SHOT
    assert np.all((m.ori >= 0.0) & (m.ori < TWO_PI))
    assert -1 <= m.ist[K.I_OWNER] < m.n


@pytest.mark.parametrize("geometry", list(GEOMETRIES))
@pytest.mark.parametrize("team_size", [1, 3])
def test_nothing_ever_leaves_the_field(team_size, geometry):
    """A long random game (a kick-about: Opponent(0.3) players whose ball owner kicks at once,
    wherever it faces, half the time) with the invariant checked after every step."""
    overrides, geom = GEOMETRIES[geometry]
    m = soccer.Match(team_size, overrides)
    team = soccer.Opponent(0.3)
    rng = np.random.default_rng(11)
    U = m.uniforms(rng)
    kick = rng.random(m.t_end) < 0.5
    bounces = goals = 0
    for t in range(m.t_end):
        team.act(m, 0, U[t])
        team.act(m, 1, U[t])
        if kick[t] and m.owner >= 0:
            m.actions[m.owner] = SHOOT
        free_before, d_before = m.owner < 0, m.ball[2]
        g = m.step(m.actions, U[t])
        goals += g != 0
        bounces += g == 0 and free_before and m.owner < 0 and m.ball[2] != d_before
        _check_inside(m, geom)
    assert m.t == m.t_end == 5000
    assert goals > 0 and bounces >= 10  # the walls and the mouths were really exercised


@pytest.mark.parametrize("team_size", [1, 3])
def test_game_is_exactly_5000_steps(team_size):
    m = soccer.Match(team_size)
    m.play_scripted(soccer.Opponent(0.5), soccer.Opponent(0.5), np.random.default_rng(0))
    assert m.t == 5000
    short = soccer.Match(team_size, {"t_end": 300})
    short.play_scripted(soccer.Opponent(0.5), soccer.Opponent(0.5), np.random.default_rng(0))
    assert short.t == 300


@pytest.mark.parametrize("team_size", [1, 3])
def test_ball_energy_invariant_over_a_random_game(team_size):
    """A free ball's speed never increases and drops by exactly 0.005 per step (until 0);
    only a shot gives it speed again (0.12, i.e. 0.115 after its first step)."""
    m = soccer.Match(team_size)
    team = soccer.Opponent(0.3)
    rng = np.random.default_rng(5)
    U = m.uniforms(rng)
    kick = rng.random(m.t_end) < 0.5
    rolling = shots = 0
    for t in range(m.t_end):
        team.act(m, 0, U[t])
        team.act(m, 1, U[t])
        if kick[t] and m.owner >= 0:
            m.actions[m.owner] = SHOOT
        free_before, s_before = m.owner < 0, m.ball[3]
        g = m.step(m.actions, U[t])
        if g != 0 or m.owner >= 0:
            continue
        s = m.ball[3]
        if free_before:  # nobody touched it this step: friction only
            assert s <= s_before
            assert s == max(s_before - FRICTION, 0.0)
            if s_before >= FRICTION:
                assert s_before - s == pytest.approx(FRICTION, abs=1e-12)
            rolling += s_before > 0
        else:  # it was owned at the start of the step and is free now: a shot
            assert s == pytest.approx(SHOT - FRICTION, abs=1e-15)
            shots += 1
    assert rolling > 500 and shots > 20
