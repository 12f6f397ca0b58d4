"""Compiled kernels of the PIPE learner: program evaluation and a whole game (paper section 4
"PIPE" and "PIPE set-up"; Salustowicz & Schmidhuber, "Probabilistic Incremental Program
Evolution", Evolutionary Computation 5(2), 1997, section 2 "Program representation";
docs/reading.md §2.4, ``learner=pipe``).

A team program is one tree per action (``N_ACTIONS`` = 4 trees; a fifth, the greediness tree G,
with ``learner.greediness``), stored as flat prefix arrays:

* ``ops``    int64 (L,):   opcodes of all trees, concatenated, each tree in prefix order;
* ``consts`` float64 (L,): the value of each ``R`` (random constant) node, 0 elsewhere;
* ``starts`` int64 (A + 1,): tree ``a`` is ``ops[starts[a]:starts[a + 1]]``.

Opcodes: the functions ``OP_ADD .. OP_IFLTZ`` (arities in ``ARITY``), then the terminals: input
component ``k`` of the observation is ``FIRST_INPUT + k`` (docs/reading.md §1.10 order), and ``R`` is
``op_r(d) = FIRST_INPUT + d`` for an observation of ``d`` components (16 or 24).

Evaluation scans a tree's prefix array backwards with a value stack (every argument is
evaluated; there are no side effects). The operators are protected so that a result is never
NaN or inf (constants in the float64 vector ``ep``, read by name, ``e = named(ep)``; the
layout ``EP`` from ``learner=pipe``, :class:`learners.pipe.PIPEConf`):

* ``+ - *``: the exact result, clamped to [-value_bound, value_bound];
* ``%`` (protected division) a % b = 1 if |b| < div_eps, else a / b (clamped);
* ``sin``, ``cos``: as is (their arguments are finite);
* ``exp`` a = exp(min(a, exp_clip)) (clamped);
* ``log`` (protected) a = 0 if |a| < log_eps, else log|a|;
* ``ifltz`` (a, b, c) = b if a < 0 else c.

Every operand is finite and bounded by value_bound, so no operation can produce NaN.

Actions (:func:`pick_action`): each learning player evaluates the trees on its own
observation; the outputs o_a of the 4 action trees give p_a = exp(beta (o_a - max o)) / sum_b
exp(beta (o_b - max o)) (softmax), and the action is drawn with the step's uniform
``u[i, U_PICK]`` by inverse CDF. The default is beta = 1 (``learner.inv_temp``); two
departures (docs/fidelity.md round 4) change the mapping: ``learner.action=argmax`` takes the
largest output (the first on ties, no draw), and ``learner.greediness`` evolves a fifth tree G
whose output sets beta = inv_temp * |G(x)| in every state. Each pick adds its largest action
probability to ``pmax`` (a diagnostic: how decisive the policy is along a game). A game (:func:`play_game`) adds only this
action choice to the simulator's shared step (:func:`soccer._kernels.game_step`: the scripted
opponent team, the step, the frame, the learning players' observations); PIPE learns between
games (:mod:`learners.pipe`).
"""

import math
from collections import namedtuple
from enum import IntEnum

import numpy as np
from numba import njit

from soccer import _kernels as SK
from soccer._layout import Layout

# ---- opcodes ------------------------------------------------------------------------------
OP_ADD = 0
OP_SUB = 1
OP_MUL = 2
OP_DIV = 3  # protected division "%"
OP_SIN = 4
OP_COS = 5
OP_EXP = 6  # clipped exp
OP_LOG = 7  # protected log
OP_IFLTZ = 8
N_FUNCTIONS = 9
FIRST_INPUT = N_FUNCTIONS
#: arity of every function opcode (terminals have arity 0)
ARITY = np.array([2, 2, 2, 2, 1, 1, 1, 1, 3], np.int64)
MAX_ARITY = 3
FUNCTION_NAMES = ("+", "-", "*", "%", "sin", "cos", "exp", "rlog", "ifltz")

# ---- evaluation parameters -------------------------------------------------------------------
#: ``ep`` float64 (N_EP,): the learner.* settings (learners.pipe.PIPEConf; soccer.schema.pack
#: builds the vector), read by name from its record view ``e = named(ep)``: ``e.exp_clip`` is
#: ``learner.eval.exp_clip``.
EP = Layout()
EP.slot("eval.exp_clip")
EP.slot("eval.div_eps")
EP.slot("eval.log_eps")
EP.slot("eval.value_bound")
EP.slot("inv_temp")    # the softmax's inverse temperature beta
EP.slot("action")      # an ActionRule code
EP.slot("greediness")  # 1: a fifth tree G scales beta by |G(x)|
N_EP = EP.size
#: ``ep`` as one record of float64 fields (EP.names), the vector's own memory.
_as_record = EP.reader()


class ActionRule(IntEnum):
    """``learner.action``: the output -> action mapping (module docstring)."""

    softmax = 0
    argmax = 1


#: A team program as the kernels take it: ``ops``, ``consts``, ``starts`` (above).
TeamProgram = namedtuple("TeamProgram", ("ops", "consts", "starts"))
#: Evaluation inputs: ``ep`` float64 (N_EP,) the operators' constants and the action mapping,
#: and scratch: ``stack`` float64 (>= the longest tree), ``outs`` float64 (trees,) the trees'
#: outputs, ``pmax`` float64 (2,) accumulated over picks: the sum of the largest action
#: probability and the number of picks.
Evaluator = namedtuple("Evaluator", ("ep", "stack", "outs", "pmax"))


def n_trees(greediness: bool) -> int:
    """Trees of a team program: one per action, and the greediness tree G if evolved."""
    return SK.N_ACTIONS + (1 if greediness else 0)


def op_r(n_inputs: int) -> int:
    """Opcode of the random constant R for observations of ``n_inputs`` components."""
    return FIRST_INPUT + n_inputs


def n_instructions(n_inputs: int) -> int:
    """|S| = functions + inputs + R."""
    return N_FUNCTIONS + n_inputs + 1


@njit(**SK.INLINE)
def named(ep):
    """The evaluation parameters float64 (N_EP,) by name: ``ep``'s record (a numba record, read
    at the cost of an index; :meth:`~soccer._layout.Layout.reader`), callable from Python too."""
    return _as_record(ep)


@njit(**SK.NO_NRT)
def _clamp(x, bound):
    if x > bound:
        return bound
    if x < -bound:
        return -bound
    return x


@njit(**SK.NO_NRT)
def apply_op(op, a, b, c, e):
    """The protected result of function ``op`` on arguments a, b, c (unused ones ignored); ``e``
    the evaluation parameters (:func:`named`)."""
    bound = e.value_bound
    if op == OP_ADD:
        return _clamp(a + b, bound)
    if op == OP_SUB:
        return _clamp(a - b, bound)
    if op == OP_MUL:
        return _clamp(a * b, bound)
    if op == OP_DIV:
        if abs(b) < e.div_eps:
            return 1.0
        return _clamp(a / b, bound)
    if op == OP_SIN:
        return math.sin(a)
    if op == OP_COS:
        return math.cos(a)
    if op == OP_EXP:
        return _clamp(math.exp(min(a, e.exp_clip)), bound)
    if op == OP_LOG:
        if abs(a) < e.log_eps:
            return 0.0
        return math.log(abs(a))
    # OP_IFLTZ
    if a < 0.0:
        return b
    return c


@njit(**SK.NO_NRT)
def eval_tree(ops, consts, start, end, x, stack, e):
    """Value of the prefix tree ``ops[start:end]`` on input x float64 (d,).

    stack: float64 scratch of at least ``end - start`` entries; ``e`` the evaluation parameters
    (:func:`named`). Returns a finite float64."""
    r_op = FIRST_INPUT + x.shape[0]
    sp = 0
    for i in range(end - 1, start - 1, -1):
        op = ops[i]
        if op >= FIRST_INPUT:
            if op == r_op:
                stack[sp] = consts[i]
            else:
                stack[sp] = x[op - FIRST_INPUT]
            sp += 1
            continue
        ar = ARITY[op]
        # the first argument is the subtree right after i: it was evaluated last (on top)
        a = stack[sp - 1]
        b = stack[sp - 2] if ar >= 2 else 0.0
        c = stack[sp - 3] if ar >= 3 else 0.0
        sp -= ar
        stack[sp] = apply_op(op, a, b, c, e)
        sp += 1
    return stack[0]


@njit(**SK.NO_NRT)
def eval_program(ops, consts, starts, x, stack, e, out):
    """out float64 (A,) := the value of every tree of the team program on input x (d,)."""
    for a in range(starts.shape[0] - 1):
        out[a] = eval_tree(ops, consts, starts[a], starts[a + 1], x, stack, e)


@njit(**SK.NO_NRT)
def softmax_pick(o, n, beta, u_pick):
    """Action drawn from softmax(beta o[:n]) (o float64 (>= n,), finite; beta >= 0 finite) with
    the uniform u_pick in [0, 1). Returns (action, its largest action probability). At beta = 1
    every weight is exp(o_a - max o), bit for bit (1 * x is x)."""
    m = o[0]
    for a in range(1, n):
        if o[a] > m:
            m = o[a]
    total = 0.0
    for a in range(n):
        total += math.exp(beta * (o[a] - m))
    target = u_pick * total
    acc = 0.0
    last = 0
    for a in range(n):
        w = math.exp(beta * (o[a] - m))
        if w > 0.0:
            last = a
        acc += w
        if acc > target:
            return a, 1.0 / total
    return last, 1.0 / total


@njit(**SK.NO_NRT)
def argmax_pick(o, n):
    """The first action of largest output among o[:n]."""
    best = 0
    for a in range(1, n):
        if o[a] > o[best]:
            best = a
    return best


@njit(**SK.NO_NRT)
def pick_action(o, u_pick, e, pmax):
    """The action of the trees' outputs o float64 (trees,) by the mapping of ``e`` (module
    docstring), with the uniform u_pick; adds its largest action probability to pmax[0] and 1
    to pmax[1]."""
    pmax[1] += 1.0
    if e.action == ActionRule.argmax.value:  # (.value: numba compares a float with an int)
        pmax[0] += 1.0
        return argmax_pick(o, SK.N_ACTIONS)
    beta = e.inv_temp
    if e.greediness != 0.0:
        # |G| is bounded by value_bound; so is beta, so that beta * 0 is never inf * 0
        beta = min(beta * abs(o[SK.N_ACTIONS]), e.value_bound)
    a, p = softmax_pick(o, SK.N_ACTIONS, beta, u_pick)
    pmax[0] += p
    return a


@njit(**SK.INLINE)
def program_actions(prog, ev, obs, first, ts, u, actions):
    """Evaluate the shared program on each learning player's observation (row i of obs
    float64 (n, d), i = first .. first + ts - 1) and draw its action into ``actions``."""
    e = named(ev.ep)
    for i in range(first, first + ts):
        eval_program(prog.ops, prog.consts, prog.starts, obs[i], ev.stack, e, ev.outs)
        actions[i] = pick_action(ev.outs, u[i, SK.U_PICK], e, ev.pmax)


@njit(**SK.NO_NRT)
def play_game(m, s, game, prog, ev):
    """One game of the PIPE team (side ``game.side``) with one team program ``prog`` (a
    :data:`TeamProgram`; ``ev`` an :data:`Evaluator`) against the scripted team of ``game``
    (m, s, game: the match's :data:`~soccer._kernels.MatchState`,
    :data:`~soccer._kernels.Scratch` and :data:`~soccer._kernels.Game`).

    Around the shared step (:func:`soccer._kernels.game_step`) the loop adds only the action
    choice: every learning player evaluates the trees on its observation and picks its action
    (:func:`pick_action`, ``U_PICK``); PIPE learns between games. Returns (goals for, goals
    against) of the PIPE team."""
    ts = m.pos.shape[0] // 2
    first = game.side * ts
    SK.begin_game(m, s, game)
    for t in range(SK.game_length(m)):
        program_actions(prog, ev, s.obs, first, ts, game.U[t], s.actions)
        SK.game_step(m, s, game, t)
    return SK.side_score(m, game.side)
