"""Compiled kernels of CMAC-Q(lambda) (paper section 4, "Learning with Q(lambda)" and "CMAC
Q(lambda) set-up"; the appendix "Q(lambda)-learning"; docs/reading.md §2.3, ``learner=cmac_q``).

Every filter k keeps its own Q-function Q_k(c, a) over its cells (the appendix's
filter/cell/action pairs, FCAPs) and learns it independently with online Peng-Williams
Q(lambda) and replacing traces; actions are chosen on the mean over filters
(:func:`learners._cmac_action.q_values`) by the Max-random rule (:func:`learners._cmac_action.max_random`).

One player's transition (c_t, a_t, r_t, c_{t+1}) updates, in every filter k::

    e'_t = r_t + gamma V_k(c_{t+1}) - Q_k(c_t, a_t)      (V = max_a Q; V(next) = 0 after a goal)
    e_t  = r_t + gamma V_k(c_{t+1}) - V_k(c_t)
    l(k, c, a) <- gamma lambda l(k, c, a)                 for every FCAP
    Q_k(c, a)  <- Q_k(c, a) + alpha(k, c, a) e_t l(k, c, a) for every FCAP
    n(k, c_t, a_t) += 1;  alpha(k, c_t, a_t) = alpha_c / n^beta
    Q_k(c_t, a_t) <- Q_k(c_t, a_t) + alpha(k, c_t, a_t) e'_t
    l(k, c_t, a_t) <- 1;  l(k, c_t, a) <- 0 for a != a_t   (replacing traces)

So the FCAP visited at time s receives e'_s and then (gamma lambda)^(t-s) e_t at every later
t of the episode: the lambda-return of Peng & Williams (an FCAP visited again also receives
e_t through its older trace before the trace is replaced, as in their algorithm). (The appendix prints the trace update
with indices l_{t+1} / l_t; read literally it would weight the most recent FCAPs' e_t by 1
rather than gamma lambda, which is not a lambda-return; we follow the Peng-Williams /
Wiering-Schmidhuber 1998 order: decay, use, then set the visited trace.)

Learning rate: ``n(k, c, a)`` counts the e'-updates of the FCAP (the times it occurred), and
``alpha(k, c, a)`` is alpha_c / n^beta from its n-th occurrence until its next one: the
trace updates it receives in between use that same rate. This is the definition the lazy form
below can equal exactly (to rounding); counting every trace update as an "update" would give
every live FCAP a new rate at every step, which no O(1) postponed update can reproduce.

Two implementations of the same update, on the same arrays:

* ``Traces.plain``: the reference; every trace is decayed and used at every step,
  O(players x filters x cells x actions) per transition. ``E`` holds the traces l.
* ``Traces.fast``: "fast online Q(lambda)" (Wiering & Schmidhuber, Machine Learning 33, 1998),
  O(players x filters x actions) per transition. A global factor phi = (gamma lambda)^t
  (per team: every player makes one transition per step), per player p and filter k the
  accumulated ``Dl[p, k]`` = sum_t e_t phi_t, per FCAP ``E[p] = l / phi`` (set to 1/phi_s at a
  visit) and per cell ``dl[p]``, the value of ``Dl`` at the cell's last "local update" (a
  local update always covers every action of a cell, so one value per cell suffices). The local
  update ``Q += alpha (Dl - dl) E; dl = Dl`` applies every postponed trace update; it runs on
  a cell before the cell's Q-values are read (action selection, V and Q of a transition),
  after ``Dl`` has grown (so that the visited cell's own trace term is applied before its
  rate and traces change). Every change of an FCAP's alpha comes right after a local update
  of that FCAP, so the postponed updates use the same rate the plain form uses.
  Rescaling: phi shrinks by gamma lambda per step and 1/phi would overflow within a 5000-step
  game (0.784^5000 ~ 1e-528). Precision matters before that: ``Dl - dl`` is a difference of
  sums of size |Dl| that is multiplied by 1/phi_s, so its rounding error is about
  eps |Dl| / phi_s (measured on a game stream: 1e-14 for a threshold of 1e-4, 2e-11 for 1e-8,
  2e-3 for 1e-16; rescaling only near underflow would be useless). So when the next phi
  would fall below ``rescale_below``, every postponed update is applied
  (a flush of all FCAPs), ``E *= phi``, ``Dl = dl = 0`` and phi = 1: O(table) once per
  log(rescale_below) / log(gamma lambda) steps. A trace that would become subnormal is set to 0
  (in both forms: it is below the smallest normal double, DBL_MIN).

Multiple players (policy sharing): one shared Q, alpha and n; each player has its own traces
(``E``, ``dl``, ``Dl`` carry a leading player axis), since a player's TD errors say nothing
about the FCAPs another player visited. The players' transitions of one step are applied in
player order (filters are independent, so the kernels loop filter by filter, players in order
within a filter: the same result as player by player). A goal ends the episode of every player: its transitions are terminal
(V(next) = 0), then all traces are cleared (after a flush). So does the end of the game (the
last step's transition is an ordinary, bootstrapped one from the final observation).

Arrays (allocated once by :class:`learners.cmac_q.CMACQ`; z filters, C = max cells,
A = ``soccer._kernels.N_ACTIONS`` = 4 actions (a compile-time constant of these kernels, so the
action loops unroll), P = players of the learning team):

* ``Q``, ``alpha``, ``nupd`` float64 (z, C, A): Q-values, current learning rate, e'-updates;
* ``E`` float64 (P, z, C, A), ``dl`` float64 (P, z, C), ``Dl`` float64 (P, z): traces and the
  lazy bookkeeping (the plain form uses only ``E``);
* ``atab`` float64 (M,): alpha_c / n^beta for n < M (``atab[0]`` unused), computed by
  :func:`alpha_table` with the same expression as the kernels' fallback for n >= M, so
  tabulated and computed rates are the same numbers (the table only saves a power per update);
* ``tstate`` float64 (N_TS,): phi and counters; ``lp`` float64 (N_LP,): parameters.

All of them are held in one :data:`Tables`, the structure the kernels take.

A game (:func:`play_game`) is the CMAC team's step shared with the CMAC model
(:func:`learners._cmac_loop.team_step`: Max-random actions from the filters' active cells around
the simulator's shared step, :func:`soccer._kernels.game_step`) plus the Q(lambda) update
of every learning player's transition.

Performance notes: the local update is a closure inside the kernel, V and the rate are
forced-inline functions (``soccer._kernels.INLINE``): both are inlined, while a real call per
cell of a function taking arrays would cost more than the update itself. Action selection sums
the filters' Q-values in registers (:func:`learners._cmac_action.q_values`). Where the learning
step's time goes, and the variants that measured no faster: docs/speed.md. The lazy form is the
default because its cost does not grow with the live traces, as the paper's appendix asks.
"""

from collections import namedtuple
from enum import IntEnum

import numpy as np
from numba import njit

from learners._cmac_action import CMAC_LP
from learners._cmac_loop import begin_team_game, team_step
from learners._lanes import vadd, vload, vmul, vsplat, vstore
from soccer import _kernels as SK
from soccer._layout import Layout

# the learner parameter vector ``lp`` (float64): the learner.* setting at each index
# (learners.cmac_q.CMACQConf; soccer.schema.pack builds it), after the parameters every CMAC
# kernel reads (CMAC_LP: gamma; P_max, set per game by the exploration schedule)
LP = Layout(CMAC_LP)
LP.slot("lambda")  # lambda of the team's size (read as lambda_)
LP.slot("alpha_c")
LP.slot("beta")
LP.slot("rescale_below")  # fast form: rescale when phi would fall below this
N_LP = LP.size
#: ``named(lp)``: the parameters float64 (N_LP,) as one record, a field one load (Layout.reader)
named = LP.reader()

# trace state (float64)
TS_PHI = 0
TS_RESCALES = 1  # rescaling events so far (diagnostic)
TS_EPISODES = 2  # episode ends (goals and game ends) so far (diagnostic)
N_TS = 3



class Traces(IntEnum):
    """``learner.traces``: the Q(lambda) form (module docstring), the kernels' ``mode``."""

    fast = 0
    plain = 1


#: The learner's arrays (module docstring "Arrays") as the one structure the kernels take.
Tables = namedtuple("Tables", ("Q", "alpha", "nupd", "E", "dl", "Dl", "atab", "tstate", "lp"))
#: A recorded game's learning stream: ``cells`` int64 (t_end + 1, P, z), ``actions`` int64
#: (t_end, P), ``rewards`` float64 (t_end,), ``goals`` bool (t_end,); all of length 0: none.
Record = namedtuple("Record", ("cells", "actions", "rewards", "goals"))

#: actions per FCAP row (compile-time constant)
A = SK.N_ACTIONS

#: traces below the smallest normal double are set to 0 (subnormal arithmetic is slow)
DBL_MIN = np.finfo(np.float64).tiny


@njit(**SK.NO_NRT)
def alpha_table(alpha_c, beta, out):
    """out float64 (M,) := alpha_c / n^beta for n = 1 .. M - 1; out[0] = 0."""
    out[0] = 0.0
    for i in range(1, out.shape[0]):
        n = float(i)
        out[i] = alpha_c / n ** beta


@njit(**SK.INLINE)
def _rate(n, atab, alpha_c, beta):
    """alpha_c / n^beta, tabulated below atab.shape[0] (see alpha_table)."""
    i = int(n)
    if i < atab.shape[0]:
        return atab[i]
    return alpha_c / n ** beta


@njit(**SK.INLINE)
def _add_traced(Q, alpha, E, q, k, c, d):
    """Q[k, c, :] += alpha[k, c, :] * (d * E[q, k, c, :]): the four actions in vector lanes
    (:mod:`learners._lanes`), each lane the scalar operations in their order (LLVM does not
    vectorize the four-action loop itself: it cannot rule out that Q, alpha and E overlap)."""
    vstore(Q, (k, c), vadd(vload(Q, (k, c)), vmul(vload(alpha, (k, c)), vmul(vsplat(d), vload(E, (q, k, c))))))


@njit(**SK.INLINE)
def _local_update(Q, alpha, E, dl, Dl, q, k, c):
    """The postponed update of player q's traces on cell c of filter k, applied: nothing if
    ``Dl - dl`` is 0 (it would add exactly 0), else :func:`_add_traced` and dl := Dl."""
    D = Dl[q, k]
    d = D - dl[q, k, c]
    if d != 0.0:
        _add_traced(Q, alpha, E, q, k, c, d)
        dl[q, k, c] = D


@njit(**SK.INLINE)
def _vmax(Q, k, c):
    """V_k(c) = max_a Q_k(c, a)."""
    v = Q[k, c, 0]
    for a in range(1, A):
        v = max(v, Q[k, c, a])
    return v


# ---- fast (lazy) form -------------------------------------------------------------------
@njit(**SK.NO_NRT)
def flush(tab):
    """Apply every postponed update of every FCAP (O(table)): a local update of every cell."""
    Q, alpha, E, dl, Dl = tab.Q, tab.alpha, tab.E, tab.dl, tab.Dl
    P, z, C, _ = E.shape
    for q in range(P):
        for k in range(z):
            for c in range(C):
                _local_update(Q, alpha, E, dl, Dl, q, k, c)


@njit(**SK.NO_NRT)
def rescale(tab):
    """Flush, then fold phi into the traces: E *= phi, Dl = dl = 0, phi = 1."""
    flush(tab)
    E, dl, Dl, tstate = tab.E, tab.dl, tab.Dl, tab.tstate
    phi = tstate[TS_PHI]
    P, z, C, _ = E.shape
    for q in range(P):
        for k in range(z):
            Dl[q, k] = 0.0
            for c in range(C):
                dl[q, k, c] = 0.0
                for a in range(A):
                    l = E[q, k, c, a] * phi
                    E[q, k, c, a] = l if l >= DBL_MIN else 0.0
    tstate[TS_PHI] = 1.0
    tstate[TS_RESCALES] += 1.0


@njit(**SK.NO_NRT)
def fast_step(cells, actions, r, cells_next, terminal, tab):
    """The lazy form of one step's transitions of all P players (in order within each filter).

    Decays phi (rescaling first if it would fall below rescale_below). Afterwards the Q-values
    of every player's new active cells are up to date, so action selection reads them as they
    are. A local update whose ``Dl - dl`` is 0 is skipped (it would add exactly 0)."""
    Q, alpha, nupd, E, dl, Dl = tab.Q, tab.alpha, tab.nupd, tab.E, tab.dl, tab.Dl
    atab, tstate, lp = tab.atab, tab.tstate, tab.lp
    P = cells.shape[0]
    z = cells.shape[1]
    par = named(lp)
    gamma = par.gamma
    alpha_c = par.alpha_c
    beta = par.beta
    gl = gamma * par.lambda_
    if tstate[TS_PHI] * gl < par.rescale_below:
        rescale(tab)
    phi = tstate[TS_PHI] * gl
    tstate[TS_PHI] = phi
    inv_phi = 1.0 / phi

    def lu(q, k, c):  # the local update of player q's traces on cell c of filter k
        _local_update(Q, alpha, E, dl, Dl, q, k, c)

    # Filters are independent, so the loop runs filter by filter (cache locality), players in
    # order within each filter. Invariant at the start of a step: every player's active cells
    # are current for every player's traces (established by the previous step, a rescale or an
    # episode end). So player p's cell c only lacks the updates of the players q < p.
    for k in range(z):
        for p in range(P):
            a_t = actions[p]
            c = cells[p, k]
            for q in range(p):
                lu(q, k, c)
            v_t = _vmax(Q, k, c)
            v_next = 0.0
            cn = c
            if not terminal:
                cn = cells_next[p, k]
                if cn == c:
                    v_next = v_t
                else:
                    for q in range(P):
                        lu(q, k, cn)
                    v_next = _vmax(Q, k, cn)
            target = r + gamma * v_next
            e_prime = target - Q[k, c, a_t]
            e = target - v_t
            Dl[p, k] += e * phi
            lu(p, k, c)  # this step's e_t on p's own (decayed) traces of cell c
            if cn != c:
                lu(p, k, cn)
            n = nupd[k, c, a_t] + 1.0
            nupd[k, c, a_t] = n
            al = _rate(n, atab, alpha_c, beta)
            alpha[k, c, a_t] = al
            Q[k, c, a_t] += al * e_prime
            for a in range(A):  # replacing (one select per action: a zeroing loop becomes a memset call)
                E[p, k, c, a] = inv_phi if a == a_t else 0.0
            dl[p, k, c] = Dl[p, k]  # (already so unless e_t = 0)
        # player p's new cell is current for q <= p; bring in the players processed after p
        if not terminal:
            for p in range(P - 1):
                cn = cells_next[p, k]
                for q in range(p + 1, P):
                    lu(q, k, cn)


# ---- plain (reference) form -------------------------------------------------------------
@njit(**SK.NO_NRT)
def plain_step(cells, actions, r, cells_next, terminal, tab):
    """One step's transitions of all P players, updating every trace. Filters are independent;
    within a filter the players are taken in order."""
    Q, alpha, nupd, E, atab, lp = tab.Q, tab.alpha, tab.nupd, tab.E, tab.atab, tab.lp
    P = cells.shape[0]
    z = cells.shape[1]
    C = Q.shape[1]
    par = named(lp)
    gamma = par.gamma
    gl = gamma * par.lambda_
    alpha_c = par.alpha_c
    beta = par.beta

    for k in range(z):
        for p in range(P):
            a_t = actions[p]
            c = cells[p, k]
            v_next = 0.0 if terminal else _vmax(Q, k, cells_next[p, k])
            target = r + gamma * v_next
            e_prime = target - Q[k, c, a_t]
            e = target - _vmax(Q, k, c)
            for cc in range(C):
                for a in range(A):
                    l = E[p, k, cc, a]
                    if l != 0.0:
                        l *= gl
                        if l < DBL_MIN:
                            l = 0.0
                        E[p, k, cc, a] = l
                        Q[k, cc, a] += alpha[k, cc, a] * (e * l)
            n = nupd[k, c, a_t] + 1.0
            nupd[k, c, a_t] = n
            al = _rate(n, atab, alpha_c, beta)
            alpha[k, c, a_t] = al
            Q[k, c, a_t] += al * e_prime
            for a in range(A):
                E[p, k, c, a] = 0.0
            E[p, k, c, a_t] = 1.0


# ---- one step, one episode --------------------------------------------------------------
@njit(**SK.NO_NRT)
def end_episode(mode, tab):
    """A goal or the end of the game: apply what is postponed, clear every player's traces."""
    if mode == Traces.fast.value:  # (.value: numba compares an int with an int, not an IntEnum member)
        flush(tab)
    tab.E[:] = 0.0
    tab.dl[:] = 0.0
    tab.Dl[:] = 0.0
    tab.tstate[TS_PHI] = 1.0
    tab.tstate[TS_EPISODES] += 1.0


@njit(**SK.INLINE)
def learn_step(mode, cells, actions, r, cells_next, terminal, tab):
    """The transitions of all P learning players of one time step, in player order.

    cells, cells_next int64 (P, z): active cells before/after the step; actions int64 (P,);
    r float: the team's reward; terminal: a goal was scored (then the episode ends)."""
    if mode == Traces.fast.value:
        fast_step(cells, actions, r, cells_next, terminal, tab)
    else:
        plain_step(cells, actions, r, cells_next, terminal, tab)
    if terminal:
        end_episode(mode, tab)


@njit(**SK.NO_NRT)
def replay(mode, rec, tab):
    """Learn from a recorded game ``rec`` (a :data:`Record`, as :func:`play_game` records it)."""
    for t in range(rec.actions.shape[0]):
        learn_step(mode, rec.cells[t], rec.actions[t], rec.rewards[t], rec.cells[t + 1], rec.goals[t], tab)
    end_episode(mode, tab)


# ---- a whole game -----------------------------------------------------------------------
@njit(**SK.NO_NRT)
def play_game(m, s, game, learn, mode, layout, tab, work, rec):
    """One game of the CMAC-Q team (side ``game.side``) against the scripted team of ``game``
    (m, s, game: the match's :data:`~soccer._kernels.MatchState`,
    :data:`~soccer._kernels.Scratch` and :data:`~soccer._kernels.Game`; layout, work: the
    filters' :data:`~learners._cmac_cells.FilterTable` and :data:`~learners._cmac_loop.Work`).

    The CMAC team's step (:func:`learners._cmac_loop.team_step`: Max-random actions with P_max =
    P_max (``p_max``) from the active cells, whose Q-values are up to date (see :func:`fast_step`),
    the shared simulator step, the new active cells) plus, with ``learn``, every player's
    transition (:func:`learn_step`; a goal ends the episode, and so does the end of the game).
    With a non-empty ``rec`` (a :data:`Record`) the stream is recorded into it. Returns
    (goals for, against).
    """
    ts = m.pos.shape[0] // 2
    first = game.side * ts
    rule = (named(tab.lp).p_max, False, False)  # ties at random, Q(x, a) the mean over all filters
    record = rec.rewards.shape[0] > 0
    acts = s.actions[first:first + ts]  # the learning players' actions (a view)
    cells = work.cells
    cells_next = work.cells_next
    begin_team_game(m, s, game, layout, cells)
    t_end = SK.game_length(m)
    for t in range(t_end):
        r = team_step(m, s, game, t, layout, tab.Q, tab.Q, rule, cells, cells_next, work.qv)  # (n_ia unread)
        if record:
            for p in range(ts):  # element by element: a slice copy would allocate
                rec.actions[t, p] = acts[p]
                for k in range(cells.shape[1]):
                    rec.cells[t, p, k] = cells[p, k]
            rec.rewards[t] = r
            rec.goals[t] = r != 0.0
        if learn:
            learn_step(mode, cells, acts, r, cells_next, r != 0.0, tab)
        cells, cells_next = cells_next, cells
    if record:
        for p in range(ts):
            for k in range(cells.shape[1]):
                rec.cells[t_end, p, k] = cells[p, k]
    if learn:
        end_episode(mode, tab)
    return SK.side_score(m, game.side)
