"""The hand-set Q-table in the paper's form (learners.scripted.HandSetTeam): the paper's
single-component filters can express a winning policy."""

import numpy as np
import pytest

from learners import make_learner
from orchestration.config import compose, validate
from soccer import Match, Opponent


@pytest.mark.parametrize("team_size", [1, 3])
def test_the_paper_form_table_beats_the_random_opponent(team_size):
    cfg = compose(["learner=handset", f"team.size={team_size}"])
    validate(cfg)
    m = Match(team_size)
    rng = np.random.default_rng(0)
    team = make_learner(cfg.learner, m, 0, rng, 10)
    scores = np.array([team.test_game(m, Opponent(1.0), m.uniforms(rng)) for _ in range(5)])
    assert scores[:, 0].mean() > 10 and scores[:, 1].mean() < 1  # measured: 21.0-0.0 (1), 26.9-0.2 (3)


def test_its_table_is_zero_but_in_three_filters_of_the_paper_design():
    cfg = compose(["learner=handset"])
    team = make_learner(cfg.learner, Match(1), 0, np.random.default_rng(0), 10)
    Q = team.policy_state()["Q"]
    assert Q.shape[0] == 32
    assert sorted(np.flatnonzero(np.abs(Q).sum(axis=(1, 2)))) == [0, 1, 13, 17]  # has_ball x2, goal/ball rotated
