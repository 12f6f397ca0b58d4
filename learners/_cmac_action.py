"""Compiled action choice of a CMAC (paper section 3, "Selecting an action").

The Q-value of action a for input x is the mean of the active cells' Q-values,
Q(x, a) = sum_k Q_k(f_k, a) / z (:func:`q_values`), and the action is chosen by the Max-random
rule: the action of maximal Q-value with probability P_max, a uniformly random one otherwise
(:func:`max_random`). Two readings the paper leaves open are here too: the mean over only the
filters that tried (f_k, a) (:func:`q_values_tried`) and the first maximal action on ties
(:func:`max_random_rule`). Both CMAC learners (the CMAC model and CMAC-Q) choose by them.
"""

from numba import njit

from soccer import _kernels as SK
from soccer._layout import Layout

assert SK.N_ACTIONS == 4  # q_values spells out one accumulator per action

#: The parameters every CMAC learner's vector ``lp`` float64 begins with, at the same indices
#: (each learner's layout extends it: learners._world_model.LP, learners._cmac_q.LP)
CMAC_LP = Layout()
CMAC_LP.slot("gamma")  # gamma, the discount factor
CMAC_LP.slot("p_max")  # P_max of the Max-random rule


@njit(**SK.NO_NRT)
def q_values(Q, cells, out):
    """out float64 (A = 4,) := Q(x, a) = sum_k Q_k(f_k, a) / z (paper section 3), from Q float64
    (z, C, A) and the active cells int64 (z,).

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
    """out float64 (A,) := mean over the filters k whose (f_k, a) was tried (``n_ia`` float64
    (z, C, A) > 0) of Q_k(f_k, a) (0 where no filter tried a): untried pairs do not dilute the
    average (a reading, ``learner.combine``)."""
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
    """Max-random rule on qv float64 (A,): with probability p_max the greedy action (ties
    uniformly at random), else a uniformly random action. u_coin, u_pick: uniforms in [0, 1).
    Returns the action (int)."""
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
