"""The CMAC model's sparse world models (paper section 3, "Learning with WMs").

One independent model per filter k: the transitions between its active cells counted per action,
C_i^k(a) and C_ij^k(a), and their summed rewards, from which the sweep
(:mod:`learners._sweep`) estimates P_k(c_j | c_i, a) and R_k(c_i, a, c_j). Arrays (allocated by
:func:`new_model`, the lists grown on demand by :func:`grown`; ``C`` = max cells + 1, the last
cell ``C - 1`` being the absorbing terminal cell of goal transitions, V = 0; ``A`` actions):

* ``Q`` (z, C, A), ``V`` (z, C), ``Delta`` (z, C) float64; ``n_ia`` (z, C, A) = C_i^k(a);
* successor rows ``succ`` (z, C, S, A) / ``succ_n`` (z, C, A) int64, in first-seen order, and
  beside them ``lst`` (z, C, N_L, S, A) float64: each successor's count C_ij^k(a), reward sum,
  mean reward and probability (``L_*``; S <= C grows with the longest row: sparse in the number
  of cells). The action is the last axis: entry m of the four rows of a cell (k, i) is adjacent,
  so the sweep reads one field of entry m of all four actions as one vector (the four actions
  of a cell in vector lanes, :mod:`learners._sweep`), and a field of a cell's entries is
  contiguous (a sweep reads the few cache lines of the fields it uses); :func:`succ_rows`,
  :func:`lst_rows` and :func:`wil_rows` give the same arrays as views by row, (z, C, A, S[,
  N_L]);
* predecessor rows ``pred`` (z, C, P) / ``pred_n`` (z, C) int64 (P <= C, grown likewise), the
  appendix's Preds_k(j); ``fill`` int64 (N_FILL,): the longest predecessor and successor rows so
  far;
* the Wilson memo ``wil`` (z, C, N_W, A) float64 of the non-pessimistic update (``W_*``);
* the clean-row sets ``clean`` uint64 (z, W, A), W = :func:`set_words` (C): bit i % 64 of ``clean[k,
  i // 64, a]`` set when Q_k(i, a) is what the Q-update would compute now, cleared by every count
  of (k, i, a) and by every change of the value of a successor of (k, i, a) (the sweep skips clean
  rows: :mod:`learners._sweep`), and the predecessor sets ``pset`` uint64 (z, C, W, A): bit i % 64
  of ``pset[k, j, i // 64, a]`` set when j is a successor of (k, i, a), so that a change of V_k(j)
  clears its predecessors' rows with one AND-NOT per word and action (W words a filter: one up
  to 64 cells; :func:`clean_flags` gives the sets as flags per cell);
* the priority queue of the sweep: an indexed binary max-heap over (k, c) pairs, ``heap`` /
  ``hpos`` int64 (z * C,), ``hpri`` float64 (z * C,), ``hsize`` int64 (1,).

All of them, the parameters ``lp`` float64 (N_LP,) (read by name: ``named``) and the sweep's scratch ``vbuf``
float64 (S, A) are held in one :data:`Model`, the structure the kernels take. Code that writes Q or
V itself (not through the sweep) must empty ``clean`` (:func:`clear_model` does).

Sparse in the number of cells: a (filter, cell, action) row lists its successors in the order
they were first seen, at most S of them, and a cell lists its predecessors likewise, at most P
of them, so memory grows with what was seen, not with cells x cells. Lists and their order are
those of a dense model, so every sum runs in the same order: results are bit for bit the dense
model's (tests/learners/test_cmac_sparse.py). The game loop stops before a step that might not
fit (:func:`fits`: a step adds at most one entry per learning player to any list) and the
wrapper grows the arrays (:func:`grown`), then resumes at the same step.
"""

from collections import namedtuple

import numpy as np
from numba import njit

from learners._cmac_action import CMAC_LP
from soccer import _kernels as SK
from soccer._layout import Layout

#: The CMAC model's arrays (module docstring), its parameters ``lp`` float64 (N_LP,), ``vbuf``
#: float64 (S, A), the sweep's scratch, and the clean-row sets ``clean`` uint64 (z, W, A) with the
#: predecessor sets ``pset`` uint64 (z, C, W, A).
Model = namedtuple("Model", ("Q", "V", "Delta", "n_ia", "succ", "succ_n", "lst", "wil", "pred", "pred_n", "fill",
                             "heap", "hpos", "hpri", "hsize", "lp", "vbuf", "clean", "pset"))

# the learner parameter vector ``lp`` (float64) of the CMAC model: the learner.* settings
# (learners.cmac_model.CMACModelConf; soccer.schema.pack builds it: a choice is its option's
# index, a flag 0 / 1), after the parameters every CMAC kernel reads (CMAC_LP); a kernel reads
# them by name, ``p = named(lp)``: ``p.u_max``
LP = Layout(CMAC_LP)
LP.slot("epsilon")  # epsilon, the sweep's cutoff
LP.slot("u_max")  # U_max, the updates per sweep
LP.slot("non_pessimistic")  # 1: non-pessimistic value functions
LP.slot("z_alpha")  # z_alpha of the non-pessimistic update
# readings the paper leaves open (the defaults, all 0, are the project's reading)
LP.slot("ties")  # 0: ties broken uniformly at random; 1: the first maximal action
LP.slot("combine")  # 0: Q(x, a) = mean over all filters; 1: mean over the filters that tried (f_k, a)
LP.slot("v_untried")  # 0: V_k(c) = max over all actions (untried: Q = 0); 1: over tried actions only
LP.slot("goal")  # 0: a goal is terminal; 1: bootstrapped from the kick-off state
LP.slot("last_step")  # the game's last transition: 0 stored like any other; 1 terminal; 2 not stored
LP.slot("q_floor")  # a Q-value below this in magnitude is stored as 0 (0: none, the exact arithmetic)
N_LP = LP.size
#: ``named(lp)``: the parameters float64 (N_LP,) as one record, a field one load (Layout.reader)
named = LP.reader()

F_PRED = 0  # fill[F_PRED]: the longest predecessor list
F_ROW = 1  # fill[F_ROW]: the longest successor row
N_FILL = 2

# ``lst`` float64 (z, C, N_L, S, A) holds, for the m-th successor j = succ[k, i, m, a] in list
# order: C_ij(a), R_ij(a) (the model's counts and reward sums), two values the sweep
# reads instead of recomputing them: R_ij(a) / C_ij(a) and C_ij(a) / C_i(a), exactly as the
# Q-update would compute them, and the non-pessimistic update's adjusted probability of j (of the
# last computation: valid while the memo's key is the row's). ``wil`` float64 (z, C, N_W, A): the
# last Wilson bound computed for (k, i, a), keyed on its inputs: (n, count of the worst
# transition, bound, position of the worst transition). The bound is a pure function of (n,
# count), the adjusted probabilities of (n, position) (a row's counts change only with n), so a
# hit is exact and the memo never needs invalidating (an n of 0: no memo).
L_COUNT = 0
L_REWARD = 1
L_MEAN_R = 2
L_PROB = 3
L_PADJ = 4
N_L = 5
W_N = 0
W_COUNT = 1
W_BOUND = 2
W_WORST = 3
N_W = 4
#: the flags of a cell every action's Q of which is current (bit a: action a; :func:`clean_flags`)
ALL_CLEAN = (1 << SK.N_ACTIONS) - 1
#: the cells of one word of a clean or predecessor set
SET_BITS = 64


def set_words(C):
    """The 64-bit words of a set of C cells (int)."""
    return (C + SET_BITS - 1) // SET_BITS


@njit(**SK.INLINE)
def cell_bit(i):
    """Cell i's bit in word i // 64 of a set (uint64)."""
    return np.uint64(1) << np.uint64(i & (SET_BITS - 1))


def clean_flags(model):
    """The clean sets as flags: uint8 (z, C), bit a of [k, i] set when row (k, i, a) is clean
    (Python; for tests)."""
    C = model.Q.shape[1]
    i = np.arange(C)
    words = model.clean[:, i // SET_BITS, :]  # (z, C, A)
    bits = (words >> (i % SET_BITS).astype(np.uint64)[None, :, None]) & np.uint64(1)
    return (bits << np.arange(words.shape[2], dtype=np.uint64)).sum(axis=2).astype(np.uint8)


def new_model(z, C, lp, S=8, P=8):
    """A zero world model of z filters with C cells each (the last one terminal), successor
    rows of S entries, predecessor lists of P entries and the parameters
    ``lp`` float64 (N_LP,): a :data:`Model` with Q = V = 0, no counts, an empty queue (``hpos``
    = -1), no row clean. (Python: the wrapper allocates it, then grows it with :func:`grown`.)"""
    A = SK.N_ACTIONS
    return Model(Q=np.zeros((z, C, A)), V=np.zeros((z, C)), Delta=np.zeros((z, C)), n_ia=np.zeros((z, C, A)),
                 succ=np.zeros((z, C, S, A), np.int64), succ_n=np.zeros((z, C, A), np.int64),
                 lst=np.zeros((z, C, N_L, S, A)), wil=np.zeros((z, C, N_W, A)),
                 pred=np.zeros((z, C, P), np.int64), pred_n=np.zeros((z, C), np.int64),
                 fill=np.zeros(N_FILL, np.int64),
                 heap=np.zeros(z * C, np.int64), hpos=np.full(z * C, -1, np.int64), hpri=np.zeros(z * C),
                 hsize=np.zeros(1, np.int64), lp=lp, vbuf=np.zeros((S, A)),
                 clean=np.zeros((z, set_words(C), A), np.uint64), pset=np.zeros((z, C, set_words(C), A), np.uint64))


@njit(**SK.INLINE)
def fits(model, players):
    """Whether one more step of ``players`` learning players' transitions fits the model's rows:
    every successor row and predecessor list gains at most ``players`` entries, and none holds
    more than the C cells (rows of C entries are the dense model's and always fit)."""
    S, P, C = model.succ.shape[2], model.pred.shape[2], model.Q.shape[1]
    return (min(model.fill[F_ROW] + players, C) <= S) and (min(model.fill[F_PRED] + players, C) <= P)


def grown(model, players):
    """``model`` with its rows doubled until one more step of ``players`` fits (Python; the
    copies keep every list and its order)."""
    S, P = model.succ.shape[2], model.pred.shape[2]
    C = model.Q.shape[1]  # no list is longer than the cells: C entries always fit (a dense row)
    while model.fill[F_ROW] + players > S and S < C:
        S = min(2 * S, C)
    while model.fill[F_PRED] + players > P and P < C:
        P = min(2 * P, C)
    return resized(model, S, P)


def resized(model, S, P):
    """``model`` (a :data:`Model`) with successor rows of S and predecessor lists of P entries
    (at least its own), every list and its order kept: a new :data:`Model` holding new arrays for
    the ones it resizes and ``model``'s own for the others (Python)."""
    parts = model._asdict()
    old_s, old_p = model.succ.shape[2], model.pred.shape[2]
    if S > old_s:
        z, C, _, A = model.succ.shape
        parts["succ"] = np.zeros((z, C, S, A), np.int64)
        parts["succ"][:, :, :old_s] = model.succ
        parts["lst"] = np.zeros((z, C, model.lst.shape[2], S, A))
        parts["lst"][:, :, :, :old_s] = model.lst
        parts["vbuf"] = np.zeros((S, A))
    if P > old_p:
        parts["pred"] = np.zeros(model.pred.shape[:2] + (P,), np.int64)
        parts["pred"][..., :old_p] = model.pred
    return type(model)(**parts)


def succ_rows(model):
    """``model.succ`` by row: a view int64 (z, C, A, S), [k, i, a, m] the m-th successor of
    (k, i, a) (Python; entries past ``succ_n`` are unused)."""
    return model.succ.transpose(0, 1, 3, 2)


def lst_rows(model):
    """``model.lst`` by row: a view float64 (z, C, A, S, N_L) (Python)."""
    return model.lst.transpose(0, 1, 4, 3, 2)


def wil_rows(model):
    """``model.wil`` by row: a view float64 (z, C, A, N_W) (Python)."""
    return model.wil.transpose(0, 1, 3, 2)


def clear_model(model):
    """Forget every count, value change and queued cell (a restart), and mark no row clean; Q and
    V are the caller's."""
    for arr in (model.Delta, model.n_ia, model.succ_n, model.lst, model.wil, model.pred_n, model.fill, model.hsize,
                model.clean, model.pset):
        arr.fill(0)
    model.hpos.fill(-1)


def successors(model, k, i, a):
    """(cells int64, counts float64, reward sums float64) of the successors of (k, i, a), in
    list order (Python; for tests and analysis)."""
    m = int(model.succ_n[k, i, a])
    return (model.succ[k, i, :m, a].copy(), model.lst[k, i, L_COUNT, :m, a].copy(),
            model.lst[k, i, L_REWARD, :m, a].copy())


def predecessors(model, k, j):
    """The predecessor cells of (k, j), in the order they became predecessors (Python)."""
    return [int(i) for i in model.pred[k, j, :model.pred_n[k, j]]]


@njit(**SK.INLINE)
def _add_pred(model, k, i, a, j):
    """i becomes a predecessor of j in filter k unless it is one already (appended: the list
    keeps the order in which cells became predecessors); j a successor of (k, i, a)."""
    model.pset[k, j, i // SET_BITS, a] |= cell_bit(i)
    pred, pred_n = model.pred, model.pred_n
    m_n = pred_n[k, j]
    for m in range(m_n):
        if pred[k, j, m] == i:
            return
    pred[k, j, m_n] = i
    pred_n[k, j] = m_n + 1
    if m_n + 1 > model.fill[F_PRED]:
        model.fill[F_PRED] = m_n + 1


@njit(**SK.INLINE)
def model_add(model, k, i, a, j, r):
    """Count one transition i --a--> j of filter k with reward r in ``model`` (a :data:`Model`)
    and bring its derived row values up to date. Returns the position of j in the successor list
    of (k, i, a). The row must have room (:func:`fits`)."""
    succ, succ_n, lst = model.succ, model.succ_n, model.lst
    m_n = succ_n[k, i, a]
    pos = -1
    for m in range(m_n):
        if succ[k, i, m, a] == j:
            pos = m
            break
    if pos < 0:
        pos = m_n
        succ[k, i, pos, a] = j
        succ_n[k, i, a] = m_n + 1
        if m_n + 1 > model.fill[F_ROW]:
            model.fill[F_ROW] = m_n + 1
        lst[k, i, L_COUNT, pos, a] = 0.0
        lst[k, i, L_REWARD, pos, a] = 0.0
        _add_pred(model, k, i, a, j)
    lst[k, i, L_COUNT, pos, a] += 1.0
    lst[k, i, L_REWARD, pos, a] += r
    model.n_ia[k, i, a] += 1.0
    model.clean[k, i // SET_BITS, a] &= ~cell_bit(i)
    _cache_row(model, k, i, a, pos)
    return pos


@njit(**SK.INLINE)
def _cache_row(model, k, i, a, pos):
    """The derived values of row (k, i, a) after the counts changed at list position ``pos``."""
    lst = model.lst
    lst[k, i, L_MEAN_R, pos, a] = lst[k, i, L_REWARD, pos, a] / lst[k, i, L_COUNT, pos, a]
    n = model.n_ia[k, i, a]
    for m in range(model.succ_n[k, i, a]):
        lst[k, i, L_PROB, m, a] = lst[k, i, L_COUNT, m, a] / n


@njit(**SK.NO_NRT)
def build_caches(model):
    """The derived values of every row rebuilt from the counts, the Wilson memo emptied, no row
    clean (what ``model_add`` and the sweep maintain; the sweep's reference entry points start
    from it)."""
    n_ia, succ_n, wil, clean = model.n_ia, model.succ_n, model.wil, model.clean
    for k in range(clean.shape[0]):
        for w in range(clean.shape[1]):
            for a in range(clean.shape[2]):
                clean[k, w, a] = 0
    for k in range(n_ia.shape[0]):
        for i in range(n_ia.shape[1]):
            for a in range(n_ia.shape[2]):
                wil[k, i, W_N, a] = 0.0  # no memo (n = 0 never reaches the bound)
                for m in range(succ_n[k, i, a]):
                    _cache_row(model, k, i, a, m)
