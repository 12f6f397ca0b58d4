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
reference counting (``soccer._kernels.NO_NRT``); with the non-pessimistic update the sweep
computes the four rows (actions) of a cell in one pass, action a in vector lane a
(:func:`_q_cell`, :mod:`learners._lanes`: each lane the scalar Q-update's IEEE operations in its
order, masks where the rows differ in length, in their worst transition or in being clean),
reading entry m of the four rows as one vector per field (the world model keeps the action
last: ``lst`` (z, C, N_L, S, A)); so does the plain update (one player, :func:`_q_plain_cell`). It skips clean
rows: a (filter, cell, action) whose counts and every successor's V are unchanged since
its Q was last computed (the model's ``clean`` sets, cleared by a count of the row and by a
change of the bits of a successor's V through the predecessor sets ``pset``) would get the bits
it has; and the non-pessimistic update's Wilson bound and adjusted probabilities
are memoised per row, keyed on (n, position of the worst transition) (``wil``, ``lst[:, :,
L_PADJ]``). :func:`sweep_reference` is the straightforward sweep (every row, every bound and
probability computed), kept for tests (tests/learners/test_sweep_reference.py). With
``learner.q_floor`` (the parameter ``q_floor``, off by default) Q-values below it
are stored as 0, which keeps long runs' sweeps out of the (slow) subnormal floats.
"""

import math

import numpy as np
from numba import njit

from learners._world_model import (L_COUNT, L_MEAN_R, L_PADJ, L_PROB, L_REWARD, N_L, N_W, SET_BITS, W_BOUND, W_COUNT,
                                   W_N, W_WORST, build_caches, cell_bit, model_add, named)
from learners._lanes import (fixed, nonneg, vabs, vadd, vall, vand, vandnot, vany, vbits, vcount, vdiv, veq, vgather,
                             vge, vlane, vload, vlt, vmul, vne, vpack, vselect, vsplat, vsqrt, vstore, vsub, wclear)
from soccer import _kernels as SK

# ``learner.q_floor`` (``q_floor``; default 0: off, every result bit for bit the paper-exact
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
        j = succ[k, i, m, a]
        q += (lst[k, i, L_REWARD, m, a] + gamma * lst[k, i, L_COUNT, m, a] * V[k, j]) / n
    return q


@njit(**SK.INLINE)
def _worst_transition(model, k, i, a, gamma, m_n):
    """The worst existing transition m* of row (k, i, a): argmin_j R(i, a, j) + gamma V(j) (the
    first on ties), as (m*, its value); every successor's value into ``model.vbuf``."""
    V, lst, succ, vbuf = model.V, model.lst, model.succ, model.vbuf
    worst = 0
    worst_v = lst[k, i, L_MEAN_R, 0, a] + gamma * V[k, succ[k, i, 0, a]]
    vbuf[0, a] = worst_v
    for m in range(1, m_n):
        v = lst[k, i, L_MEAN_R, m, a] + gamma * V[k, succ[k, i, m, a]]
        vbuf[m, a] = v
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
    c_w = lst[k, i, L_COUNT, worst, a]
    p_hat = lst[k, i, L_PROB, worst, a]
    p_low = wilson_lower(p_hat, n, z_alpha)
    q = p_low * worst_v
    if m_n > 1:
        d_p = p_low - p_hat  # the others renormalized: P(j) - d_p C_ij / (n - C_ij*)
        rest = n - c_w
        for m in range(m_n):
            if m == worst:
                continue
            p = lst[k, i, L_PROB, m, a] - d_p * lst[k, i, L_COUNT, m, a] / rest
            q += p * vbuf[m, a]
    Q[k, i, a] = q if abs(q) >= q_floor else 0.0


@njit(**SK.INLINE)
def _wilson_lanes(p, n, z):
    """:func:`wilson_lower` in four lanes: p, n vectors, z a float (the same operations in the
    same order)."""
    z2 = vsplat(z * z)
    t1 = vdiv(z2, vmul(vsplat(2.0), n))
    t2 = vdiv(vmul(p, vsub(vsplat(1.0), p)), n)
    t3 = vdiv(z2, vmul(vmul(vsplat(4.0), n), n))
    num = vsub(vadd(p, t1), vmul(vsplat(z), vsqrt(vadd(t2, t3))))
    return vdiv(num, vadd(vsplat(1.0), vdiv(z2, n)))


@njit(**SK.INLINE)
def _q_cell(model, k, i, clean, gamma, z_alpha, q_floor):
    """The non-pessimistic Q-update of the four rows of cell (k, i) at once, action a in lane a
    (:mod:`learners._lanes`), on the rows not in the mask ``clean`` (the cell's clean rows), on
    the Wilson memo and the adjusted probabilities the model keeps (``model.wil``, ``lst[:, :,
    L_PADJ]``): each lane does that row's operations of :func:`_q_reference` in their order, each
    bound and adjusted probability computed once per key (n, position of the worst transition;
    the bound a pure function of (n, count of the worst), the probabilities of (n, position): a
    hit is exact), so every Q gets the bits ``_q_reference`` gives it, and the other rows (and
    rows never tried, n = 0) keep theirs. Entry m of the four rows is one vector per field (the
    world model keeps the action last); a lane past its row's end (m >= succ_n) is masked off
    (its entries are zeros or an earlier row's: valid cells); the successors' values V_k(j) are
    four scalar loads (their cells differ by lane). ``model.vbuf`` float64 (S, A): the
    successors' values, scratch. The four lanes are the four actions
    (``soccer._kernels.N_ACTIONS``). Returns the cell's four Q-values as stored (a vector)."""
    Q, V, n_ia, succ, succ_n, lst, wil, vbuf = (model.Q, model.V, model.n_ia, model.succ, model.succ_n, model.lst,
                                                model.wil, model.vbuf)
    m0, m1, m2, m3 = succ_n[k, i, 0], succ_n[k, i, 1], succ_n[k, i, 2], succ_n[k, i, 3]
    m_max = max(max(m0, m1), max(m2, m3))
    if m_max == 0:
        return vload(Q, (k, i))  # no row tried (n > 0 implies a successor)
    mn = vcount(succ_n, (k, i))  # the rows' lengths, as floats (exact)
    n = vload(n_ia, (k, i))
    active = vandnot(vne(n, vsplat(0.0)), clean)  # rows tried, not clean
    g = vsplat(gamma)
    # every successor's R / C + gamma V (into vbuf) and the worst transition, the first on ties
    wv = vadd(vload(lst, (k, i, L_MEAN_R, 0)), vmul(g, vgather(V, k, succ, (k, i, 0))))
    vstore(vbuf, (0,), wv)
    w = vsplat(0.0)  # the worst transition's position, as a float (as the memo keeps it)
    one = vsplat(1.0)
    fm = w  # m in every lane, counted in floats (exact)
    for m in range(1, m_max):
        v = vadd(vload(lst, (k, i, L_MEAN_R, m)), vmul(g, vgather(V, k, succ, (k, i, m))))
        vstore(vbuf, (m,), v)
        fm = vadd(fm, one)
        lt = vand(vlt(v, wv), vlt(fm, mn))
        wv = vselect(lt, v, wv)
        w = vselect(lt, fm, w)
    # the memo: a row whose key (n, worst) is the memo's keeps its bound and adjusted probabilities
    wn, wc, wb, ww = vload(wil, (k, i, W_N)), vload(wil, (k, i, W_COUNT)), vload(wil, (k, i, W_BOUND)), \
        vload(wil, (k, i, W_WORST))
    need = vandnot(active, vand(veq(wn, n), veq(ww, w)))
    if vany(need):
        w0, w1, w2, w3 = (nonneg(int(vlane(w, 0))), nonneg(int(vlane(w, 1))), nonneg(int(vlane(w, 2))),
                          nonneg(int(vlane(w, 3))))
        c_w = vpack(lst[k, i, L_COUNT, w0, 0], lst[k, i, L_COUNT, w1, 1], lst[k, i, L_COUNT, w2, 2],
                    lst[k, i, L_COUNT, w3, 3])
        p_hat = vpack(lst[k, i, L_PROB, w0, 0], lst[k, i, L_PROB, w1, 1], lst[k, i, L_PROB, w2, 2],
                      lst[k, i, L_PROB, w3, 3])
        bound = vandnot(need, vand(veq(wn, n), veq(wc, c_w)))  # the bound of another key
        if vany(bound):
            wb = vselect(bound, _wilson_lanes(p_hat, n, z_alpha), wb)
            vstore(wil, (k, i, W_BOUND), wb)
        vstore(wil, (k, i, W_N), vselect(need, n, wn))
        vstore(wil, (k, i, W_COUNT), vselect(need, c_w, wc))
        vstore(wil, (k, i, W_WORST), vselect(need, w, ww))
        d_p = vsub(wb, p_hat)  # the others renormalized: P(j) - d_p C_ij / (n - C_ij*)
        rest = vsub(n, c_w)
        q = vmul(wb, wv)
        fm = vsplat(0.0)
        for m in range(m_max):
            other = vand(vlt(fm, mn), vne(w, fm))  # the row's other transitions
            fresh = vsub(vload(lst, (k, i, L_PROB, m)), vdiv(vmul(d_p, vload(lst, (k, i, L_COUNT, m))), rest))
            p = vselect(vand(other, need), fresh, vload(lst, (k, i, L_PADJ, m)))
            vstore(lst, (k, i, L_PADJ, m), p)
            q = vselect(other, vadd(q, vmul(p, vload(vbuf, (m,)))), q)  # inactive lanes: not stored
            fm = vadd(fm, one)
    else:
        q = vmul(wb, wv)
        fm = vsplat(0.0)
        for m in range(m_max):
            other = vand(vlt(fm, mn), vne(w, fm))
            q = vselect(other, vadd(q, vmul(vload(lst, (k, i, L_PADJ, m)), vload(vbuf, (m,)))), q)
            fm = vadd(fm, one)
    q = vselect(vge(vabs(q), vsplat(q_floor)), q, vsplat(0.0))
    q = vselect(active, q, vload(Q, (k, i)))
    vstore(Q, (k, i), q)
    return q


@njit(**SK.INLINE)
def _q_plain_cell(model, k, i, clean, gamma, q_floor):
    """The plain Q-update (:func:`_plain_q`) of the four rows of cell (k, i) at once, action a in
    lane a, on the rows not in the mask ``clean`` (the cell's clean rows): each lane does its
    row's operations in their order (a lane past its row's end adds nothing), so every Q gets
    the bits ``_plain_q`` gives it; the other rows (and rows never tried) keep theirs. Returns
    the cell's four Q-values as stored (a vector)."""
    Q, V, n_ia, succ, succ_n, lst = model.Q, model.V, model.n_ia, model.succ, model.succ_n, model.lst
    m0, m1, m2, m3 = succ_n[k, i, 0], succ_n[k, i, 1], succ_n[k, i, 2], succ_n[k, i, 3]
    m_max = max(max(m0, m1), max(m2, m3))
    if m_max == 0:
        return vload(Q, (k, i))  # no row tried
    mn = vcount(succ_n, (k, i))
    n = vload(n_ia, (k, i))
    active = vandnot(vne(n, vsplat(0.0)), clean)
    g = vsplat(gamma)
    one = vsplat(1.0)
    q = vsplat(0.0)
    fm = q
    for m in range(m_max):
        t = vmul(vmul(g, vload(lst, (k, i, L_COUNT, m))), vgather(V, k, succ, (k, i, m)))
        t = vdiv(vadd(vload(lst, (k, i, L_REWARD, m)), t), n)
        q = vselect(vlt(fm, mn), vadd(q, t), q)
        fm = vadd(fm, one)
    q = vselect(vge(vabs(q), vsplat(q_floor)), q, vsplat(0.0))
    q = vselect(active, q, vload(Q, (k, i)))
    vstore(Q, (k, i), q)
    return q


@njit(**SK.NO_NRT)
def q_update(model, k, i, a):
    """Q_k(i, a) := sum_j P_k(j | i, a) (R_k(i, a, j) + gamma V_k(j)), with the
    non-pessimistic probabilities of the appendix when ``non_pessimistic``. Unvisited (i, a)
    keep Q.

    The reference entry point on the model's counts alone (it rebuilds the derived row values
    first); the sweep runs ``_q_cell`` and ``_q_plain_cell`` on the values the model keeps."""
    build_caches(model)
    p = named(model.lp)
    _q_reference(model, k, i, a, p.gamma, p.non_pessimistic != 0.0, p.z_alpha, p.q_floor)


# ---- the priority queue: an indexed binary max-heap over items k * C + c --------------------
@njit(**SK.INLINE)
def _heap_swap(heap, hpos, a, b):
    ia = nonneg(heap[a])  # items and positions are never negative: told to LLVM (nonneg)
    ib = nonneg(heap[b])
    heap[a] = ib
    heap[b] = ia
    hpos[ib] = a
    hpos[ia] = b


@njit(**SK.INLINE)
def _sift_down(heap, hpos, hpri, n, p):
    """Move heap position p down until its children (among the first n) are not larger."""
    p = nonneg(p)
    while True:
        l = nonneg(2 * p + 1)
        if l >= n:
            break
        best = l
        r = l + 1
        if r < n and hpri[nonneg(heap[r])] > hpri[nonneg(heap[l])]:
            best = r
        if hpri[nonneg(heap[best])] <= hpri[nonneg(heap[p])]:
            break
        _heap_swap(heap, hpos, p, best)
        p = best


@njit(**SK.INLINE)
def heap_push(heap, hpos, hpri, hsize, item, pri):
    """Insert ``item`` at priority ``pri``, or move it there if it is queued already (``heap``,
    ``hpos`` int64 (n,), ``hpri`` float64 (n,), ``hsize`` int64 (1,): the model's queue)."""
    item = nonneg(item)
    p = hpos[item]
    if p < 0:
        p = nonneg(hsize[0])
        heap[p] = item
        hpos[item] = p
        hsize[0] += 1
    p = nonneg(p)
    hpri[item] = pri
    # sift up
    while p > 0:
        parent = nonneg((p - 1) // 2)
        if hpri[nonneg(heap[parent])] >= hpri[nonneg(heap[p])]:
            break
        _heap_swap(heap, hpos, p, parent)
        p = parent
    # sift down (the priority may have fallen)
    _sift_down(heap, hpos, hpri, hsize[0], p)


@njit(**SK.INLINE)
def heap_pop(heap, hpos, hpri, hsize):
    """Remove and return the item of highest priority (the heap must not be empty)."""
    top = nonneg(heap[0])
    n = nonneg(hsize[0] - 1)
    hsize[0] = n
    hpos[top] = -1
    if n > 0:
        last = nonneg(heap[n])
        heap[0] = last
        hpos[last] = 0
        _sift_down(heap, hpos, hpri, n, 0)
    return top


@njit(**SK.INLINE)
def heap_clear(heap, hpos, hsize):
    """Empty the queue (every queued item's ``hpos`` back to -1)."""
    for m in range(hsize[0]):
        hpos[nonneg(heap[m])] = -1
    hsize[0] = 0


# ---- the sweep --------------------------------------------------------------------------
@njit(**SK.INLINE)
def _refresh_v(Q, V, n_ia, k, i, tried_only):
    """V_k(i) := max_a Q_k(i, a); with ``tried_only`` over the tried actions (0 if none)."""
    if not tried_only:
        v = Q[k, i, 0]
        for a in range(1, SK.N_ACTIONS):  # a constant count: unrolled
            if Q[k, i, a] > v:
                v = Q[k, i, a]
        V[k, i] = v
        return
    found = False
    v = 0.0
    for a in range(SK.N_ACTIONS):
        if n_ia[k, i, a] > 0.0 and (not found or Q[k, i, a] > v):
            v = Q[k, i, a]
            found = True
    V[k, i] = v


@njit(**SK.INLINE)
def _max_lanes(q, n, tried_only):
    """:func:`_refresh_v`'s V from the cell's four Q-values ``q`` and counts ``n`` (vectors, as
    stored; the same comparisons in the same order): the maximum lane of q, with ``tried_only``
    of the lanes whose n is positive (0 if none)."""
    if not tried_only:
        v = vlane(q, 0)
        for a in range(1, SK.N_ACTIONS):  # a constant count: unrolled
            if vlane(q, a) > v:
                v = vlane(q, a)
        return v
    found = False
    v = 0.0
    for a in range(SK.N_ACTIONS):
        if vlane(n, a) > 0.0 and (not found or vlane(q, a) > v):
            v = vlane(q, a)
            found = True
    return v


@njit(**SK.INLINE)
def _same_bits(x, y):
    """Whether the floats x and y have the same bits (NaN: never; 0.0 and -0.0 differ)."""
    return x == y and (x != 0.0 or math.copysign(1.0, x) == math.copysign(1.0, y))


@njit(**SK.INLINE)
def _update_cell(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only):
    """Q_k(i, a) for every action a, then V_k(i); every action of i becomes clean, and a change
    of V_k(i) makes every row it is a successor of unclean (one AND-NOT per word of the
    predecessor sets, the four actions' words at once). ``fast``: only the actions whose row is not clean (a clean row's
    Q-update would give the bits it has), the four rows in vector lanes (``_q_cell``,
    ``_q_plain_cell``; V from the Q-values they return, in registers); else every action by
    ``_q_reference``."""
    clean = model.clean
    w = i // SET_BITS
    bit = cell_bit(i)
    V = model.V
    v_old = V[k, i]
    if fast:
        rows = vbits(clean, (k, w), bit)  # the cell's clean rows
        if vall(rows):
            return  # V_k(i) is the maximum of the Q-values it was refreshed from
        if nonpess:
            q = _q_cell(model, k, i, rows, gamma, z_alpha, q_floor)
        else:
            q = _q_plain_cell(model, k, i, rows, gamma, q_floor)
        V[k, i] = _max_lanes(q, vload(model.n_ia, (k, i)), tried_only)
    else:
        for a in range(model.Q.shape[2]):
            _q_reference(model, k, i, a, gamma, nonpess, z_alpha, q_floor)
        _refresh_v(model.Q, V, model.n_ia, k, i, tried_only)
    for a in range(SK.N_ACTIONS):
        clean[k, w, a] |= bit
    if not _same_bits(V[k, i], v_old):  # the rows it is a successor of are not clean
        pset = model.pset
        for u in range(clean.shape[1]):
            wclear(clean, (k, u), pset, (k, i, u))  # the four actions' words at once


@njit(**SK.INLINE)
def _sweep(cells, model, fast):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` int64 (z,);
    ``fast``: clean rows not recomputed, memoised bounds and probabilities (the same bits)."""
    Q, V, Delta, p = model.Q, model.V, model.Delta, named(model.lp)
    pred, pred_n = model.pred, model.pred_n
    heap, hpos, hpri, hsize = model.heap, model.hpos, model.hpri, model.hsize
    z = cells.shape[0]
    C = nonneg(Q.shape[1])
    gamma = p.gamma
    eps = p.epsilon
    u_max = int(p.u_max)
    nonpess = p.non_pessimistic != 0.0
    z_alpha = p.z_alpha
    tried_only = p.v_untried != 0.0
    q_floor = p.q_floor
    for k in range(z):
        c = nonneg(cells[k])
        _update_cell(model, k, c, fast, gamma, nonpess, z_alpha, q_floor, tried_only)
        Delta[k, c] = np.inf
        heap_push(heap, hpos, hpri, hsize, k * C + c, np.inf)
    n = 0
    while n < u_max and hsize[0] > 0:
        item = heap_pop(heap, hpos, hpri, hsize)
        k = nonneg(item // C)  # both non-negative: no floor fix-up
        c = nonneg(item - k * C)
        Delta[k, c] = 0.0
        for m in range(pred_n[k, c]):  # the predecessors of (k, c), in the order they became ones
            i = nonneg(pred[k, c, m])
            v_old = V[k, i]
            _update_cell(model, k, i, fast, gamma, nonpess, z_alpha, q_floor, tried_only)
            Delta[k, i] += V[k, i] - v_old
            if abs(Delta[k, i]) > eps:
                heap_push(heap, hpos, hpri, hsize, k * C + i, abs(Delta[k, i]))
            n += 1
            if n >= u_max:
                break
    heap_clear(heap, hpos, hsize)
    return n


@njit(**SK.NO_NRT)
def sweep(cells, model):
    """"Our Prioritized Sweeping" (paper appendix) from the active cells ``cells`` int64 (z,),
    on the derived row values ``model.lst``, the Wilson memo ``model.wil`` and the clean-row
    flags ``model.clean`` the model keeps: a row whose counts and every successor's V are
    unchanged since its Q was last computed is not recomputed (its Q-update would return the
    bits it has).

    Returns the number of predecessor updates made (at most U_max)."""
    # the extents that are constants (the actions, the fields of lst and wil), told to LLVM here
    # (an assumption inside an inlined function is lost): the address arithmetic multiplies by
    # constants, not by run-time extents
    fixed(model.Q, 2, SK.N_ACTIONS)
    fixed(model.n_ia, 2, SK.N_ACTIONS)
    fixed(model.succ, 3, SK.N_ACTIONS)
    fixed(model.succ_n, 2, SK.N_ACTIONS)
    fixed(model.lst, 2, N_L)
    fixed(model.lst, 4, SK.N_ACTIONS)
    fixed(model.wil, 2, N_W)
    fixed(model.wil, 3, SK.N_ACTIONS)
    fixed(model.vbuf, 1, SK.N_ACTIONS)
    fixed(model.clean, 2, SK.N_ACTIONS)
    fixed(model.pset, 3, SK.N_ACTIONS)
    return _sweep(cells, model, True)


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
    fixed(model.n_ia, 2, SK.N_ACTIONS)  # the constant extents model_add meets (as in sweep)
    fixed(model.succ, 3, SK.N_ACTIONS)
    fixed(model.succ_n, 2, SK.N_ACTIONS)
    fixed(model.lst, 2, N_L)
    fixed(model.lst, 4, SK.N_ACTIONS)
    fixed(model.clean, 2, SK.N_ACTIONS)
    fixed(model.pset, 3, SK.N_ACTIONS)
    z = cells_t.shape[0]
    term = model.Q.shape[1] - 1
    a = nonneg(a)  # indices (cells and actions are never negative)
    for k in range(z):
        j = nonneg(term if terminal else cells_next[k])
        model_add(model, k, nonneg(cells_t[k]), a, j, r)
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
