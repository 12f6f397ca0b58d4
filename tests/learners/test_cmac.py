"""CMAC filters (paper section 3, Fig. 2): exact cells, ranges, counts; Q averaging and the
max-random rule."""

import math

import numpy as np
import pytest

from learners import _cmac as CK
from learners.cmac import component_kinds, make_filters


@pytest.mark.parametrize("team_size,z", [(1, 32), (3, 48)])
def test_two_filters_per_component(team_size, z):
    f = make_filters(team_size, 20)
    assert f.z == z
    assert len(component_kinds(team_size)) == z // 2


@pytest.mark.parametrize(
    "x,cell_a,cell_b",
    [(0.0, 0, 0), (1.0, 19, 20), (0.5, 10, 10), (0.52, 10, 10), (0.53, 10, 11), (0.024, 0, 0), (0.026, 0, 1)],
)
def test_distance_cells(x, cell_a, cell_b):
    assert CK.filter_cell(x, CK.FK_DIST, 20) == cell_a
    assert CK.filter_cell(x, CK.FK_DIST_OFF, 20) == cell_b


@pytest.mark.parametrize(
    "deg,cell_a,cell_b",
    [(0.0, 0, 0), (359.9, 19, 0), (180.0, 10, 10), (10.0, 0, 1), (20.0, 1, 1), (343.0, 19, 19), (352.0, 19, 0)],
)
def test_angle_cells(deg, cell_a, cell_b):
    """Boundary at 0: 359.9 and 0 are separated; rotated by half a cell: they share cell 0."""
    rad = math.radians(deg)
    assert CK.filter_cell(rad, CK.FK_ANGLE, 20) == cell_a
    assert CK.filter_cell(rad, CK.FK_ANGLE_ROT, 20) == cell_b


def test_boolean_cells():
    for x in (0.0, 1.0):
        assert CK.filter_cell(x, CK.FK_BOOL, 20) == int(x)


@pytest.mark.parametrize("team_size", [1, 3])
def test_active_cells_in_range(team_size):
    from soccer import Match, Opponent

    f = make_filters(team_size, 20)
    m = Match(team_size, {"t_end": 400})
    rng = np.random.default_rng(3)
    U = m.uniforms(rng)
    opp = Opponent(0.5)
    seen = np.zeros(f.z, bool)
    for t in range(400):
        obs = m.observe()
        for i in range(m.n):
            cells = f.cells(obs[i])
            assert np.all(cells >= 0) and np.all(cells < f.ncells)
            seen |= cells > 0
        opp.act(m, 0, U[t])
        opp.act(m, 1, U[t])
        m.step(m.actions, U[t])
    assert seen.sum() > f.z // 2  # the filters really move with the game


def test_q_values_average_over_filters():
    Q = np.zeros((2, 3, 4))
    Q[0, 1] = [1.0, 2.0, 3.0, 4.0]
    Q[1, 2] = [3.0, 2.0, 1.0, 0.0]
    out = np.zeros(4)
    CK.q_values(Q, np.array([1, 2]), out)
    np.testing.assert_allclose(out, [2.0, 2.0, 2.0, 2.0])


def test_max_random_ties_uniform_and_exploration():
    qv = np.array([1.0, 5.0, 5.0, 0.0])
    picks = [CK.max_random(qv, 0.0, u, 1.0) for u in np.linspace(0, 0.999, 100)]
    assert set(picks) == {1, 2} and abs(picks.count(1) - 50) <= 1
    assert CK.max_random(qv, 0.95, 0.0, 0.9) == 0  # coin >= P_max: random action floor(u * 4)
    assert CK.max_random(qv, 0.95, 0.99, 0.9) == 3
    assert CK.max_random(np.array([0.0, 0.0, 1.0, 0.0]), 0.3, 0.7, 1.0) == 2


@pytest.mark.parametrize("team_size,z", [(1, 20), (3, 28)])
def test_polar_design_pairs_each_distance_with_its_angle(team_size, z):
    f = make_filters(team_size, 20, "polar")
    assert f.z == z
    kinds = list(f.kind)
    assert kinds.count(CK.FK_BOOL) == 6 and kinds.count(CK.FK_DIST) == 1 and kinds.count(CK.FK_DIST_OFF) == 1
    polar = f.comp[f.kind == CK.FK_POLAR]
    assert list(polar) == [3, 5, 7, 9, 11] + list(range(14, 14 + 2 * (2 * team_size - 1), 2))
    assert list(f.comp[f.kind == CK.FK_DIST]) == [13]  # the ball speed stays a 1-D filter
    assert set(f.ncells[f.kind == CK.FK_POLAR]) == {400} and set(f.ncells[f.kind == CK.FK_POLAR_OFF]) == {420}


def test_polar_cells_by_hand():
    """Ball at distance 0.53, angle 359.9 deg (components 7, 8): the grid cell is
    dist_cell * n_c + angle_cell on both grids."""
    f = make_filters(1, 20, "polar")
    x = np.zeros(16)
    x[7], x[8] = 0.53, math.radians(359.9)
    cells = f.cells(x)
    k = int(np.flatnonzero((f.comp == 7) & (f.kind == CK.FK_POLAR))[0])
    k_off = int(np.flatnonzero((f.comp == 7) & (f.kind == CK.FK_POLAR_OFF))[0])
    assert cells[k] == 10 * 20 + 19  # distance cell 10, angle cell 19 (boundary at 0)
    assert cells[k_off] == 11 * 20 + 0  # offset distance cell 11, rotated angle cell 0
    assert np.all(cells < f.ncells)


def test_bad_filter_design():
    with pytest.raises(ValueError, match=r"learner\.filters: 'hex' is not allowed \(allowed: single \| polar\)"):
        make_filters(1, 20, "hex")


def test_q_values_is_the_filter_mean_bit_for_bit():
    """The register sums give exactly the plain mean: sums in filter order, then / z."""
    rng = np.random.default_rng(8)
    Q = rng.normal(size=(48, 11, 4)) * 10.0 ** rng.integers(-8, 3, (48, 11, 4))
    cells = rng.integers(0, 11, 48)
    got = np.zeros(4)
    CK.q_values(Q, cells, got)
    want = np.zeros(4)
    for k in range(48):
        want += Q[k, cells[k]]
    assert got.tobytes() == (want / 48).tobytes()
