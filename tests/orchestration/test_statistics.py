"""orchestration.statistics: the estimators over (seeds x phases) arrays, against oracles
computed by hand (constant samples, a two-seed bootstrap enumerated, separated samples)."""

import itertools
import math

import numpy as np
import pytest

from orchestration import statistics as stats


def floats(triple):
    return tuple(float(x) for x in triple)


def test_seed_mean_is_the_mean_over_rows():
    values = np.array([[0, 2, 1], [2, 2, 0], [1, 2, 2.0]])
    np.testing.assert_array_equal(stats.seed_mean(values), [1.0, 2.0, 1.0])
    assert float(stats.seed_mean([1, 2])) == 1.5
    with pytest.raises(ValueError, match="no seeds"):
        stats.seed_mean(np.zeros((0, 3)))


def test_a_constant_sample_has_a_zero_width_interval():
    mean, lo, hi = stats.interval(np.full((5, 3), 1.5), 0, 200)
    for x in (mean, lo, hi):
        np.testing.assert_array_equal(x, [1.5, 1.5, 1.5])
    d = stats.difference_interval(np.full(4, 2.0), np.full(3, 0.5), 0, 200)
    assert floats(d) == (1.5, 1.5, 1.5) and stats.direction(*floats(d)[1:]) == 1
    assert floats(stats.interval([7.0], 0, 50)) == (7.0, 7.0, 7.0)  # one seed: nothing to resample


def test_two_seeds_bootstrap_distribution_is_the_enumerated_one():
    """Seeds [0, 4]: a resample of two is (0,0), (0,4), (4,0) or (4,4), each 1/4, so the
    resampled mean is 0, 2 or 4 with probabilities 1/4, 1/2, 1/4."""
    values = np.array([0.0, 4.0])
    exact: dict[float, float] = {}
    for pick in itertools.product(range(2), repeat=2):
        m = float(values[list(pick)].mean())
        exact[m] = exact.get(m, 0.0) + 0.25
    assert exact == {0.0: 0.25, 2.0: 0.5, 4.0: 0.25}
    boots = stats.bootstrap_means(values, 0, 4000)
    assert boots.shape == (4000,) and set(np.unique(boots)) == set(exact)
    for m, p in exact.items():
        assert abs(np.mean(boots == m) - p) < 0.03  # 4000 draws: a frequency's sd is below 0.008
    # 95%: the 2.5% and 97.5% quantiles lie in the end atoms (25% each): [0, 4]
    assert floats(stats.interval(values, 0, 4000)) == (2.0, 0.0, 4.0)
    # 40%: the 30% and 70% quantiles lie in the middle atom (from 25% to 75%): [2, 2]
    assert floats(stats.interval(values, 0, 4000, level=0.4)) == (2.0, 2.0, 2.0)


def test_seeds_are_resampled_as_whole_rows():
    values = np.array([[0.0, 0.0, 1.0], [4.0, 8.0, 1.0]])  # phase 2 = 2 x phase 1; phase 3 constant
    boots = stats.bootstrap_means(values, 3, 500)
    assert boots.shape == (500, 3)
    np.testing.assert_array_equal(boots[:, 1], 2 * boots[:, 0])  # a resampled seed brings all its phases
    np.testing.assert_array_equal(boots[:, 2], 1.0)
    mean, lo, hi = stats.interval(values, 3, 4000)
    np.testing.assert_array_equal(lo, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(hi, [4.0, 8.0, 1.0])


def test_the_same_seed_gives_the_same_interval_whatever_was_drawn_before():
    values = np.arange(12.0).reshape(4, 3) ** 1.5
    name = (7, "band", "paper", 1, "cmac_model", 1.0)
    first = stats.interval(values, name, 300)
    stats.interval(values, 7, 300)  # other estimates in between draw from their own streams
    stats.bootstrap_means(values, 8, 1000)
    again = stats.interval(values, name, 300)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    boots = stats.bootstrap_means(values, name, 300)
    assert not np.array_equal(boots, stats.bootstrap_means(values, (7, "band", "paper", 1, "cmac_model", 0.5), 300))
    assert not np.array_equal(stats.bootstrap_means(values, 1, 300), stats.bootstrap_means(values, 2, 300))
    # labels of any kind (negative ints, strings) make a seed; the tuple (7,) is the int 7's stream
    np.testing.assert_array_equal(stats.bootstrap_means(values, (-3, "x"), 10), stats.bootstrap_means(values, (-3, "x"), 10))
    np.testing.assert_array_equal(stats.bootstrap_means(values, (7,), 10), stats.bootstrap_means(values, 7, 10))


def test_difference_of_means_of_well_separated_samples():
    """Every resampled mean of [10, 11, 12] lies in [10, 12], of [0, 1, 2] in [0, 2]: the
    difference's interval lies in [8, 12] and above 0."""
    a, b = np.array([10.0, 11.0, 12.0]), np.array([0.0, 1.0, 2.0])
    d, lo, hi = floats(stats.difference_interval(a, b, 0, 2000))
    assert d == 10.0 and 8.0 <= lo < d < hi <= 12.0 and stats.direction(lo, hi) == 1
    d, lo, hi = floats(stats.difference_interval(b, a, 0, 2000))
    assert d == -10.0 and -12.0 <= lo < d < hi <= -8.0 and stats.direction(lo, hi) == -1
    d, lo, hi = floats(stats.difference_interval(b, b.copy(), 0, 2000))  # one sample twice: no direction
    assert d == 0.0 and lo < 0 < hi and stats.direction(lo, hi) == 0
    # one seed each: the difference itself
    assert floats(stats.difference_interval([3.0], [1.0], 0, 100)) == (2.0, 2.0, 2.0)


def test_the_interval_always_holds_its_mean():
    """The one clamping rule: a right-skewed sample's bootstrap puts 55% of its mass below the
    mean, so its 49% and 51% quantiles (a 2% interval) both lie below the mean; the interval's
    top end is then the mean itself, its bottom end the quantile."""
    values = np.array([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 200.0])
    boots = stats.bootstrap_means(values, 0, 4000)
    raw_lo, raw_hi = np.quantile(boots, [0.49, 0.51])
    assert raw_lo <= raw_hi < values.mean()
    mean, lo, hi = floats(stats.interval(values, 0, 4000, level=0.02))
    assert (mean, lo, hi) == (values.mean(), raw_lo, values.mean())
    for level in (0.5, 0.9, 0.95, 0.99):  # and at every level: lo <= mean <= hi
        m, lo, hi = stats.interval(values, 1, 500, level)
        assert lo <= m <= hi


def test_direction():
    assert [stats.direction(*x) for x in ((0.1, 2), (-2, -0.1), (0, 1), (-1, 0), (0, 0))] == [1, -1, 0, 0, 0]


# ---- bounded means: Wilson and Newcombe, in closed form ----------------------------------------
Z = stats.Z95


def test_wilson_at_the_boundaries_has_width():
    lo, hi = stats.wilson(20, 20)
    assert hi == 1.0 and lo == pytest.approx(20 / (20 + Z * Z))  # p = 1: lo = n / (n + z^2)
    lo, hi = stats.wilson(0, 20)
    assert lo == 0.0 and hi == pytest.approx(Z * Z / (20 + Z * Z))
    assert stats.wilson(0, 0) == (0.0, 1.0)
    lo, hi = stats.wilson(10, 20)  # p = 1/2: centre 1/2, half z sqrt(1/(4n) + z^2/(4n^2)) / (1 + z^2/n)
    half = Z * math.sqrt(0.25 / 20 + Z * Z / 1600) / (1 + Z * Z / 20)
    assert (lo, hi) == pytest.approx((0.5 - half, 0.5 + half))


def test_bounded_mean_interval_never_has_zero_width():
    mean, lo, hi = stats.bounded_mean_interval(np.full(20, 2.0), 0, 2)
    assert (mean, hi) == (2.0, 2.0) and lo == pytest.approx(2 * 20 / (20 + Z * Z))  # 1.68
    mean, lo, hi = stats.bounded_mean_interval(np.zeros(20), 0, 2)
    assert (mean, lo) == (0.0, 0.0) and hi == pytest.approx(2 * Z * Z / (20 + Z * Z))  # 0.32
    mean, lo, hi = stats.bounded_mean_interval(np.ones(20), 0, 2)  # every seed a tie
    assert mean == 1.0 and lo < 1.0 < hi
    with pytest.raises(ValueError, match="outside"):
        stats.bounded_mean_interval([3.0], 0, 2)


def test_newcombe_difference_combines_the_two_wilson_intervals():
    a, b = np.full(20, 2.0), np.zeros(20)
    d, lo, hi = stats.bounded_difference_interval(a, b, 0, 2)
    la = 20 / (20 + Z * Z)
    ub = Z * Z / (20 + Z * Z)
    assert d == 2.0 and hi == pytest.approx(2.0)
    assert lo == pytest.approx(2 * (1 - math.sqrt((1 - la) ** 2 + ub ** 2)))
    d, lo, hi = stats.bounded_difference_interval(np.full(20, 2.0), np.full(20, 2.0), 0, 2)  # 20 of 20 each
    assert d == 0.0 and lo < 0 < hi and lo == pytest.approx(-hi)


# ---- the best phase ------------------------------------------------------------------------------
def test_held_out_best_by_hand_two_seeds():
    # seed 0's best phase is 0 (+3), seed 1's is 1 (+1); each scores the other's choice 0
    gf = np.array([[3.0, 0.0], [0.0, 1.0]])
    got = stats.held_out_best(gf, np.zeros((2, 2)))
    assert (got["goals_for"], got["goals_against"], got["diff"]) == (0.0, 0.0, 0.0)
    assert float((gf.mean(axis=0)).max()) == 1.5  # the naive best
    np.testing.assert_array_equal(got["phase_share"], [0.5, 0.5])


def test_held_out_best_by_hand_three_seeds():
    # (goals for, against) per seed and phase; the six (choose, score) halvings worked by hand:
    # {0}->{1,2} -0.5, {1,2}->{0} +7, {1}->{0,2} -3, {0,2}->{1} -1, {2}->{0,1} +3, {0,1}->{2} 0
    gf = np.array([[2.0, 7.0], [1.0, 3.0], [0.0, 2.0]])
    ga = np.array([[2.0, 0.0], [0.0, 4.0], [6.0, 2.0]])
    got = stats.held_out_best(gf, ga)
    assert got["diff"] == pytest.approx(5.5 / 6) and got["goals_for"] == pytest.approx(20.5 / 6)
    assert got["goals_against"] == pytest.approx(2.5)
    assert np.isnan(stats.held_out_best(gf[:1], ga[:1])["diff"])  # one seed: nothing to hold out


def test_held_out_best_equals_the_best_when_every_seed_agrees():
    gf = np.tile([1.0, 5.0, 2.0], (8, 1)) + np.arange(8)[:, None]  # phase 1 best for every seed
    ga = np.zeros_like(gf)
    got = stats.held_out_best(gf, ga, max_splits=30, seed=3)  # C(8, 4) = 70 > 30: random halvings
    assert got["diff"] == pytest.approx(float((gf - ga).mean(axis=0).max()))


def test_held_out_bootstrap_never_scores_a_seed_on_itself():
    # every seed has a phase of its own where it scores 100: chosen on a half, such a phase is 0
    # on the other half, whatever the resample; a copy of a seed on both sides would show
    n = 6
    gf = 100.0 * np.eye(n)
    boots = stats.held_out_bootstrap(gf, np.zeros((n, n)), 0, 2000)
    assert boots.size > 1900 and np.all(boots == 0.0)
    assert stats.held_out_best(gf, np.zeros((n, n)))["diff"] == 0.0
    assert float(gf.mean(axis=0).max()) == pytest.approx(100 / 6)  # the naive best's winner's curse


def test_argmax_bootstrap_resamples_the_choice():
    gf = np.array([[3.0, 0.0], [0.0, 1.0]])
    got = stats.argmax_bootstrap(gf, np.zeros((2, 2)), 0, 4000)
    assert got["phase"] == 0 and got["goals_for"][0] == 1.5
    # resamples: s0 s0 -> phase 0, 3; s1 s1 -> phase 1, 1; s0 s1 -> phase 0, 1.5
    assert got["goals_for"][1:] == (1.0, 3.0)
    flat = stats.argmax_bootstrap(np.ones((5, 3)), np.zeros((5, 3)), 0, 500)
    assert flat["phase"] == 0 and flat["diff"] == (1.0, 1.0, 1.0)  # ties: the first phase


def test_iqm_and_stratified_interval():
    assert stats.iqm(np.arange(1, 9)) == 4.5  # the middle half 3, 4, 5, 6
    assert stats.iqm([7.0]) == 7.0
    point, lo, hi = stats.stratified_interval([np.full(4, 1.0), np.full(3, 2.0)], np.mean, 0, 300)
    assert (point, lo, hi) == (pytest.approx(10 / 7),) * 3  # within-stratum resampling keeps each mean
    point, lo, hi = stats.stratified_interval([np.array([0.0, 2.0]), np.array([1.0, 1.0])], np.mean, 1, 2000)
    assert point == 1.0 and lo == pytest.approx(0.5) and hi == pytest.approx(1.5)


def test_mover_with_two_strata_is_newcombe():
    a, b = np.array([2, 2, 1, 0, 2.0]), np.array([0, 1, 1, 0, 0, 2.0])
    pa, la, ua = stats.bounded_mean_interval(a, 0, 2)
    pb, lb, ub = stats.bounded_mean_interval(b, 0, 2)
    d = pa - pb
    newcombe = (d, d - math.sqrt((pa - la) ** 2 + (ub - pb) ** 2), d + math.sqrt((ua - pa) ** 2 + (pb - lb) ** 2))
    assert stats.bounded_difference_interval(a, b, 0, 2) == pytest.approx(newcombe, abs=1e-12)
    assert stats.mover([(pa, la, ua), (pb, lb, ub)], [1, -1]) == pytest.approx(newcombe, abs=1e-12)


def test_a_stratified_mean_keeps_a_width_at_twenty_of_twenty():
    """Two opponents, each 20 wins of 20 (2.00 points): each Wilson interval is [1.68, 2.00]
    (2 * 20 / (20 + z^2)), so the mean over the two is 2.00 [2 - sqrt(2 (0.16)^2), 2.00];
    the stratified bootstrap of the same cells claims [2.00, 2.00]."""
    wins = [np.full(20, 2.0), np.full(20, 2.0)]
    lo20 = 2 * 20 / (20 + stats.Z95 ** 2)
    mean, lo, hi = stats.stratified_mean_interval(wins, 0, 2)
    assert (mean, hi) == (2.0, 2.0) and lo == pytest.approx(2 - math.sqrt(2 * (0.5 * (2 - lo20)) ** 2), abs=1e-12)
    assert lo < 2.0
    assert floats(stats.stratified_interval(wins, np.mean, 0, 200)) == (2.0, 2.0, 2.0)
    # one 20-of-20 cell and one 0-of-20 cell: 1.00 [1 - 0.16, 1 + 0.16] (each side one cell's width)
    mean, lo, hi = stats.stratified_mean_interval([np.full(20, 2.0), np.zeros(20)], 0, 2)
    assert mean == 1.0 and lo == pytest.approx(1 - (2 - lo20) / 2) and hi == pytest.approx(1 + (2 - lo20) / 2)


def test_pooling_and_stratifying_the_opponents_disagree():
    """Five opponents, final points of two learners: pooled into 100 seeds a side, Newcombe's
    interval holds 0; the mean of the opponents' means with each opponent's Wilson interval
    combined lies below 0. The oracle is the MOVER formula over the five Wilson intervals."""
    def cell(*parts):
        return np.array([v for v, k in parts for _ in range(k)], float)
    a = [cell((2, 5), (0, 15)), cell((0, 20)), cell((0, 20)), cell((0, 20)), cell((1, 18), (0, 2))]
    b = [cell((2, 19), (0, 1)), cell((0, 20)), cell((0, 20)), cell((0, 20)), cell((2, 3), (1, 4), (0, 13))]
    _, lo, hi = stats.bounded_difference_interval(np.concatenate(a), np.concatenate(b), 0, 2)
    assert lo < 0 < hi
    ea = [stats.bounded_mean_interval(x, 0, 2) for x in a]
    eb = [stats.bounded_mean_interval(x, 0, 2) for x in b]
    d = sum(p for p, _, _ in ea) / 5 - sum(p for p, _, _ in eb) / 5
    upper = d + math.sqrt(sum(((u - p) / 5) ** 2 for p, _, u in ea) + sum(((p - l) / 5) ** 2 for p, l, _ in eb))
    got = stats.stratified_difference_interval(a, b, 0, 2)
    assert got[0] == pytest.approx(d) and got[2] == pytest.approx(upper) and upper < 0
    assert got[0] == pytest.approx(-0.2)


def test_the_paired_sign_rule_on_a_hand_made_pair():
    """Five seeds' points before and after: up, up, up, unchanged, down: 3 up of the 4 that
    changed, Wilson(3, 4); an unchanged pair says nothing; nothing changed: (0, 1)."""
    before, after = [0, 1, 0, 2, 2], [2, 2, 1, 2, 1]
    ups, downs, lo, hi = stats.sign_interval(before, after)
    assert (ups, downs) == (3, 1) and (lo, hi) == stats.wilson(3, 4)
    z = stats.Z95
    p, n = 0.75, 4
    centre, half = (p + z * z / (2 * n)) / (1 + z * z / n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert (lo, hi) == pytest.approx((centre - half, centre + half))
    assert stats.sign_interval([1, 1], [1, 1]) == (0, 0, 0.0, 1.0)
    assert stats.sign_interval([0] * 16, [2] * 16)[2] > 0.5  # 16 up of 16: Wilson above 1/2
