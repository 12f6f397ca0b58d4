"""Compiled kernels of CMAC filters and the CMAC model (paper section 3 and its appendices
"Prioritized Sweeping" and "Non-Pessimistic Value Functions"; SPEC section 2).

Filters (paper section 3, Fig. 2) are data (:mod:`learners.filters`): filter k is a conjunction of
factors, each quantizing one input component (Booleans, equal distance cells with an offset, equal
circular angle cells with a rotation, cut points); :func:`active_cells` computes every filter's
cell as the mixed-radix number of its factors' cells. The paper's design is one factor per filter.

World model per filter k (arrays allocated by the wrapper, the lists grown on demand: see
"world model" below; ``C`` = max cells + 1, the last cell ``C - 1`` being the absorbing terminal
cell of goal transitions, V = 0):

* ``Q`` (z, C, A), ``V`` (z, C), ``Delta`` (z, C) float64; ``n_ia`` (z, C, A) = C_i^k(a);
* successor rows ``succ`` (z, C, A, S) / ``succ_n`` (z, C, A) int64, in first-seen order, and
  beside them ``lst`` (z, C, A, S, 4) float64: each successor's count C_ij^k(a), reward sum, mean
  reward and probability (S <= C grows with the longest row: sparse in the number of cells);
* predecessor rows ``pred`` (z, C, P) / ``pred_n`` (z, C) int64 (P <= C, grown likewise);
  ``fill`` int64 (2,): the longest predecessor and successor rows so far;
* the Wilson memo ``wil`` (z, C, A, 3) float64 of the non-pessimistic update;
* the priority queue: an indexed binary max-heap over (k, c) pairs, ``heap``/``hpos`` int64
  (z * C,), ``hpri`` float64 (z * C,), ``hsize`` int64 (1,).

All of them, the parameters ``lp`` and the sweep's scratch ``vbuf`` are held in one
:data:`Model`, the structure the kernels take.

A game (:func:`play_game`): every step is :func:`team_step`, the step of a team acting on
CMAC filters (shared with CMAC-Q, :mod:`learners._cmac_q`): the learning players'
Max-random actions from their active cells, the simulator's shared step
(:func:`soccer._kernels.game_step`), and their new active cells, computed once per step and
reused for the next step's actions; the CMAC model adds the model update and a prioritized
sweep per learning player's transition.

Speed (none of it changes a result bit, but the opt-in Q floor): the kernels run without numba's
reference counting (``soccer._kernels.NO_NRT``), the sweep reads each successor's count, reward sum,
mean reward and probability contiguously in list order, and the Wilson bound of the
non-pessimistic update is memoised per (filter, cell, action). With ``learner.q_floor``
(:data:`LP_QFLOOR`, off by default) Q-values below it are stored as 0, which keeps long runs'
sweeps out of the (slow) subnormal floats.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from learners import filters as FILTERS
from soccer import _kernels as SK

#: The kernels' view of a filter layout (:class:`learners.filters.Filters`): per filter k its
#: factors ``fstart[k] .. fstart[k + 1] - 1``; per factor its component, FAC_* kind, cells, width,
#: offset and cut points ``cuts[fcut[f]:fcut[f + 1]]``.
Layout = namedtuple("Layout", ("fstart", "fcomp", "fkind", "fn", "fw", "fo", "fcut", "cuts"))
#: The learning team's cells in a game loop: ``cells``, ``cells_next`` int64 (P, z) (before /
#: after the step; the loop swaps them) and ``qv`` float64 (A,) scratch of the action choice.
Work = namedtuple("Work", ("cells", "cells_next", "qv"))
#: The CMAC model's arrays (module docstring), its parameters ``lp`` float64 (N_LP,), and
#: ``vbuf`` float64 (C,), the sweep's scratch.
Model = namedtuple("Model", ("Q", "V", "Delta", "n_ia", "succ", "succ_n", "lst", "wil", "pred", "pred_n", "fill",
                             "heap", "hpos", "hpri", "hsize", "lp", "vbuf"))

# factor kinds (learners.filters: the one place that defines them)
FAC_BOOL, FAC_EQ, FAC_CIRC, FAC_CUTS, FAC_SCUTS = FILTERS.FAC_BOOL, FILTERS.FAC_EQ, FILTERS.FAC_CIRC, FILTERS.FAC_CUTS, FILTERS.FAC_SCUTS

TWO_PI = 2.0 * math.pi

# learner parameter vector (float64) of the CMAC model
LP_GAMMA = 0
LP_EPS = 1
LP_UMAX = 2
LP_NONPESS = 3
LP_Z = 4
LP_PMAX = 5
# readings the paper leaves open (issue 9; defaults = the project's reading, all 0)
LP_TIES = 6  # 0: ties broken uniformly at random; 1: the first maximal action
LP_COMBINE = 7  # 0: Q(x, a) = mean over all filters; 1: mean over the filters that tried (f_k, a)
LP_V_UNTRIED = 8  # 0: V_k(c) = max over all actions (untried: Q = 0); 1: over tried actions only
LP_GOAL = 9  # 0: a goal is terminal; 1: bootstrapped from the kick-off state
LP_LAST = 10  # the game's last transition: 0 stored like any other; 1 terminal; 2 not stored
LP_QFLOOR = 11  # a Q-value below this in magnitude is stored as 0 (0: none, the exact arithmetic)
N_LP = 12

# ``learner.q_floor`` (LP_QFLOOR; default 0: off, every result bit for bit the paper-exact
# arithmetic's). Why a floor helps: the value of a cell that only rarely taken transitions connect
# to a reward decays geometrically with every sweep that recomputes it, down through the
# subnormal floats (below 2.2e-308), whose arithmetic takes a microcode assist per operation. In a
# 3-player run of 24 training games without restarts, games 19-23 took 2.6-5.6 s of CPU with a few
# hundred subnormal Q-values (108-210 ns per Q-update) and 0.8 s with q_floor=1e-200 (31 ns), the
# same games and the same number of updates (issue 15). At 1e-200 no product of a probability
# (>= 1 / count) and a stored value reaches the subnormal range either. A floor changes the
# configuration, so trials with one have their own trial keys.
SUGGESTED_Q_FLOOR = 1e-200


@njit(**SK.INLINE)
def factor_cell(x, layout, f):
    """The cell of factor f of ``layout`` (:mod:`learners.filters`, FAC_*) for its input x
    (float64). Reads only what the factor's kind needs."""
    kind = layout.fkind[f]
    if kind == FAC_CIRC:
        return int(math.floor(x / TWO_PI * layout.fw[f] + layout.fo[f])) % layout.fn[f]
    if kind == FAC_EQ:
        c = int(x * layout.fw[f] + layout.fo[f])
        return min(max(c, 0), layout.fn[f] - 1)
    if kind == FAC_BOOL:
        return 1 if x >= 0.5 else 0
    if kind == FAC_SCUTS and x >= math.pi:
        x -= TWO_PI  # the signed angle in [-pi, pi)
    c = 0
    for m in range(layout.fcut[f], layout.fcut[f + 1]):
        if layout.cuts[m] <= x:
            c += 1
    return c


@njit(**SK.INLINE)  # inlined into the game loops: a call would copy the layout's 8 arrays
def active_cells(x, layout, cells):
    """cells int64 (z,) := the active cell of every filter for input x float64 (d,): the
    mixed-radix number of its factors' cells (:class:`learners.filters.Filters`)."""
    fstart, fcomp, fn = layout.fstart, layout.fcomp, layout.fn
    if fcomp.shape[0] == cells.shape[0]:  # one factor per filter (the paper's design): factor k
        for k in range(cells.shape[0]):
            cells[k] = factor_cell(x[fcomp[k]], layout, k)
        return
    for k in range(cells.shape[0]):
        f = fstart[k]  # the first factor alone (the paper's filters have no other)
        cell = factor_cell(x[fcomp[f]], layout, f)
        for f in range(f + 1, fstart[k + 1]):
            cell = cell * fn[f] + factor_cell(x[fcomp[f]], layout, f)
        cells[k] = cell


assert SK.N_ACTIONS == 4  # q_values spells out one accumulator per action


@njit(**SK.NO_NRT)
def q_values(Q, cells, out):
    """out float64 (A = 4,) := Q(x, a) = sum_k Q_k(f_k, a) / z (paper section 3).

    The sums run in registers, in filter order: summed in ``out``, the compiler must store and
    reload it at every filter (it cannot rule out that ``out`` aliases Q)."""
    z = cells.shape[0]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    for k in range(z):
        c = cells[k]
        s0 += Q[k, c, 0]
        s1 += Q[k, c, 1]
        s2 += Q[k, c, 2]
        s3 += Q[k, c, 3]
    out[0] = s0 / z
    out[1] = s1 / z
    out[2] = s2 / z
    out[3] = s3 / z


@njit(**SK.NO_NRT)
def q_values_tried(Q, n_ia, cells, out):
    """out float64 (A,) := mean over the filters k whose (f_k, a) was tried of Q_k(f_k, a)
    (0 where no filter tried a): untried pairs do not dilute the average (a reading, LP_COMBINE)."""
    z = cells.shape[0]
    A = out.shape[0]
    for a in range(A):
        total = 0.0
        m = 0
        for k in range(z):
            c = cells[k]
            if n_ia[k, c, a] > 0.0:
                total += Q[k, c, a]
                m += 1
        out[a] = total / m if m > 0 else 0.0


@njit(**SK.NO_NRT)
def max_random(qv, u_coin, u_pick, p_max):
    """Max-random rule: with probability p_max the greedy action (ties uniformly at random),
    else a uniformly random action. u_coin, u_pick: uniforms in [0, 1)."""
    return max_random_rule(qv, u_coin, u_pick, p_max, False)


@njit(**SK.NO_NRT)
def max_random_rule(qv, u_coin, u_pick, p_max, ties_first):
    """:func:`max_random` with the tie-breaking reading: ``ties_first`` picks the first
    maximal action instead of a uniformly random one."""
    A = qv.shape[0]
    if u_coin >= p_max:
        return min(int(u_pick * A), A - 1)
    best = qv[0]
    for a in range(1, A):
        if qv[a] > best:
            best = qv[a]
    n_ties = 0
    for a in range(A):
        if qv[a] == best:
            n_ties += 1
    pick = 0 if ties_first else min(int(u_pick * n_ties), n_ties - 1)
    for a in range(A):
        if qv[a] == best:
            if pick == 0:
                return a
            pick -= 1
    return 0


# ---- world model ------------------------------------------------------------------------
# Sparse in the number of cells (issue 14): a (filter, cell, action) row lists its successors in
# the order they were first seen, at most S of them (``succ`` (z, C, A, S)), and a cell lists
# its predecessors likewise, at most P of them (``pred`` (z, C, P)), so memory grows with what
# was seen, not with cells x cells. Lists and their order are
# those of a dense model, so every sum runs in the same order: results are bit for bit the
# dense model's (tests/learners/test_cmac_sparse.py). The game loop stops before a step that
# might not fit (a successor row longer than S - team size, or a predecessor list longer than
# P - team size: a step adds at most one entry per learning player to any of them) and the
# wrapper grows the arrays (:func:`grown`), then resumes at the same step.
F_PRED = 0  # fill[F_PRED]: the longest predecessor list
F_ROW = 1  # fill[F_ROW]: the longest successor row
N_FILL = 2


def new_model(z, C, lp, S=8, P=8):
    """A zero world model of z filters with C cells each (the last one terminal), successor
    rows of S entries, predecessor lists of P entries and the parameters
    ``lp`` float64 (N_LP,): a :data:`Model` with Q = V = 0, no counts, an empty queue (``hpos``
    = -1). (Python: the wrapper allocates it, then grows it with :func:`grown`.)"""
    A = SK.N_ACTIONS
    return Model(Q=np.zeros((z, C, A)), V=np.zeros((z, C)), Delta=np.zeros((z, C)), n_ia=np.zeros((z, C, A)),
                 succ=np.zeros((z, C, A, S), np.int64), succ_n=np.zeros((z, C, A), np.int64),
                 lst=np.zeros((z, C, A, S, N_L)), wil=np.zeros((z, C, A, N_W)),
                 pred=np.zeros((z, C, P), np.int64), pred_n=np.zeros((z, C), np.int64),
                 fill=np.zeros(N_FILL, np.int64),
                 heap=np.zeros(z * C, np.int64), hpos=np.full(z * C, -1, np.int64), hpri=np.zeros(z * C),
                 hsize=np.zeros(1, np.int64), lp=lp, vbuf=np.zeros(S))


@njit(**SK.INLINE)
def fits(model, players):
    """Whether one more step of ``players`` learning players' transitions fits the model's rows:
    every successor row and predecessor list gains at most ``players`` entries, and none holds
    more than the C cells (rows of C entries are the dense model's and always fit)."""
    S, P, C = model.succ.shape[3], model.pred.shape[2], model.Q.shape[1]
    return (min(model.fill[F_ROW] + players, C) <= S) and (min(model.fill[F_PRED] + players, C) <= P)


def grown(model, players):
    """``model`` with its rows doubled until one more step of ``players`` fits (Python; the
    copies keep every list and its order)."""
    S, P = model.succ.shape[3], model.pred.shape[2]
    C = model.Q.shape[1]  # no list is longer than the cells: C entries always fit (a dense row)
    while model.fill[F_ROW] + players > S and S < C:
        S = min(2 * S, C)
    while model.fill[F_PRED] + players > P and P < C:
        P = min(2 * P, C)
    parts = model._asdict()
    if S != model.succ.shape[3]:
        old = model.succ.shape[3]
        parts["succ"] = np.zeros(model.succ.shape[:3] + (S,), np.int64)
        parts["succ"][..., :old] = model.succ
        parts["lst"] = np.zeros(model.lst.shape[:3] + (S, N_L))
        parts["lst"][..., :old, :] = model.lst
        parts["vbuf"] = np.zeros(S)
    if P != model.pred.shape[2]:
        parts["pred"] = np.zeros(model.pred.shape[:2] + (P,), np.int64)
        parts["pred"][..., :model.pred.shape[2]] = model.pred
    return Model(**parts)


def clear_model(model):
    """Forget every count, value change and queued cell (a restart); Q and V are the caller's."""
    for arr in (model.Delta, model.n_ia, model.succ_n, model.lst, model.wil, model.pred_n, model.fill, model.hsize):
        arr.fill(0)
    model.hpos.fill(-1)


def successors(model, k, i, a):
    """(cells int64, counts float64, reward sums float64) of the successors of (k, i, a), in
    list order (Python; for tests and analysis)."""
    m = int(model.succ_n[k, i, a])
    return (model.succ[k, i, a, :m].copy(), model.lst[k, i, a, :m, L_COUNT].copy(),
            model.lst[k, i, a, :m, L_REWARD].copy())


def predecessors(model, k, j):
    """The predecessor cells of (k, j), in the order they became predecessors (Python)."""
    return [int(i) for i in model.pred[k, j, :model.pred_n[k, j]]]


@njit(**SK.INLINE)
def _add_pred(model, k, i, j):
    """i becomes a predecessor of j in filter k unless it is one already (appended: the list
    keeps the order in which cells became predecessors)."""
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
    and bring its sweep cache row up to date. Returns the position of j in the successor list
    of (k, i, a). The row must have room (:func:`fits`)."""
    succ, succ_n, lst = model.succ, model.succ_n, model.lst
    m_n = succ_n[k, i, a]
    pos = -1
    for m in range(m_n):
        if succ[k, i, a, m] == j:
            pos = m
            break
    if pos < 0:
        pos = m_n
        succ[k, i, a, pos] = j
        succ_n[k, i, a] = m_n + 1
        if m_n + 1 > model.fill[F_ROW]:
            model.fill[F_ROW] = m_n + 1
        lst[k, i, a, pos, L_COUNT] = 0.0
        lst[k, i, a, pos, L_REWARD] = 0.0
        _add_pred(model, k, i, j)
    lst[k, i, a, pos, L_COUNT] += 1.0
    lst[k, i, a, pos, L_REWARD] += r
    model.n_ia[k, i, a] += 1.0
    _cache_row(model, k, i, a, pos)
    return pos


@njit(**SK.INLINE)
def wilson_lower(p, n, z):
    """Wilson score lower bound of a proportion p observed in n trials (SPEC section 2)."""
    z2 = z * z
    return (p + z2 / (2.0 * n) - z * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))) / (1.0 + z2 / n)


# ---- the successor rows and the Wilson memo ------------------------------------------------
# ``lst`` float64 (z, C, A, S, 4) holds, for the m-th successor j = succ[k, i, a, m] in list
# order (contiguous): C_ij(a), R_ij(a) (the model's counts and reward sums), and two values the
# sweep reads instead of recomputing them: R_ij(a) / C_ij(a) and C_ij(a) / C_i(a), exactly as the
# Q-update would compute them. ``wil`` float64 (z, C, A, 3): the last Wilson bound computed for
# (k, i, a), keyed on its inputs: (n, count of the worst transition, bound). The bound is a pure
# function of the key, so a hit is exact and the memo never needs invalidating.
L_COUNT = 0
L_REWARD = 1
L_MEAN_R = 2
L_PROB = 3
N_L = 4
W_N = 0
W_COUNT = 1
W_BOUND = 2
N_W = 3


@njit(**SK.INLINE)
def _cache_row(model, k, i, a, pos):
    """The derived values of row (k, i, a) after the counts changed at list position ``pos``."""
    lst = model.lst
    lst[k, i, a, pos, L_MEAN_R] = lst[k, i, a, pos, L_REWARD] / lst[k, i, a, pos, L_COUNT]
    n = model.n_ia[k, i, a]
    for m in range(model.succ_n[k, i, a]):
        lst[k, i, a, m, L_PROB] = lst[k, i, a, m, L_COUNT] / n


@njit(**SK.NO_NRT)
def build_caches(model):
    """The derived values of every row rebuilt from the counts, the Wilson memo emptied (what
    ``model_add`` maintains; the reference entry points start from it)."""
    n_ia, succ_n, wil = model.n_ia, model.succ_n, model.wil
    for k in range(n_ia.shape[0]):
        for i in range(n_ia.shape[1]):
            for a in range(n_ia.shape[2]):
                wil[k, i, a, W_N] = 0.0  # no memo (n = 0 never reaches the bound)
                for m in range(succ_n[k, i, a]):
                    _cache_row(model, k, i, a, m)


@njit(**SK.INLINE)
def _q_update(model, k, i, a, gamma, nonpess, z_alpha, q_floor):
    """``q_update`` from the sweep caches (the same arithmetic, operation for operation;
    ``model.vbuf`` is scratch for the successors' values; a result below ``q_floor`` in
    magnitude is stored as 0)."""
    Q, V, n_ia, lst, succ, succ_n, wil, vbuf = (model.Q, model.V, model.n_ia, model.lst, model.succ,
                                                model.succ_n, model.wil, model.vbuf)
    n = n_ia[k, i, a]
    if n == 0.0:
        return
    m_n = succ_n[k, i, a]
    if not nonpess or m_n == 0:
        q = 0.0
        for m in range(m_n):
            j = succ[k, i, a, m]
            q += (lst[k, i, a, m, L_REWARD] + gamma * lst[k, i, a, m, L_COUNT] * V[k, j]) / n
        Q[k, i, a] = q if abs(q) >= q_floor else 0.0
        return
    # worst existing transition m*: argmin_j R(i, a, j) + gamma V(j) (the first on ties)
    worst = 0
    worst_v = lst[k, i, a, 0, L_MEAN_R] + gamma * V[k, succ[k, i, a, 0]]
    vbuf[0] = worst_v
    for m in range(1, m_n):
        v = lst[k, i, a, m, L_MEAN_R] + gamma * V[k, succ[k, i, a, m]]
        vbuf[m] = v
        if v < worst_v:
            worst = m
            worst_v = v
    c_w = lst[k, i, a, worst, L_COUNT]
    p_hat = lst[k, i, a, worst, L_PROB]
    if wil[k, i, a, W_N] == n and wil[k, i, a, W_COUNT] == c_w:
        p_low = wil[k, i, a, W_BOUND]
    else:
        p_low = wilson_lower(p_hat, n, z_alpha)
        wil[k, i, a, W_N] = n
        wil[k, i, a, W_COUNT] = c_w
        wil[k, i, a, W_BOUND] = p_low
    q = p_low * worst_v
    if m_n > 1:
        d_p = p_low - p_hat
        rest = n - c_w
        for m in range(m_n):
            if m == worst:
                continue
            p = lst[k, i, a, m, L_PROB] - d_p * lst[k, i, a, m, L_COUNT] / rest
            q += p * vbuf[m]
    Q[k, i, a] = q if abs(q) >= q_floor else 0.0


@njit(**SK.NO_NRT)
def q_update(model, k, i, a):
    """Q_k(i, a) := sum_j P_k(j | i, a) (R_k(i, a, j) + gamma V_k(j)), with the
    non-pessimistic probabilities of the appendix when ``lp[LP_NONPESS]``. Unvisited (i, a)
    keep Q.

    The reference entry point on the model's counts alone (it rebuilds the sweep caches
    first); the sweep runs ``_q_update`` on the caches it keeps."""
    build_caches(model)
    lp = model.lp
    _q_update(model, k, i, a, lp[LP_GAMMA], lp[LP_NONPESS] != 0.0, lp[LP_Z], lp[LP_QFLOOR])


@njit(**SK.INLINE)
def _heap_swap(heap, hpos, a, b):
    ia = heap[a]
    ib = heap[b]
    heap[a] = ib
    heap[b] = ia
    hpos[ib] = a
    hpos[ia] = b


@njit(**SK.INLINE)
def _sift_down(heap, hpos, hpri, n, p):
    """Move heap position p down until its children (among the first n) are not larger."""
    while True:
        l = 2 * p + 1
        if l >= n:
            break
        best = l
        r = l + 1
        if r < n and hpri[heap[r]] > hpri[heap[l]]:
            best = r
        if hpri[heap[best]] <= hpri[heap[p]]:
            break
        _heap_swap(heap, hpos, p, best)
        p = best


@njit(**SK.INLINE)
def heap_push(heap, hpos, hpri, hsize, item, pri):
    """Insert ``item`` at priority ``pri``, or move it there if it is queued already."""
    p = hpos[item]
    if p < 0:
        p = hsize[0]
        heap[p] = item
        hpos[item] = p
        hsize[0] += 1
    hpri[item] = pri
    # sift up
    while p > 0:
        parent = (p - 1) // 2
        if hpri[heap[parent]] >= hpri[heap[p]]:
            break
        _heap_swap(heap, hpos, p, parent)
        p = parent
    # sift down (the priority may have fallen)
    _sift_down(heap, hpos, hpri, hsize[0], p)


@njit(**SK.INLINE)
def heap_pop(heap, hpos, hpri, hsize):
    """Remove and return the item of highest priority (the heap must not be empty)."""
    top = heap[0]
    n = hsize[0] - 1
    hsize[0] = n
    hpos[top] = -1
    if n > 0:
        last = heap[n]
        heap[0] = last
        hpos[last] = 0
        _sift_down(heap, hpos, hpri, n, 0)
    return top


@njit(**SK.INLINE)
def heap_clear(heap, hpos, hsize):
    for m in range(hsize[0]):
        hpos[heap[m]] = -1
    hsize[0] = 0


@njit(**SK.INLINE)
def _refresh_v(Q, V, n_ia, k, i, tried_only):
    """V_k(i) := max_a Q_k(i, a); with ``tried_only`` over the tried actions (0 if none)."""
    if not tried_only:
        v = Q[k, i, 0]
        for a in range(1, Q.shape[2]):
            if Q[k, i, a] > v:
                v = Q[k, i, a]
        V[k, i] = v
        return
    found = False
    v = 0.0
    for a in range(Q.shape[2]):
        if n_ia[k, i, a] > 0.0 and (not found or Q[k, i, a] > v):
            v = Q[k, i, a]
            found = True
    V[k, i] = v


@njit(**SK.NO_NRT)
def sweep(cells, model):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` (z,), on
    the sweep caches ``model.lst``, ``model.wil``.

    Returns the number of predecessor updates made (at most U_max)."""
    Q, V, Delta, n_ia, lp = model.Q, model.V, model.Delta, model.n_ia, model.lp
    pred, pred_n = model.pred, model.pred_n
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    z = cells.shape[0]
    C = Q.shape[1]
    A = Q.shape[2]
    gamma = lp[LP_GAMMA]
    eps = lp[LP_EPS]
    u_max = int(lp[LP_UMAX])
    nonpess = lp[LP_NONPESS] != 0.0
    z_alpha = lp[LP_Z]
    tried_only = lp[LP_V_UNTRIED] != 0.0
    q_floor = lp[LP_QFLOOR]
    for k in range(z):
        c = cells[k]
        for a in range(A):
            _q_update(model, k, c, a, gamma, nonpess, z_alpha, q_floor)
        _refresh_v(Q, V, n_ia, k, c, tried_only)
        Delta[k, c] = np.inf
        heap_push(heap, hpos, hpri, hsize, k * C + c, np.inf)
    n = 0
    while n < u_max and hsize[0] > 0:
        item = heap_pop(heap, hpos, hpri, hsize)
        k = item // C
        c = item - k * C
        Delta[k, c] = 0.0
        for m in range(pred_n[k, c]):  # the predecessors of (k, c), in the order they became ones
            i = pred[k, c, m]
            v_old = V[k, i]
            for a in range(A):
                _q_update(model, k, i, a, gamma, nonpess, z_alpha, q_floor)
            _refresh_v(Q, V, n_ia, k, i, tried_only)
            Delta[k, i] += V[k, i] - v_old
            if abs(Delta[k, i]) > eps:
                heap_push(heap, hpos, hpri, hsize, k * C + i, abs(Delta[k, i]))
            n += 1
            if n >= u_max:
                break
    heap_clear(heap, hpos, hsize)
    return n


@njit(**SK.NO_NRT)
def prioritized_sweep(cells, model):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` (z,).

    The reference entry point on the model's counts alone: it rebuilds the sweep caches, then
    runs ``sweep`` (which the game loop calls on the caches it keeps). Returns the number of
    predecessor updates made (at most U_max)."""
    build_caches(model)
    return sweep(cells, model)


@njit(**SK.NO_NRT)
def learn_transition(cells_t, a, r, cells_next, terminal, model):
    """Update every filter's model (and the sweep cache) with one player's transition, then
    sweep from cells_t.

    ``terminal``: a goal ended the transition; every filter moves to its terminal cell."""
    z = cells_t.shape[0]
    term = model.Q.shape[1] - 1
    for k in range(z):
        j = term if terminal else cells_next[k]
        model_add(model, k, cells_t[k], a, j, r)
    return sweep(cells_t, model)


# ---- a whole game -----------------------------------------------------------------------
@njit(**SK.INLINE)
def _team_cells(s, game, layout, cells):
    """cells int64 (P, z) := the active cells of the learning team's players (side
    ``game.side``), from their rows of s.obs."""
    first = game.side * cells.shape[0]
    for p in range(cells.shape[0]):
        active_cells(s.obs[first + p], layout, cells[p])


@njit(**SK.INLINE)
def begin_team_game(m, s, game, layout, cells):
    """Kick-off (:func:`soccer._kernels.begin_game`) and the learning players' first active
    cells into ``cells`` int64 (P, z)."""
    SK.begin_game(m, s, game)
    _team_cells(s, game, layout, cells)


@njit(**SK.INLINE)
def team_step(m, s, game, t, layout, Q, n_ia, rule, cells, cells_next, qv):
    """Step t of a game of a team acting on CMAC filters (both CMAC learners): every learning
    player's Max-random action from its active cells ``cells`` int64 (P, z), the shared step
    (:func:`soccer._kernels.game_step`), then the players' new active cells into
    ``cells_next`` (computed once per step: the caller swaps the two for the next step).

    ``rule`` = (p_max, ties_first, tried): P_max, the first maximal action instead of a random
    one on ties (:func:`max_random_rule`), and Q(x, a) over the filters that tried (f_k, a)
    (:func:`q_values_tried`, which reads ``n_ia``) instead of all. qv float64 (A,): scratch.
    Returns the step's reward of the learning team (+1 / -1 / 0; nonzero: a goal)."""
    p_max, ties_first, tried = rule
    u = game.U[t]
    first = game.side * cells.shape[0]
    for p in range(cells.shape[0]):
        i = first + p
        if tried:
            q_values_tried(Q, n_ia, cells[p], qv)
        else:
            q_values(Q, cells[p], qv)
        s.actions[i] = max_random_rule(qv, u[i, SK.U_COIN], u[i, SK.U_PICK], p_max, ties_first)
    r = SK.game_step(m, s, game, t)
    _team_cells(s, game, layout, cells_next)
    return r


@njit(**SK.NO_NRT)
def play_game(m, s, game, learn, layout, model, work, t0):
    """One game of the CMAC-model team (side ``game.side``) against the scripted team of
    ``game`` (m, s, game: the match's :data:`~soccer._kernels.MatchState`,
    :data:`~soccer._kernels.Scratch` and :data:`~soccer._kernels.Game`).

    The CMAC team's step (:func:`team_step`: Max-random actions from the active cells, the
    shared simulator step, the new active cells) plus, with ``learn``, every learning player's
    transition updating the filter models and running a prioritized sweep (goal transitions
    are terminal; the game's last one by ``lp[LP_LAST]``).

    Starts at step ``t0`` (0: the kick-off) and, when learning, stops before a step whose
    transitions might not fit the model (:func:`fits`): the caller grows it (:func:`grown`) and
    resumes at the returned step, the game's state (arrays, the cells in ``work``) unchanged.
    Returns (goals for, goals against, predecessor updates made, the step it stopped before:
    the game's length when it is over)."""
    ts = m.pos.shape[0] // 2
    first = game.side * ts
    lp = model.lp
    rule = (lp[LP_PMAX], lp[LP_TIES] != 0.0, lp[LP_COMBINE] != 0.0)
    bootstrap_goals = lp[LP_GOAL] != 0.0
    last_rule = int(lp[LP_LAST])
    # step t reads its cells from work.cells when t is even (the loop swaps the two each step)
    cells = work.cells if t0 % 2 == 0 else work.cells_next
    cells_next = work.cells_next if t0 % 2 == 0 else work.cells
    updates = 0
    if t0 == 0:
        begin_team_game(m, s, game, layout, cells)
    t_end = SK.game_length(m)
    for t in range(t0, t_end):
        if learn and not fits(model, ts):
            return 0, 0, updates, t
        r = team_step(m, s, game, t, layout, model.Q, model.n_ia, rule, cells, cells_next, work.qv)
        last = t == t_end - 1
        if learn and not (last and last_rule == 2):
            terminal = (r != 0.0 and not bootstrap_goals) or (last and last_rule == 1)
            for p in range(ts):
                updates += learn_transition(cells[p], s.actions[first + p], r, cells_next[p], terminal, model)
        cells, cells_next = cells_next, cells
    gf, ga = SK.side_score(m, game.side)
    return gf, ga, updates, t_end
