"""Scripted teams (docs/reading.md §1.11) and the calibration regime of docs/reading.md §1.12."""

import math

import numpy as np
import pytest

from soccer import Opponent, forward, play_match, still
from soccer import _kernels as K

PI = math.pi
GO, TO_BALL, TO_GOAL, SHOOT = 0, 1, 2, 3


# ---- the good program, decision by decision ---------------------------------------------
def _good(r, i):
    return K.good_action(r.m.pos, r.m.ori, r.m.ball, r.m.ist, K.named(r.m.params), i)


def test_good_program_decisions(rig):
    r = rig(1)
    r.place(0, 1.0, 1.0, 0.0)
    r.free_ball(2.0, 1.0)
    assert _good(r, 0) == GO  # facing the ball
    r.m.ori[0] = math.radians(0.9)
    assert _good(r, 0) == GO  # within 1 degree
    r.m.ori[0] = math.radians(1.1)
    assert _good(r, 0) == TO_BALL
    r.place(1, 3.0, 1.0, PI)
    assert _good(r, 1) == GO  # the east player faces the ball too
    r.give(0)
    r.m.ori[0] = 0.3
    assert _good(r, 0) == TO_GOAL  # owning it, not facing the goal
    r.m.ori[0] = 0.0
    assert _good(r, 0) == SHOOT  # facing the goal centre (4, 1)
    r.give(1)
    assert _good(r, 1) == SHOOT  # the east player shoots west
    assert _good(r, 0) == GO  # the other chases the owned ball, now at (2.9, 1) dead ahead
    r.m.ori[0] = 1.0
    assert _good(r, 0) == TO_BALL


def test_opponent_pr_mixes_uniform_random_actions(rig):
    r = rig(1)
    u = r.u()
    u[:, K.U_COIN] = 0.3
    for pick, action in ((0.0, 0), (0.26, 1), (0.6, 2), (0.99, 3)):
        u[:, K.U_PICK] = pick
        assert Opponent(0.5).act(r.m, 0, u)[0] == action  # coin 0.3 < 0.5: random
    assert Opponent(0.2).act(r.m, 0, u)[0] == _good(r, 0)  # coin 0.3 >= 0.2: good program
    assert Opponent(0.0).act(r.m, 1, u)[1] == _good(r, 1)
    assert still().act(r.m, 1, u)[1] == K.IDLE
    assert forward().act(r.m, 1, u)[1] == GO


# ---- against scripted teams -----------------------------------------------------------
def test_good_program_scores_at_least_20_a_game_against_a_team_that_never_moves():
    """The paper's "0-760 in 20 test games" situation (1 player, ~38 a game).

    Most games reach ~38. A few freeze part-way under the literal rules (about 6% of games end
    below 20): the chaser can walk onto the centre of the ball held by the still player,
    exactly at contact distance from it, and then turns and steps back and forth across the
    ball centre for good without ever intersecting the owner. So the claim is checked on
    nearly every game, not on all."""
    scores = play_match(Opponent(0), still(), team_size=1, seed=3, games=40)
    assert (scores[:, 0] >= 20).mean() >= 0.8
    assert np.median(scores[:, 0]) >= 36
    assert scores[:, 0].mean() >= 30
    assert scores[:, 1].max() == 0


def test_good_program_three_players_against_a_team_that_never_moves():
    """3 v 3 the good program scores >= 20 a game on average. More games freeze than 1 v 1
    (about a quarter end below 20): three team-mates converging on a ball held by a still
    player can block one another for good."""
    scores = play_match(Opponent(0), still(), team_size=3, seed=3, games=40)
    assert scores[:, 0].mean() >= 20
    assert np.median(scores[:, 0]) >= 20
    assert scores[:, 1].max() == 0


@pytest.mark.parametrize("team_size", [1, 3])
def test_good_program_beats_random_play_by_a_wide_margin(team_size):
    scores = play_match(Opponent(0), Opponent(1), team_size=team_size, seed=4, games=5)
    west, east = scores.sum(axis=0)
    assert west >= 10 * 5  # >= 10 goals a game
    assert west >= 10 * max(east, 1)


@pytest.mark.parametrize("team_size", [1, 3])
def test_random_play_scores_rarely(team_size):
    rand = play_match(Opponent(1), Opponent(1), team_size=team_size, seed=4, games=5)
    good = play_match(Opponent(0), Opponent(1), team_size=team_size, seed=4, games=5)
    assert rand.mean(axis=0).max() <= 5.0  # a few goals in 5000 steps
    assert rand.sum() * 3 <= good[:, 0].sum()


# ---- the calibration table (docs/reading.md §1.12) --------------------------------------------
# (west, east, the table's means west-east for 1 v 1, for 3 v 3)
CALIBRATION = {
    "Opponent(0) vs Opponent(1)": (lambda: (Opponent(0), Opponent(1)), (17.6, 0.0), (23.0, 0.5)),
    "Opponent(0) vs still": (lambda: (Opponent(0), still()), (36.2, 0.0), (52.0, 0.0)),
    "Opponent(0) vs forward (blocked)": (lambda: (Opponent(0), forward()), (0.0, 0.0), (0.0, 0.0)),
    "Opponent(0) vs Opponent(0)": (lambda: (Opponent(0), Opponent(0)), (4.0, 3.8), (0.0, 0.05)),
    "Opponent(0.5) vs Opponent(0.5)": (lambda: (Opponent(0.5), Opponent(0.5)), (6.1, 5.6), (3.9, 4.3)),
    "Opponent(1) vs Opponent(1)": (lambda: (Opponent(1), Opponent(1)), (2.0, 1.6), (3.8, 2.5)),
}
BAND = 2.2  # "within a factor of about 2"


def _in_regime(ours, expected):
    if expected > 1.0:
        return expected / BAND <= ours <= expected * BAND
    return ours < 1.0  # near 0: blocked, cluttered, or a shut-out


@pytest.mark.parametrize("team_size", [1, 3])
@pytest.mark.parametrize("matchup", list(CALIBRATION))
def test_calibration_table_lands_in_the_spec_regime(matchup, team_size):
    make, spec1, spec3 = CALIBRATION[matchup]
    west, east = make()
    spec = spec1 if team_size == 1 else spec3
    means = play_match(west, east, team_size=team_size, seed=2024, games=20).mean(axis=0)
    for ours, s, side in zip(means, spec, ("west", "east")):
        assert _in_regime(ours, s), f"{matchup} {team_size}v{team_size} {side}: ours {ours:.2f}, calibration {s}"
