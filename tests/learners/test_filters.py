"""CMAC filters as data (paper section 3, Fig. 2): exact cells of the paper's design and of
conjunction filters (sector edges, both sides of each cut, the angle wrap), compiled equals the
plain-Python reference on every preset, one-line errors; Q averaging and the max-random rule."""

import math

import numpy as np
import pytest

from learners import _cmac_action as CA
from learners import filters as F
from learners.filters import component_kinds, make_filters
from orchestration.config import compose


def one(factor, x_value, team_size=1):
    """The cell of a one-factor filter {factors: [factor]} for an input whose component is x_value."""
    f = make_filters(team_size, 20, [{"factors": [factor]}])
    x = np.zeros(16 if team_size == 1 else 24)
    x[f.fcomp[0]] = x_value
    return int(f.cells(x)[0]), F.reference_cell(f, 0, x)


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
    assert one({"component": "ball_dist"}, x) == (cell_a, cell_a)
    assert one({"component": "ball_dist", "offset": True}, x) == (cell_b, cell_b)


@pytest.mark.parametrize(
    "deg,cell_a,cell_b",
    [(0.0, 0, 0), (359.9, 19, 0), (180.0, 10, 10), (10.0, 0, 1), (20.0, 1, 1), (343.0, 19, 19), (352.0, 19, 0)],
)
def test_angle_cells(deg, cell_a, cell_b):
    """Boundary at 0: 359.9 and 0 are separated; rotated by half a cell: they share cell 0."""
    rad = math.radians(deg)
    assert one({"component": "ball_angle"}, rad) == (cell_a, cell_a)
    assert one({"component": "ball_angle", "rotate": True}, rad) == (cell_b, cell_b)


def test_boolean_cells():
    for x in (0.0, 1.0):
        assert one({"component": "has_ball"}, x) == (int(x), int(x))


SECTORS = [-90, -30, -8, -2, 2, 8, 30, 90]


@pytest.mark.parametrize("deg,cell", [
    (0.0, 4), (1.99, 4), (2.0, 5), (7.99, 5), (8.0, 6), (29.9, 6), (30.0, 7), (89.9, 7), (90.0, 8), (179.9, 8),
    (180.0, 0), (269.99, 0), (270.01, 1), (329.99, 1), (330.01, 2), (351.99, 2), (352.01, 3), (357.99, 3), (358.01, 4), (359.99, 4)])
def test_signed_angle_sectors(deg, cell):
    """Cuts at +-2, +-8, +-30, +-90 deg: 9 sectors on the signed angle in [-180, 180); each cut
    starts the next sector (both sides checked; on the negative side 0.01 deg off the edge, as
    360 - x in radians rounds either way), the back sector is split at 180 deg."""
    assert one({"component": "ball_angle", "cuts_deg": SECTORS}, math.radians(deg)) == (cell, cell)


@pytest.mark.parametrize("units,cell", [(0.0, 0), (0.149, 0), (0.15, 1), (0.151, 1), (4.0, 1)])
def test_distance_cuts_in_field_units(units, cell):
    """cuts_units: [0.15] is 0.15 / diagonal in the component's [0, 1] units (both sides of it)."""
    diag = math.hypot(4.0, 2.0)
    x = min(units / diag, 1.0)
    if units == 0.15:
        x = 0.15 / diag  # exactly on the cut: the upper cell
    assert one({"component": "opp1_dist", "cuts_units": [0.15]}, x) == (cell, cell)


def test_joint_conjunction_cell_by_hand():
    """reading=joint: has_ball (2) x ball angle (9) x opponent goal angle (9) x opponent near (2),
    mixed radix in that order: 324 cells."""
    f = make_filters(1, 20, compose(["reading=joint"]).learner.filters)
    assert f.z == 1 and int(f.ncells[0]) == 324
    x = np.zeros(16)
    x[0] = 1.0  # owns the ball
    x[8] = math.radians(5.0)  # ball at +5 deg: sector 5
    x[6] = math.radians(-45.0 % 360)  # goal at -45 deg: sector 1
    x[14] = 0.1 / math.hypot(4.0, 2.0)  # opponent within 0.15 units: cell 0
    assert int(f.cells(x)[0]) == ((1 * 9 + 5) * 9 + 1) * 2 + 0
    x[14] = 0.5
    assert int(f.cells(x)[0]) == ((1 * 9 + 5) * 9 + 1) * 2 + 1


@pytest.mark.parametrize("reading", ["default", "polar", "joint", "joint20n", "ctx", "pairs"])
@pytest.mark.parametrize("team_size", [1, 3])
def test_compiled_cells_equal_the_reference_on_every_preset(reading, team_size):
    cfg = compose([f"reading={reading}"])
    f = make_filters(team_size, 20, cfg.learner.filters)
    rng = np.random.default_rng(4)
    kinds = component_kinds(team_size)
    for _ in range(30):
        x = np.array([rng.integers(0, 2) if k == "bool" else rng.random() * (2 * math.pi if k == "angle" else 1.0)
                      for k in kinds])
        cells = f.cells(x)
        assert np.all((cells >= 0) & (cells < f.ncells))
        assert [F.reference_cell(f, k, x) for k in range(f.z)] == list(cells)


@pytest.mark.parametrize("reading,z1,z3,cells", [
    ("joint", 1, 1, {324}), ("joint20n", 1, 1, {1600}), ("ctx", 32, 48, {4, 40, 42}), ("pairs", 240, 552, None)])
def test_preset_sizes(reading, z1, z3, cells):
    spec = compose([f"reading={reading}"]).learner.filters
    f1, f3 = make_filters(1, 20, spec), make_filters(3, 20, spec)
    assert (f1.z, f3.z) == (z1, z3)
    if cells:
        assert set(f1.ncells) == cells


@pytest.mark.parametrize("spec,message", [
    ([{"factors": [{"component": "bal_angle"}]}], r"learner\.filters\[0\]\.factors\[0\]\.component: 'bal_angle' is not allowed"),
    ([{"factors": [{"component": "ball_angle", "cuts_deg": [10, 5]}]}], r"cuts_deg: \[10, 5\] is not allowed \(allowed: a strictly increasing"),
    ([{"factors": [{"component": "ball_angle", "cuts_deg": [0, 180]}]}], r"cuts_deg: .* \(-180, 180\) degrees"),
    ([{"factors": [{"component": "ball_dist", "rotate": True}]}], r"factors\[0\]\.rotate: True is not allowed"),
    ([{"factors": [{"component": "ball_angle", "cells": 1}]}], r"factors\[0\]\.cells: 1 is not allowed \(allowed: an integer >= 2\)"),
    ([{"design": "hex"}], r"learner\.filters\[0\]\.design: 'hex' is not allowed \(allowed: single \| polar \| pairs\)"),
    ([{"factors": []}], r"learner\.filters\[0\]\.factors: \[\] is not allowed"),
    ([], r"learner\.filters: \[\] is not allowed"),
    ([{"factors": [{"component": "ball_dist"}] * 9}], r"learner\.filters: 'a filter of \d+ cells' is not allowed"),
    ([{"factors": [{"component": "ball_dist", "cuts": [0.2], "cells": 3}]}],
     r"factors\[0\]\.cells: 3 is not allowed \(allowed: a dist component with cuts takes component \| cuts\)$"),
    ([{"factors": [{"component": "ball_dist", "cuts_units": [1, 9]}]}],
     r"cuts_units: \[1, 9\] is not allowed \(allowed: a strictly increasing list of numbers in \(0, 4.47214\) field"),
    ([{"factors": [{"component": "mate1_dist"}]}], r"factors\[0\]\.component: 'mate1_dist' is not allowed \(allowed: has_ball \|"),
    ([{"factors": [{"cells": 3}]}], r"factors\[0\]\.component: missing \(allowed: has_ball \|"),
    ([{"factors": [5]}], r"factors\[0\]: 5 is not allowed \(allowed: a factor \{component: NAME, \.\.\.\}\)$"),
    ([{"design": "polar", "n_c": True}], r"learner\.filters\[0\]\.n_c: True is not allowed \(allowed: an integer >= 2\)$"),
    ([{"design": "polar", "with": [{"component": "ball_dist", "offset": 1}]}],
     r"learner\.filters\[0\]\.with\[0\]\.offset: 1 is not allowed \(allowed: true \| false\)$"),
    ([{"x": 1}], r"learner\.filters\[0\]: \{'x': 1\} is not allowed \(allowed: \{factors: \[\.\.\.\]\} \| \{design:"),
    (5, r"learner\.filters: 5 is not allowed \(allowed: single \| polar \| a non-empty list"),
])
def test_bad_filter_specs_are_one_line(spec, message):
    with pytest.raises(ValueError, match=message) as exc:
        make_filters(1, 20, spec)
    assert "\n" not in str(exc.value)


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
    CA.q_values(Q, np.array([1, 2]), out)
    np.testing.assert_allclose(out, [2.0, 2.0, 2.0, 2.0])


def test_max_random_ties_uniform_and_exploration():
    qv = np.array([1.0, 5.0, 5.0, 0.0])
    picks = [CA.max_random(qv, 0.0, u, 1.0) for u in np.linspace(0, 0.999, 100)]
    assert set(picks) == {1, 2} and abs(picks.count(1) - 50) <= 1
    assert CA.max_random(qv, 0.95, 0.0, 0.9) == 0  # coin >= P_max: random action floor(u * 4)
    assert CA.max_random(qv, 0.95, 0.99, 0.9) == 3
    assert CA.max_random(np.array([0.0, 0.0, 1.0, 0.0]), 0.3, 0.7, 1.0) == 2


@pytest.mark.parametrize("team_size,z", [(1, 20), (3, 28)])
def test_polar_design_pairs_each_distance_with_its_angle(team_size, z):
    f = make_filters(team_size, 20, "polar")
    assert f.z == z
    nfac = np.diff(f.fstart)
    two = f.fcomp[f.fstart[:-1]][nfac == 2]  # the first component of each 2-D filter
    assert list(two[::2]) == [3, 5, 7, 9, 11] + list(range(14, 14 + 2 * (2 * team_size - 1), 2))
    assert list(f.fcomp[f.fstart[:-1]][nfac == 1]) == [0, 0, 1, 1, 2, 2, 13, 13]  # Booleans, ball speed: 1-D
    assert set(f.ncells[nfac == 2][::2]) == {400} and set(f.ncells[nfac == 2][1::2]) == {420}


def test_polar_cells_by_hand():
    """Ball at distance 0.53, angle 359.9 deg (components 7, 8): the grid cell is
    dist_cell * n_c + angle_cell on both grids."""
    f = make_filters(1, 20, "polar")
    x = np.zeros(16)
    x[7], x[8] = 0.53, math.radians(359.9)
    cells = f.cells(x)
    k = int(np.flatnonzero(f.fcomp[f.fstart[:-1]] == 7)[0])
    k_off = k + 1
    assert cells[k] == 10 * 20 + 19  # distance cell 10, angle cell 19 (boundary at 0)
    assert cells[k_off] == 11 * 20 + 0  # offset distance cell 11, rotated angle cell 0
    assert np.all(cells < f.ncells)


def test_every_grammar_key_says_its_allowed_values():
    """An error at any key of the grammar names that key's allowed values (no key without them)."""
    for model in {m for m in F._TAGS.values() if m is not None}:
        for name, field in model.model_fields.items():
            assert any(isinstance(m, F.Allowed) for m in field.metadata), f"{model.__name__}.{name}"


def test_a_grammar_entry_builds_what_its_words_say():
    """The three entry forms by hand: one filter of two factors, a design conjoined with a factor."""
    one = make_filters(1, 20, [{"factors": [{"component": "has_ball"}, {"component": "ball_dist", "cells": 5}]}])
    assert (one.z, list(one.ncells), one.labels) == (1, [10], ("has_ball x ball_dist/5",))
    split = make_filters(1, 20, [{"design": "single", "n_c": 4, "with": [{"component": "has_ball"}]}])
    assert split.z == 32 and all(label.endswith(" x has_ball") for label in split.labels)
    assert list(split.ncells[:2]) == [4, 4]  # has_ball's two Boolean filters, each split by possession


def test_bad_filter_design():
    with pytest.raises(ValueError, match=r"learner\.filters: 'hex' is not allowed \(allowed: single \| polar \| a non-empty list"):
        make_filters(1, 20, "hex")


def test_q_values_is_the_filter_mean_bit_for_bit():
    """The register sums give exactly the plain mean: sums in filter order, then / z."""
    rng = np.random.default_rng(8)
    Q = rng.normal(size=(48, 11, 4)) * 10.0 ** rng.integers(-8, 3, (48, 11, 4))
    cells = rng.integers(0, 11, 48)
    got = np.zeros(4)
    CA.q_values(Q, cells, got)
    want = np.zeros(4)
    for k in range(48):
        want += Q[k, cells[k]]
    assert got.tobytes() == (want / 48).tobytes()
