"""Compiled game loop of a team acting on CMAC filters, and the CMAC model's whole game (paper
section 3: "Selecting an action", then, after each player action, "we update all filter models
and use PS to compute the new Q-functions").

Every step of a game is :func:`team_step`, the step of a team acting on CMAC filters (shared
with CMAC-Q, :mod:`learners._cmac_q`): the learning players' Max-random actions from their
active cells (:mod:`learners._cmac_action`), the simulator's shared step
(:func:`soccer._kernels.game_step`), and their new active cells (:mod:`learners._cmac_cells`),
computed once per step and reused for the next step's actions. The CMAC model's game
(:func:`play_game`) adds, per learning player's transition, the world-model update and a
prioritized sweep (:func:`learners._sweep.learn_transition`).
"""

from collections import namedtuple
from enum import IntEnum

from numba import njit

from learners._cmac_action import max_random_rule, q_values, q_values_tried
from learners._cmac_cells import active_cells
from learners._sweep import learn_transition
from learners._world_model import fits, named
from soccer import _kernels as SK

# ---- the CMAC model's choices (learner.*): each option's name is the setting's value, its value
# the code its slot of the layout learners._world_model.LP holds
class Ties(IntEnum):
    """``learner.ties``: argmax ties broken uniformly at random, or the first maximal action."""

    random = 0
    first = 1


class Combine(IntEnum):
    """``learner.combine``: Q(x, a) the mean over all filters, or over the filters that tried (f_k, a)."""

    mean = 0
    tried = 1


class VUntried(IntEnum):
    """``learner.v_untried``: V_k(c) the max over all actions (untried: Q = 0), or over tried
    actions only (the sweep, learners._sweep, reads the code: nonzero = exclude)."""

    include = 0
    exclude = 1


class Goal(IntEnum):
    """``learner.goal``: a goal transition is terminal, or bootstrapped from the kick-off state."""

    terminal = 0
    bootstrap = 1


class LastStep(IntEnum):
    """``learner.last_step``: the game's last transition is stored like any other, terminal, or
    not stored."""

    transition = 0
    terminal = 1
    drop = 2


#: The learning team's cells in a game loop: ``cells``, ``cells_next`` int64 (P, z) (before /
#: after the step; the loop swaps them) and ``qv`` float64 (A,) scratch of the action choice.
Work = namedtuple("Work", ("cells", "cells_next", "qv"))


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
    one on ties (:func:`~learners._cmac_action.max_random_rule`), and Q(x, a) over the filters
    that tried (f_k, a) (:func:`~learners._cmac_action.q_values_tried`, which reads ``n_ia``)
    instead of all. Q float64 (z, C, A); qv float64 (A,): scratch.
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
    :data:`~soccer._kernels.Scratch` and :data:`~soccer._kernels.Game`; ``layout`` a
    :data:`~learners._cmac_cells.FilterTable`, ``model`` a :data:`~learners._world_model.Model`,
    ``work`` a :data:`Work`).

    The CMAC team's step (:func:`team_step`: Max-random actions from the active cells, the
    shared simulator step, the new active cells) plus, with ``learn``, every learning player's
    transition updating the filter models and running a prioritized sweep (goal transitions
    are terminal; the game's last one by ``last_step``).

    Starts at step ``t0`` (0: the kick-off) and, when learning, stops before a step whose
    transitions might not fit the model (:func:`~learners._world_model.fits`): the caller grows
    it (:func:`~learners._world_model.grown`) and resumes at the returned step, the game's state
    (arrays, the cells in ``work``) unchanged. Returns (goals for, goals against, predecessor
    updates made, the step it stopped before: the game's length when it is over)."""
    ts = m.pos.shape[0] // 2
    first = game.side * ts
    lp = model.lp
    # (.value: numba compares a float with an int, not with an IntEnum member)
    p = named(lp)
    rule = (p.p_max, p.ties == Ties.first.value, p.combine == Combine.tried.value)
    bootstrap_goals = p.goal == Goal.bootstrap.value
    last_rule = int(p.last_step)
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
        if learn and not (last and last_rule == LastStep.drop.value):
            terminal = (r != 0.0 and not bootstrap_goals) or (last and last_rule == LastStep.terminal.value)
            for p in range(ts):
                updates += learn_transition(cells[p], s.actions[first + p], r, cells_next[p], terminal, model)
        cells, cells_next = cells_next, cells
    gf, ga = SK.side_score(m, game.side)
    return gf, ga, updates, t_end
