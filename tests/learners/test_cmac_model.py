"""CMAC model (paper section 3 and appendices): world-model counts, Our Prioritized Sweeping on
a hand-made chain, non-pessimistic updates by hand, restarts, determinism, learning."""

import math

import numpy as np
import pytest
from omegaconf import OmegaConf

from learners import _cmac_action as CA
from learners import _sweep as SW
from learners import _world_model as WM
from learners.cmac_model import CMACModel
from orchestration.config import compose
from soccer import Match, Opponent

GAMMA = 0.98


def make_model(n_cells, gamma=GAMMA, eps=1e-10, u_max=100000, nonpess=False, z=1.96, q_floor=0.0):
    """Arrays of a one-filter model with ``n_cells`` cells plus the terminal cell (by name)."""
    C = n_cells + 1
    lp = np.zeros(WM.N_LP)
    p = WM.LP.fields(lp)
    p.gamma, p.epsilon, p.u_max, p.non_pessimistic, p.z_alpha, p.q_floor = gamma, eps, u_max, nonpess, z, q_floor
    return WM.new_model(1, C, lp)._asdict()


def add(m, i, a, j, r, times=1):
    for _ in range(times):
        WM.model_add(WM.Model(**m), 0, i, a, j, r)


def sweep(m, cell):
    return SW.prioritized_sweep(np.array([cell], np.int64), WM.Model(**m))


def chain():
    """Cells 0, 1, 2 and terminal 3, action 0: 0 -> 0 or 1 (1:1), 1 -> 2, 2 -> goal (+1)."""
    m = make_model(3)
    add(m, 0, 0, 0, 0.0)
    add(m, 0, 0, 1, 0.0)
    add(m, 1, 0, 2, 0.0)
    add(m, 2, 0, 3, 1.0)
    return m


def test_model_counts_and_lists():
    m = chain()
    model = WM.Model(**m)
    cells, counts, rewards = WM.successors(model, 0, 0, 0)
    assert m["n_ia"][0, 0, 0] == 2 and list(cells) == [0, 1] and list(counts) == [1.0, 1.0]
    assert WM.predecessors(model, 0, 0) == [0]
    assert WM.predecessors(model, 0, 3) == [2]
    add(m, 0, 1, 1, 0.0)  # another action from 0 to 1: 0 is listed once as 1's predecessor
    assert WM.predecessors(model, 0, 1) == [0]


def test_sweep_reaches_dynamic_programming_fixed_point():
    m = chain()
    sweep(m, 2)
    q2 = 1.0
    q1 = GAMMA * q2
    q0 = 0.5 * GAMMA * q1 / (1 - 0.5 * GAMMA)  # Q0 = .5 g V0 + .5 g V1
    np.testing.assert_allclose(m["Q"][0, :3, 0], [q0, q1, q2], atol=1e-6)
    np.testing.assert_array_equal(m["Q"][0, :3, 1:], 0.0)  # untried actions keep Q = 0
    assert m["hsize"][0] == 0  # the queue is emptied after the sweep
    assert m["Delta"][0, 2] == 0.0


def test_u_max_stops_the_sweep():
    m = chain()
    WM.LP.fields(m["lp"]).u_max = 2
    assert sweep(m, 2) == 2
    # update 1: cell 1 from V2 = 1; update 2: cell 0 from V1
    assert m["Q"][0, 1, 0] == pytest.approx(GAMMA)
    assert m["Q"][0, 0, 0] == pytest.approx(0.5 * GAMMA * GAMMA)
    assert m["hsize"][0] == 0
    assert m["Delta"][0, 0] == pytest.approx(0.5 * GAMMA * GAMMA)  # kept for the next sweep


def test_epsilon_stops_tiny_updates():
    m = chain()
    WM.LP.fields(m["lp"]).epsilon = 0.5
    n = sweep(m, 2)
    # cell 1 changes by 0.98 > eps (queued); cell 0 then by 0.4802 <= eps: not queued again
    assert n == 2
    assert m["Q"][0, 0, 0] == pytest.approx(0.5 * GAMMA * GAMMA)


def wilson(p, n, z=1.96):
    return (p + z * z / (2 * n) - z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))) / (1 + z * z / n)


def test_non_pessimistic_by_hand():
    m = make_model(3, nonpess=True)
    m["V"][0, 1] = 1.0
    add(m, 0, 0, 1, 0.0, times=3)
    add(m, 0, 0, 3, -1.0, times=1)  # the worst transition: a goal against
    SW.q_update(WM.Model(**m), 0, 0, 0)
    # by hand: P_hat(worst) = 1/4; Wilson lower bound with n = 4, z = 1.96
    p_low = 0.0455861  # (0.25 + 0.4802 - 1.96 sqrt(0.046875 + 0.060025)) / 1.9604
    assert wilson(0.25, 4) == pytest.approx(p_low, abs=1e-6)
    p_other = 0.75 - (p_low - 0.25) * 3 / 3  # the removed mass goes to the others by counts
    assert p_low + p_other == pytest.approx(1.0)
    assert m["Q"][0, 0, 0] == pytest.approx(p_low * -1.0 + p_other * GAMMA * 1.0, abs=1e-6)
    plain = 0.25 * -1.0 + 0.75 * GAMMA
    assert m["Q"][0, 0, 0] > plain  # the bad experience weighs less


def test_non_pessimistic_single_transition_not_renormalised():
    m = make_model(3, nonpess=True)
    m["V"][0, 1] = 1.0
    add(m, 0, 0, 1, 0.0, times=2)
    SW.q_update(WM.Model(**m), 0, 0, 0)
    assert m["Q"][0, 0, 0] == pytest.approx(wilson(1.0, 2) * GAMMA)
    assert wilson(1.0, 2) < 1.0  # the "probabilities" do not sum to 1


@pytest.mark.parametrize("nonpess", [False, True])
def test_q_floor_stores_tiny_values_as_zero(nonpess):
    """``learner.q_floor``: a Q-value below it is stored as 0, one above it as computed; off (0,
    the default) even a subnormal result is kept. One transition 0 -> 1 with reward 0, so
    Q = gamma V(1) (times the Wilson bound when non-pessimistic)."""
    scale = wilson(1.0, 1) if nonpess else 1.0
    for floor, v1, expect_zero in ((1e-200, 1e-203, True), (1e-200, 1e-198, False), (0.0, 1e-310, False)):
        m = make_model(3, nonpess=nonpess, q_floor=floor)
        m["V"][0, 1] = v1
        add(m, 0, 0, 1, 0.0)
        SW.q_update(WM.Model(**m), 0, 0, 0)
        q = m["Q"][0, 0, 0]
        assert (q == 0.0) if expect_zero else (q != 0.0 and q == pytest.approx(scale * GAMMA * v1, rel=1e-3))


@pytest.mark.parametrize("floor", [0.0, SW.SUGGESTED_Q_FLOOR])
def test_a_decaying_value_with_and_without_the_floor(floor):
    """The mechanism the floor is for: a cell whose only transition is a rewardless
    self-loop, recomputed again and again, decays as gamma^n (hand oracle: the same arithmetic in
    Python). Without a floor it never reaches 0: it sinks into the subnormal floats (below
    2.2e-308) and stays at a subnormal fixed point (0.98 x 1.2e-322 rounds back to 1.2e-322), so
    every later update of the cell is subnormal arithmetic. With 1e-200 it drops from >= 1e-200
    straight to 0 after 22,795 updates."""
    m = make_model(3, q_floor=floor)
    add(m, 0, 0, 0, 0.0)
    model = WM.Model(**m)
    m["Q"][0, 0, 0] = m["V"][0, 0] = v = 1.0
    for n in range(1, 40001):
        SW.q_update(model, 0, 0, 0)
        m["V"][0, 0] = m["Q"][0, 0, 0]
        v = (0.0 + GAMMA * 1.0 * v) / 1.0
        v = v if abs(v) >= floor else 0.0
        assert m["Q"][0, 0, 0] == v
        if v == 0.0:
            break
    if floor:
        assert n == math.ceil(200 * math.log(10) / -math.log(GAMMA)) == 22795
    else:
        assert 0.0 < v < np.finfo(float).tiny and GAMMA * v == v  # stuck below the normal floats


def test_training_with_the_floor_never_stores_a_value_below_it():
    """After real training games (with goals) with ``learner.q_floor=1e-200``, every non-zero
    Q-value and value is at least the floor in magnitude and no queue difference is subnormal."""
    cfg = compose(["team.size=1", "learner.q_floor=1e-200"])
    m = Match(1)
    lrn = CMACModel(cfg.learner, m, 0, np.random.default_rng(0), 10)
    assert WM.LP.fields(lrn.lp).q_floor == 1e-200
    rng = np.random.default_rng(4)
    for _ in range(2):
        lrn.train_game(m, Opponent(1.0), m.uniforms(rng))
    for name in ("Q", "V"):
        a = np.abs(getattr(lrn.model, name))
        assert a.any() and not ((a > 0) & (a < 1e-200)).any(), name
    d = np.abs(lrn.model.Delta)
    assert not ((d > 0) & (d < np.finfo(float).tiny)).any()


def learner(team_size=1, **over):
    cfg = compose([f"team.size={team_size}"] + [f"learner.{k}={v}" for k, v in over.items()])
    m = Match(team_size, {"t_end": 300})
    return CMACModel(cfg.learner, m, 0, np.random.default_rng(0), 10), m


def test_team_size_selects_non_pessimistic():
    assert WM.LP.fields(learner(1)[0].lp).non_pessimistic == 0.0
    assert WM.LP.fields(learner(3)[0].lp).non_pessimistic == 1.0


class Scripted(CMACModel):
    """A CMAC model whose games return scripted scores (to test the restart rule)."""

    scores: list

    def _play(self, match, opponent, U, learn, traj=None):
        return self.scores.pop(0)


def test_restart_rule_triggers_and_does_not():
    lrn, m = learner()
    lrn.__class__ = Scripted
    lrn.Q[0, 0, 0] = 5.0
    # games 1-5: no goal scored, opponent scored in game 5 -> restart after game 5
    # games 6-10: no goal scored, but the opponent did not score in game 10 -> no restart
    # games 11-15: we scored in game 11 -> no restart
    lrn.scores = [(0, 1)] * 5 + [(0, 2)] * 4 + [(0, 0)] + [(1, 0)] + [(0, 3)] * 4
    restarts = []
    for g in range(15):
        lrn.train_game(m, Opponent(1.0), None)
        restarts.append(lrn.restarts)
    assert restarts[4] == 1 and restarts[3] == 0
    assert lrn.Q[0, 0, 0] == 0.0  # the reset cleared the Q-functions
    assert restarts[9] == 1 and restarts[14] == 1
    assert lrn.should_restart([(0, 0)] * 4 + [(0, 1)])
    assert not lrn.should_restart([(0, 0)] * 3 + [(0, 1)])  # fewer than 5 games


def test_learning_game_updates_and_test_game_does_not():
    lrn, m = learner()
    rng = np.random.default_rng(5)
    opp = Opponent(1.0)
    lrn.test_game(m, opp, m.uniforms(rng))
    assert not lrn.Q.any() and lrn.updates == 0
    lrn.train_game(m, opp, m.uniforms(rng))
    assert lrn.updates > 0 and lrn.model.n_ia.sum() == 300 * 32  # one transition per step per filter
    q = lrn.Q.copy()
    lrn.test_game(m, opp, m.uniforms(rng))
    np.testing.assert_array_equal(q, lrn.Q)


def test_three_players_share_one_model():
    lrn, m = learner(3)
    lrn.train_game(m, Opponent(1.0), m.uniforms(np.random.default_rng(1)))
    assert lrn.model.n_ia.sum() == 300 * 3 * 48


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured 3 of 5 seeds (seed 1 restarts at game 50, just before the test, and plays at random; "
    "seed 3 keeps conceding): the paper-literal CMAC model does not meet this criterion (the "
    "fidelity study, docs/fidelity.md, tracks it); strict: a change that makes it pass fails here "
    "until this mark is removed"))
def test_learns_to_stop_conceding_against_random_opponent():
    """The learning criterion: after 50 training games the final test concedes at most a quarter of
    what the untrained team concedes in the same test games, for at least 4 of 5 seeds."""
    cfg = compose(["learner=cmac_model", "team.size=1"])
    ok = 0
    for seed in range(5):
        m = Match(1)
        lrn = CMACModel(cfg.learner, m, 0, np.random.default_rng(seed), 50)
        opp = Opponent(1.0)
        test_U = [m.uniforms(np.random.default_rng([seed, 99, g])) for g in range(10)]
        before = sum(lrn.test_game(m, opp, U)[1] for U in test_U)
        train = np.random.default_rng([seed, 1])
        for _ in range(50):
            lrn.train_game(m, opp, m.uniforms(train))
        after = sum(lrn.test_game(m, opp, U)[1] for U in test_U)
        ok += after <= before / 4
    assert ok >= 4


# ---- readings the paper leaves open (docs/reading.md §2.5) -------------------------------------
def test_ties_first_reading():
    qv = np.array([1.0, 5.0, 5.0, 0.0])
    assert {CA.max_random_rule(qv, 0.0, u, 1.0, True) for u in np.linspace(0, 0.99, 20)} == {1}


def test_combine_tried_reading():
    Q = np.zeros((2, 3, 4))
    n_ia = np.zeros((2, 3, 4))
    Q[0, 1, 0], n_ia[0, 1, 0] = -1.0, 3
    Q[1, 2, 0], n_ia[1, 2, 0] = -3.0, 1
    Q[1, 2, 1], n_ia[1, 2, 1] = 2.0, 1
    out = np.zeros(4)
    CA.q_values_tried(Q, n_ia, np.array([1, 2]), out)
    np.testing.assert_allclose(out, [-2.0, 2.0, 0.0, 0.0])
    CA.q_values(Q, np.array([1, 2]), out)
    np.testing.assert_allclose(out, [-2.0, 1.0, 0.0, 0.0])  # the paper's mean over all filters


def test_v_untried_exclude_reading():
    """A losing chain 0 -> 1 -> 2 -> goal against: with untried actions counted (Q = 0) the
    loss never propagates; counting only tried actions it does."""
    for exclude, q1 in ((0, 0.0), (1, -GAMMA)):
        m = make_model(3)
        m["lp"] = np.concatenate([m["lp"], np.zeros(WM.N_LP - m["lp"].shape[0])])
        WM.LP.fields(m["lp"]).v_untried = exclude
        add(m, 0, 0, 1, 0.0)
        add(m, 1, 0, 2, 0.0)
        add(m, 2, 0, 3, -1.0)
        sweep(m, 2)
        assert m["Q"][0, 2, 0] == -1.0
        assert m["Q"][0, 1, 0] == pytest.approx(q1)
        assert m["V"][0, 2] == (-1.0 if exclude else 0.0)


@pytest.mark.parametrize("goal,last_step", [("terminal", "transition"), ("bootstrap", "transition"),
                                            ("terminal", "terminal"), ("terminal", "drop")])
def test_goal_and_last_step_readings(goal, last_step):
    lrn, m = learner(1, goal=goal, last_step=last_step)
    score = lrn.train_game(m, Opponent(0.0), m.uniforms(np.random.default_rng(2)))
    z, term = lrn.filters.z, lrn.Q.shape[1] - 1
    succ, lst = WM.succ_rows(lrn.model), WM.lst_rows(lrn.model)
    used = np.arange(succ.shape[-1]) < lrn.model.succ_n[..., None]
    to_terminal = lst[..., WM.L_COUNT][used & (succ == term)].sum() / z
    goals = sum(score)
    assert goals > 0
    stored = 300 - (1 if last_step == "drop" else 0)
    assert lrn.model.n_ia.sum() == stored * z
    expected = (goals if goal == "terminal" else 0) + (1 if last_step == "terminal" else 0)
    assert to_terminal == expected


def test_restart_window_rule():
    lrn, _ = learner(**{"restart.rule": "window"})
    assert lrn.should_restart([(0, 1), (0, 0), (0, 0), (0, 0), (0, 0)])  # conceded earlier in the window
    lrn2, _ = learner()
    assert not lrn2.should_restart([(0, 1), (0, 0), (0, 0), (0, 0), (0, 0)])  # paper: most recent game only


def test_bad_reading_value_names_the_key():
    with pytest.raises(ValueError, match=r"learner\.ties: 'sideways' is not allowed \(allowed: random \| first\)"):
        learner(ties="sideways")


def test_optimistic_q_init_reading():
    """Untried pairs keep Q = q_init and V starts at q_init (terminal V = 0); a tried pair's Q is
    the model's backup of its successors' (optimistic) values; a reset restores the start."""
    lrn, m = learner(q_init=1.0)
    term = lrn.Q.shape[1] - 1
    assert np.all(lrn.Q[:, :term] == 1.0) and np.all(lrn.model.V[:, :term] == 1.0)
    assert np.all(lrn.Q[:, term] == 0.0) and np.all(lrn.model.V[:, term] == 0.0)
    lrn.train_game(m, Opponent(1.0), m.uniforms(np.random.default_rng(4)))
    untried = lrn.model.n_ia == 0
    assert untried.any() and np.all(lrn.Q[untried & (np.arange(lrn.Q.shape[1]) < term)[None, :, None]] == 1.0)
    tried = lrn.Q[lrn.model.n_ia > 0]
    assert np.all(tried <= 1.0 + 1e-12) and np.all(tried >= -1.0 - 1e-12)
    assert np.any(tried < 1.0)  # discounting makes tried pairs less optimistic than untried ones
    assert np.all(lrn.model.V[:, term] == 0.0)
    lrn.reset()
    assert np.all(lrn.Q[:, :term] == 1.0) and np.all(lrn.model.V[:, term] == 0.0) and lrn.model.n_ia.sum() == 0


def test_default_q_init_is_the_papers_zero():
    lrn, _ = learner()
    assert lrn.q_init == 0.0 and not lrn.Q.any() and not lrn.model.V.any()


def test_polar_filters_reading_plays_and_learns():
    lrn, m = learner(filters="polar")
    assert lrn.filters.z == 20 and lrn.Q.shape[1] == 21 * 20 + 1
    lrn.train_game(m, Opponent(1.0), m.uniforms(np.random.default_rng(5)))
    assert lrn.model.n_ia.sum() == 300 * 20


@pytest.mark.parametrize("key,value,allowed", [("filters", "hex", "single | polar"), ("q_init", "high", "a number")])
def test_bad_filter_design_or_q_init_names_the_key(key, value, allowed):
    from orchestration.config import validate

    with pytest.raises(ValueError, match=rf"learner\.{key}: '{value}' is not allowed \(allowed: {allowed}\)"):
        validate(compose([f"learner.{key}={value}"]))
