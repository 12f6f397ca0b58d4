"""The CMAC model's derived values (learners._world_model: the mean rewards and probabilities in ``lst``,
the Wilson memo ``wil`` and the adjusted probabilities of its key in ``lst``) hold only values
computed from the counts: after real training games the incrementally kept ones equal the ones
rebuilt from the counts (the memo: the values of its key), and one more transition learned on them
gives bit for bit what the reference kernels (which rebuild them first) give."""

import numpy as np
import pytest

from learners import _sweep as SW
from learners import _world_model as WM
from learners.cmac_model import CMACModel
from orchestration.config import compose
from soccer import Match, Opponent

MODEL = ("Q", "V", "Delta", "n_ia", "succ", "succ_n", "lst", "pred", "pred_n", "fill")


def trained(team_size, games=2):
    cfg = compose([f"team.size={team_size}"])
    m = Match(team_size, {"t_end": 400})
    lrn = CMACModel(cfg.learner, m, 0, np.random.default_rng(0), 10)
    rng = np.random.default_rng(3)
    for _ in range(games):
        lrn.train_game(m, Opponent(0.5), m.uniforms(rng))
    return lrn


@pytest.mark.parametrize("team_size", [1, 3])
def test_kept_caches_equal_rebuilt_ones(team_size):
    lrn = trained(team_size)
    rebuilt = lrn.model._replace(lst=lrn.model.lst.copy(), wil=lrn.model.wil.copy(), clean=lrn.model.clean.copy())
    WM.build_caches(rebuilt)
    kept, lst, wil = WM.lst_rows(lrn.model), WM.lst_rows(rebuilt), WM.wil_rows(lrn.model)  # by row
    used = np.arange(lrn.model.succ.shape[2]) < lrn.model.succ_n[..., None]  # list slots in use
    assert used.sum() > 1000
    np.testing.assert_array_equal(kept[used][:, :WM.L_PADJ], lst[used][:, :WM.L_PADJ])
    # every memoised Wilson bound is the bound of its key
    hit = wil[..., WM.W_N] > 0
    assert hit.any() == (team_size == 3)  # only the non-pessimistic 3-player model uses it
    n, c = wil[hit][:, WM.W_N], wil[hit][:, WM.W_COUNT]
    wilson = getattr(SW.wilson_lower, "py_func", SW.wilson_lower)  # the Python function (also without JIT)
    ref = [wilson(ci / ni, ni, 1.96) for ni, ci in zip(n, c)]
    np.testing.assert_array_equal(wil[hit][:, WM.W_BOUND], ref)
    # every memoised adjusted probability is that of its key (n, position of the worst transition)
    checked = 0
    for k, i, a in zip(*np.nonzero(hit)):
        n, worst, p_low = wil[k, i, a, WM.W_N], int(wil[k, i, a, WM.W_WORST]), wil[k, i, a, WM.W_BOUND]
        if n != lrn.model.n_ia[k, i, a]:
            continue  # a stale key: not used until the row is recomputed
        row = kept[k, i, a, :lrn.model.succ_n[k, i, a]]
        d_p, rest = p_low - row[worst, WM.L_PROB], n - row[worst, WM.L_COUNT]
        for m in range(row.shape[0]):
            if m != worst:
                assert row[m, WM.L_PADJ] == row[m, WM.L_PROB] - d_p * row[m, WM.L_COUNT] / rest
                checked += 1
    assert checked > 0 or team_size == 1


@pytest.mark.parametrize("team_size", [1, 3])
def test_learning_on_caches_equals_reference_kernels(team_size):
    lrn = trained(team_size)
    ref = {k: getattr(lrn.model, k).copy() for k in MODEL}
    z, C = lrn.model.V.shape
    # the reference: a copy of the counts and values, with its own queue (derived values rebuilt)
    ref_model = WM.new_model(z, C, lrn.lp, S=lrn.model.succ.shape[2], P=lrn.model.pred.shape[-1])._replace(**ref)
    rng = np.random.default_rng(11)
    total = 0
    for _ in range(20):  # transitions between cells the model knows, some terminal
        assert WM.fits(lrn.model, 1)
        cells = lrn.model.succ[:, :, 0, 0][np.arange(z), rng.integers(0, 3, z)]  # first successors of action 0
        cells_next = rng.integers(0, C - 1, z)
        a, r, terminal = int(rng.integers(0, 4)), float(rng.choice([0.0, 1.0, -1.0])), bool(rng.random() < 0.2)
        n_fast = SW.learn_transition(cells, a, r, cells_next, terminal, lrn.model)
        for k in range(z):
            WM.model_add(ref_model, k, cells[k], a, C - 1 if terminal else cells_next[k], r)
        n_ref = SW.prioritized_sweep(cells, ref_model)
        assert n_fast == n_ref
        total += n_fast
        for k in MODEL:
            got, want = getattr(lrn.model, k), getattr(ref_model, k)
            if k == "lst":  # the counts and their derived values (not the memo of the fast kernels)
                got, want = got[:, :, :WM.L_PADJ], want[:, :, :WM.L_PADJ]  # lst: (z, C, N_L, S, A)
            np.testing.assert_array_equal(got, want, err_msg=k)
    assert total > 100  # the sweeps did work
