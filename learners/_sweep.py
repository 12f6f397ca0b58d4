"""The CMAC model's Q-update and prioritized sweep (paper appendices "Our Prioritized Sweeping"
and "Non-Pessimistic Value Functions"; section 3, "Prioritized sweeping (PS)").

Q-update(k, c, a): Q_k(c, a) := sum_j P_k(j | c, a) (R_k(c, a, j) + gamma V_k(j)) on the world
model of filter k (:mod:`learners._world_model`), or, with non-pessimistic value functions, with
the worst transition's probability lowered to its Wilson score lower bound (z_alpha) and the
others renormalized (:func:`q_update`). "Our Prioritized Sweeping" (:func:`sweep`): update every
action of the active cells, queue them at priority infinity, then pop the cell of largest
|Delta_k(c)| and update its predecessors, queueing those whose accumulated value change exceeds
epsilon, until U_max predecessor updates are made or the queue is empty; then empty the queue,
keeping the Delta values. After each player action every filter's model is updated and a sweep
runs from that player's cells (:func:`learn_transition`).

Speed (none of it changes a result bit, but the opt-in Q floor): the kernels run without numba's
reference counting (``soccer._kernels.NO_NRT``); the sweep reads each successor's count, reward
sum, mean reward and probability contiguously in list order (the world model's ``lst``); it skips
clean rows: a (filter, cell, action) whose counts and every successor's V are unchanged since
its Q was last computed (the model's ``clean`` flags, cleared by a count of the row and by a
change of the bits of a successor's V through ``pmask``, the actions of each predecessor) would
get the bits it has; and the non-pessimistic update's Wilson bound and adjusted probabilities
are memoised per row, keyed on (n, position of the worst transition) (``wil``, ``lst[...,
L_PADJ]``); and it works filter by filter where the order of the work cannot change a bit
(:func:`_sweep_by_filter`: the active cells and their predecessors, then the queue as the
appendix's sweep would have it). :func:`sweep_reference` is the straightforward sweep (every row, every bound and
probability computed), kept for tests (tests/learners/test_sweep_reference.py). With
``learner.q_floor`` (:data:`~learners._world_model.LP_QFLOOR`, off by default) Q-values below it
are stored as 0, which keeps long runs' sweeps out of the (slow) subnormal floats.
"""

import math

import numpy as np
from numba import njit

from learners._world_model import (ALL_CLEAN, L_COUNT, L_MEAN_R, L_PADJ, L_PROB, L_REWARD, LP_EPS, LP_GAMMA,
                                   LP_NONPESS, LP_QFLOOR, LP_UMAX, LP_V_UNTRIED, LP_Z, W_BOUND, W_COUNT, W_N, W_WORST,
                                   build_caches, model_add)
from soccer import _kernels as SK

# ``learner.q_floor`` (LP_QFLOOR; default 0: off, every result bit for bit the paper-exact
# arithmetic's). Why a floor helps: the value of a cell that only rarely taken transitions connect
# to a reward decays geometrically with every sweep that recomputes it, down through the
# subnormal floats (below 2.2e-308), whose arithmetic takes a microcode assist per operation. In a
# 3-player run of 24 training games without restarts, games 19-23 took 2.6-5.6 s of CPU with a few
# hundred subnormal Q-values (108-210 ns per Q-update) and 0.8 s with q_floor=1e-200 (31 ns), the
# same games and the same number of updates. At 1e-200 no product of a probability
# (>= 1 / count) and a stored value reaches the subnormal range either. A floor changes the
# configuration, so trials with one have their own trial keys.
SUGGESTED_Q_FLOOR = 1e-200


@njit(**SK.INLINE)
def wilson_lower(p, n, z):
    """Wilson score lower bound (float) of a proportion p observed in n trials, z = z_alpha: the
    worst transition's probability of the appendix "Non-Pessimistic Value Functions", step 5."""
    z2 = z * z
    return (p + z2 / (2.0 * n) - z * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))) / (1.0 + z2 / n)


@njit(**SK.INLINE)
def _plain_q(model, k, i, a, gamma, n, m_n):
    """The Bellman backup of row (k, i, a) on its estimated probabilities:
    sum_j (R_k(i, a, j) + gamma C_ij V_k(j)) / n, successors in their row order."""
    V, lst, succ = model.V, model.lst, model.succ
    q = 0.0
    for m in range(m_n):
        j = succ[k, i, a, m]
        q += (lst[k, i, a, m, L_REWARD] + gamma * lst[k, i, a, m, L_COUNT] * V[k, j]) / n
    return q


@njit(**SK.INLINE)
def _worst_transition(model, k, i, a, gamma, m_n):
    """The worst existing transition m* of row (k, i, a): argmin_j R(i, a, j) + gamma V(j) (the
    first on ties), as (m*, its value); every successor's value into ``model.vbuf``."""
    V, lst, succ, vbuf = model.V, model.lst, model.succ, model.vbuf
    worst = 0
    worst_v = lst[k, i, a, 0, L_MEAN_R] + gamma * V[k, succ[k, i, a, 0]]
    vbuf[0] = worst_v
    for m in range(1, m_n):
        v = lst[k, i, a, m, L_MEAN_R] + gamma * V[k, succ[k, i, a, m]]
        vbuf[m] = v
        if v < worst_v:
            worst = m
            worst_v = v
    return worst, worst_v


@njit(**SK.INLINE)
def _q_reference(model, k, i, a, gamma, nonpess, z_alpha, q_floor):
    """``q_update`` from the model's derived row values, straightforwardly (``model.vbuf`` is
    scratch for the successors' values; a result below ``q_floor`` in magnitude is stored as 0)."""
    Q, n_ia, lst, succ_n, vbuf = model.Q, model.n_ia, model.lst, model.succ_n, model.vbuf
    n = n_ia[k, i, a]
    if n == 0.0:
        return
    m_n = succ_n[k, i, a]
    if not nonpess or m_n == 0:
        q = _plain_q(model, k, i, a, gamma, n, m_n)
        Q[k, i, a] = q if abs(q) >= q_floor else 0.0
        return
    worst, worst_v = _worst_transition(model, k, i, a, gamma, m_n)
    c_w = lst[k, i, a, worst, L_COUNT]
    p_hat = lst[k, i, a, worst, L_PROB]
    p_low = wilson_lower(p_hat, n, z_alpha)
    q = p_low * worst_v
    if m_n > 1:
        d_p = p_low - p_hat  # the others renormalized: P(j) - d_p C_ij / (n - C_ij*)
        rest = n - c_w
        for m in range(m_n):
            if m == worst:
                continue
            p = lst[k, i, a, m, L_PROB] - d_p * lst[k, i, a, m, L_COUNT] / rest
            q += p * vbuf[m]
    Q[k, i, a] = q if abs(q) >= q_floor else 0.0


@njit(**SK.INLINE)
def _q_update(model, k, i, a, gamma, nonpess, z_alpha, q_floor):
    """:func:`_q_reference` on the Wilson memo and the adjusted probabilities the model keeps
    (``model.wil``, ``lst[..., L_PADJ]``): the same arithmetic, operation for operation, each
    bound and adjusted probability computed once per key."""
    Q, n_ia, lst, succ_n, wil, vbuf = model.Q, model.n_ia, model.lst, model.succ_n, model.wil, model.vbuf
    n = n_ia[k, i, a]
    if n == 0.0:
        return
    m_n = succ_n[k, i, a]
    if not nonpess or m_n == 0:
        q = _plain_q(model, k, i, a, gamma, n, m_n)
        Q[k, i, a] = q if abs(q) >= q_floor else 0.0
        return
    worst, worst_v = _worst_transition(model, k, i, a, gamma, m_n)
    if wil[k, i, a, W_N] == n and wil[k, i, a, W_WORST] == worst:  # the adjusted probabilities are kept
        p_low = wil[k, i, a, W_BOUND]
    else:
        c_w = lst[k, i, a, worst, L_COUNT]
        p_hat = lst[k, i, a, worst, L_PROB]
        if not (wil[k, i, a, W_N] == n and wil[k, i, a, W_COUNT] == c_w):
            wil[k, i, a, W_BOUND] = wilson_lower(p_hat, n, z_alpha)
        p_low = wil[k, i, a, W_BOUND]
        wil[k, i, a, W_N] = n
        wil[k, i, a, W_COUNT] = c_w
        wil[k, i, a, W_WORST] = worst
        d_p = p_low - p_hat
        rest = n - c_w
        for m in range(m_n):
            if m != worst:
                lst[k, i, a, m, L_PADJ] = lst[k, i, a, m, L_PROB] - d_p * lst[k, i, a, m, L_COUNT] / rest
    q = p_low * worst_v
    for m in range(worst):
        q += lst[k, i, a, m, L_PADJ] * vbuf[m]
    for m in range(worst + 1, m_n):
        q += lst[k, i, a, m, L_PADJ] * vbuf[m]
    Q[k, i, a] = q if abs(q) >= q_floor else 0.0


@njit(**SK.NO_NRT)
def q_update(model, k, i, a):
    """Q_k(i, a) := sum_j P_k(j | i, a) (R_k(i, a, j) + gamma V_k(j)), with the
    non-pessimistic probabilities of the appendix when ``lp[LP_NONPESS]``. Unvisited (i, a)
    keep Q.

    The reference entry point on the model's counts alone (it rebuilds the derived row values
    first); the sweep runs ``_q_update`` on the values the model keeps."""
    build_caches(model)
    lp = model.lp
    _q_reference(model, k, i, a, lp[LP_GAMMA], lp[LP_NONPESS] != 0.0, lp[LP_Z], lp[LP_QFLOOR])


# ---- the priority queue: an indexed binary max-heap over items k * C + c --------------------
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
    """Insert ``item`` at priority ``pri``, or move it there if it is queued already (``heap``,
    ``hpos`` int64 (n,), ``hpri`` float64 (n,), ``hsize`` int64 (1,): the model's queue)."""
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
    """Empty the queue (every queued item's ``hpos`` back to -1)."""
    for m in range(hsize[0]):
        hpos[heap[m]] = -1
    hsize[0] = 0


# ---- the sweep --------------------------------------------------------------------------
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


@njit(**SK.INLINE)
def _same_bits(x, y):
    """Whether the floats x and y have the same bits (NaN: never; 0.0 and -0.0 differ)."""
    return x == y and (x != 0.0 or math.copysign(1.0, x) == math.copysign(1.0, y))


@njit(**SK.INLINE)
def _update_cell(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only):
    """Q_k(i, a) for every action a, then V_k(i); every action of i becomes clean, and a change
    of V_k(i) makes every row it is a successor of unclean. ``fast``: only the actions whose bit of
    ``clean[k, i]`` is not set (a clean row's Q-update would give the bits it has), by
    ``_q_update``; else every action by ``_q_reference``."""
    clean = model.clean
    flags = clean[k, i] if fast else 0
    if flags == ALL_CLEAN:
        return  # V_k(i) is the maximum of the Q-values it was refreshed from
    for a in range(model.Q.shape[2]):
        if fast:
            if not flags & (1 << a):
                _q_update(model, k, i, a, gamma, nonpess, z_alpha, q_floor)
        else:
            _q_reference(model, k, i, a, gamma, nonpess, z_alpha, q_floor)
    clean[k, i] = ALL_CLEAN
    V = model.V
    v_old = V[k, i]
    _refresh_v(model.Q, V, model.n_ia, k, i, tried_only)
    if not _same_bits(V[k, i], v_old):  # the rows it is a successor of are not clean
        pred, pmask = model.pred, model.pmask
        for m in range(model.pred_n[k, i]):
            p = pred[k, i, m]
            clean[k, p] &= ALL_CLEAN ^ pmask[k, i, p]


@njit(**SK.INLINE)
def _update_predecessor(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only):
    """One predecessor update of the appendix's inner loop: (k, i) updated and its value change
    added to Delta_k(i); returns |Delta_k(i)|, its priority."""
    V, Delta = model.V, model.Delta
    v_old = V[k, i]
    _update_cell(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only)
    Delta[k, i] += V[k, i] - v_old
    return abs(Delta[k, i])


@njit(**SK.INLINE)
def _update_predecessors(model, k, c, fast, gamma, eps, nonpess, z_alpha, q_floor, tried_only, n, u_max):
    """The appendix's inner loop for the popped pair (k, c): every predecessor i of (k, c), in
    the order they became ones, updated, and queued at |Delta_k(i)| if that exceeds epsilon.
    Stops once ``n`` reaches U_max; returns ``n`` plus the updates made."""
    pred, pred_n, Delta = model.pred, model.pred_n, model.Delta
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    C = Delta.shape[1]
    Delta[k, c] = 0.0
    for m in range(pred_n[k, c]):
        i = pred[k, c, m]
        pri = _update_predecessor(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only)
        if pri > eps:
            heap_push(heap, hpos, hpri, hsize, k * C + i, pri)
        n += 1
        if n >= u_max:
            break
    return n


@njit(**SK.INLINE)
def _drain(model, n, fast, gamma, eps, u_max, nonpess, z_alpha, q_floor, tried_only):
    """Pop the pair of largest |Delta| and update its predecessors until U_max updates (``n``
    made so far) or an empty queue; then empty the queue. Returns the updates made in all."""
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    C = model.Q.shape[1]
    while n < u_max and hsize[0] > 0:
        item = heap_pop(heap, hpos, hpri, hsize)
        k = item // C
        n = _update_predecessors(model, k, item - k * C, fast, gamma, eps, nonpess, z_alpha, q_floor, tried_only, n,
                                 u_max)
    heap_clear(heap, hpos, hsize)
    return n


@njit(**SK.INLINE)
def _sweep(cells, model, fast):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` int64 (z,);
    ``fast``: clean rows not recomputed, memoised bounds and probabilities (the same bits)."""
    Q, Delta, lp = model.Q, model.Delta, model.lp
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    C = Q.shape[1]
    gamma, eps, u_max = lp[LP_GAMMA], lp[LP_EPS], int(lp[LP_UMAX])
    nonpess, z_alpha, q_floor, tried_only = lp[LP_NONPESS] != 0.0, lp[LP_Z], lp[LP_QFLOOR], lp[LP_V_UNTRIED] != 0.0
    for k in range(cells.shape[0]):
        c = cells[k]
        _update_cell(model, k, c, fast, gamma, nonpess, z_alpha, q_floor, tried_only)
        Delta[k, c] = np.inf
        heap_push(heap, hpos, hpri, hsize, k * C + c, np.inf)
    return _drain(model, 0, fast, gamma, eps, u_max, nonpess, z_alpha, q_floor, tried_only)


@njit(**SK.INLINE)
def _queued_after_first_pops(cells, model, eps):
    """Whether the sweep's first z pops (the active cells) queued a predecessor: one whose
    |Delta| exceeds epsilon after its update (each predecessor of a filter's active cell is
    updated once in those pops, so its Delta now is the one the sweep compared)."""
    pred, pred_n, Delta = model.pred, model.pred_n, model.Delta
    for k in range(cells.shape[0]):
        c = cells[k]
        for m in range(pred_n[k, c]):
            if abs(Delta[k, pred[k, c, m]]) > eps:
                return True
    return False


@njit(**SK.INLINE)
def _replay_queue(cells, model, eps):
    """The queue as :func:`_sweep` leaves it after its first z pops (the active cells, queued at
    priority infinity, each popped before any finite priority): the same pushes and pops in the
    same order (:func:`_queued_after_first_pops`), so the later pops, and their order among
    equal priorities, are :func:`_sweep`'s."""
    pred, pred_n, Delta = model.pred, model.pred_n, model.Delta
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    C = model.Q.shape[1]
    for k in range(cells.shape[0]):
        heap_push(heap, hpos, hpri, hsize, k * C + cells[k], np.inf)
    for _ in range(cells.shape[0]):
        k = heap_pop(heap, hpos, hpri, hsize) // C
        c = cells[k]
        for m in range(pred_n[k, c]):
            i = pred[k, c, m]
            if abs(Delta[k, i]) > eps:
                heap_push(heap, hpos, hpri, hsize, k * C + i, abs(Delta[k, i]))


@njit(**SK.INLINE)
def _sweep_by_filter(cells, model):
    """:func:`_sweep` (``fast``), filter by filter, where that is the same computation.

    The filters' models are independent: the pairs of one filter are updated from its own
    arrays only, so only the queue (one for all filters) and U_max order the work of different
    filters. The sweep's first z pops are the active cells (priority infinity) if no predecessor
    of theirs has an infinite Delta (an active cell a sweep stopped by U_max left unpopped keeps
    it, and would be queued at infinity too); if moreover they have fewer than U_max
    predecessors, those pops update the same cells whatever their order. So each filter's
    active cell and then its predecessors are updated at once, two filters side by side (their
    updates independent, the processor overlaps them); the queue is then rebuilt as the sweep
    has it (:func:`_replay_queue`: only when a predecessor was queued, rare) and drained as the
    sweep drains it. Else the sweep runs as it is."""
    Q, Delta, lp, pred, pred_n = model.Q, model.Delta, model.lp, model.pred, model.pred_n
    z = cells.shape[0]
    C = Q.shape[1]
    gamma, eps, u_max = lp[LP_GAMMA], lp[LP_EPS], int(lp[LP_UMAX])
    nonpess, z_alpha, q_floor, tried_only = lp[LP_NONPESS] != 0.0, lp[LP_Z], lp[LP_QFLOOR], lp[LP_V_UNTRIED] != 0.0
    first = 0
    for k in range(z):
        c = cells[k]
        first += pred_n[k, c]
        for m in range(pred_n[k, c]):
            if math.isinf(Delta[k, pred[k, c, m]]):  # it would be queued at infinity, among the active cells
                return _sweep(cells, model, True)
    if first >= u_max:
        return _sweep(cells, model, True)
    for k in range(0, z, 2):
        k2 = k + 1 if k + 1 < z else k  # an odd last filter runs alone
        c, c2 = cells[k], cells[k2]
        _update_cell(model, k, c, True, gamma, nonpess, z_alpha, q_floor, tried_only)
        Delta[k, c] = 0.0  # popped
        model.hpri[k * C + c] = np.inf  # as the sweep's queue leaves it
        n1 = pred_n[k, c]
        n2 = 0
        if k2 != k:
            _update_cell(model, k2, c2, True, gamma, nonpess, z_alpha, q_floor, tried_only)
            Delta[k2, c2] = 0.0
            model.hpri[k2 * C + c2] = np.inf
            n2 = pred_n[k2, c2]
        for m in range(max(n1, n2)):
            if m < n1:
                _update_predecessor(model, k, pred[k, c, m], True, gamma, nonpess, z_alpha, q_floor, tried_only)
            if m < n2:
                _update_predecessor(model, k2, pred[k2, c2, m], True, gamma, nonpess, z_alpha, q_floor, tried_only)
    if not _queued_after_first_pops(cells, model, eps):
        return first  # the queue the sweep would leave: empty
    _replay_queue(cells, model, eps)
    return _drain(model, first, True, gamma, eps, u_max, nonpess, z_alpha, q_floor, tried_only)


@njit(**SK.NO_NRT)
def sweep(cells, model):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` int64 (z,),
    on the derived row values ``model.lst``, the Wilson memo ``model.wil`` and the clean-row
    flags ``model.clean`` the model keeps: a row whose counts and every successor's V are
    unchanged since its Q was last computed is not recomputed (its Q-update would return the
    bits it has).

    Returns the number of predecessor updates made (at most U_max)."""
    return _sweep_by_filter(cells, model)


@njit(**SK.NO_NRT)
def sweep_reference(cells, model):
    """:func:`sweep` recomputing every row, clean or not, by the straightforward Q-update
    (:func:`_q_reference`; the clean-row flags kept all the same): the reference for tests."""
    return _sweep(cells, model, False)


@njit(**SK.NO_NRT)
def prioritized_sweep(cells, model):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` int64 (z,).

    The reference entry point on the model's counts alone: it rebuilds the derived row values,
    then runs ``sweep`` (which the game loop calls on the values the model keeps). Returns the
    number of predecessor updates made (at most U_max)."""
    build_caches(model)
    return sweep_reference(cells, model)


@njit(**SK.NO_NRT)
def learn_transition(cells_t, a, r, cells_next, terminal, model):
    """Update every filter's model with one player's transition (cells int64 (z,) before and
    after, action a, reward r), then sweep from ``cells_t``. Returns the sweep's updates.

    ``terminal``: a goal ended the transition; every filter moves to its terminal cell."""
    z = cells_t.shape[0]
    term = model.Q.shape[1] - 1
    for k in range(z):
        j = term if terminal else cells_next[k]
        model_add(model, k, cells_t[k], a, j, r)
    return sweep(cells_t, model)


@njit(**SK.NO_NRT)
def learn_stream(cells_t, actions, rewards, cells_next, terminal, model):
    """:func:`learn_transition` for every row of a recorded stream of transitions, in order:
    ``cells_t``, ``cells_next`` int64 (T, z), ``actions`` int64 (T,), ``rewards`` float64 (T,),
    ``terminal`` bool (T,) (what a game loop learns from, one learning player's transition a
    row). Every row must fit the model (:func:`~learners._world_model.fits`; the caller sizes
    its rows first). Returns the predecessor updates made in all."""
    n = 0
    for t in range(cells_t.shape[0]):
        n += learn_transition(cells_t[t], actions[t], rewards[t], cells_next[t], terminal[t], model)
    return n
