"""PIPE's probabilistic prototype trees and their learning, in plain Python ([PIPE97] 3-4;
the algorithm, its readings and its defaults: :mod:`learners.pipe`, whose learner drives these
functions; the compiled program evaluation: :mod:`learners._pipe`).

Every function reads PIPE's settings from one :class:`Setup` (the checked ``learner.*`` object and
the observation size) and draws from the ``numpy.random.Generator`` it is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional

import numpy as np

from learners import _pipe as PK

if TYPE_CHECKING:
    from learners.pipe import PIPEConf

ARITY = [int(a) for a in PK.ARITY]


@dataclass(frozen=True)
class Setup:
    """What PIPE's algorithm reads: its settings ``cfg`` (the schema's object, checked once) and
    the instruction set of observations of ``n_inputs`` (|S|, R's opcode, the trees per program)."""

    cfg: PIPEConf
    n_inputs: int

    @property
    def n_instructions(self) -> int:
        """|S|: functions, inputs and R."""
        return PK.n_instructions(self.n_inputs)

    @property
    def op_r(self) -> int:
        return PK.op_r(self.n_inputs)

    @property
    def n_trees(self) -> int:
        """One tree per action, and G's with ``greediness``."""
        return PK.n_trees(self.cfg.greediness)

    def constant(self, u: float) -> float:
        """A random constant R of the uniform ``u`` in [0, 1): U[random_constant.low, .high)."""
        rc = self.cfg.random_constant
        return rc.low + (rc.high - rc.low) * u


# ---- the probabilistic prototype tree ------------------------------------------------------
class Node:
    """A PPT node: ``p`` float64 (|S|,) probabilities over the instructions (opcode order of
    :mod:`learners._pipe`), ``r`` its random constant R_{d,w}, ``children`` (grown on demand,
    at most MAX_ARITY)."""

    __slots__ = ("p", "r", "children")

    def __init__(self, p: np.ndarray, r: float):
        self.p = p
        self.r = float(r)
        self.children: list[Node] = []


def initial_vector(s: Setup) -> np.ndarray:
    """P_T / |T| for every terminal, (1 - P_T) / |F| for every function: float64 (|S|,)."""
    p = np.empty(s.n_instructions)
    p[: PK.N_FUNCTIONS] = (1.0 - s.cfg.p_t) / PK.N_FUNCTIONS
    p[PK.N_FUNCTIONS:] = s.cfg.p_t / (s.n_inputs + 1)
    return p


def new_node(s: Setup, rng: np.random.Generator) -> Node:
    """A fresh PPT node (initial vector, R uniform in [r_low, r_high))."""
    return Node(initial_vector(s), s.constant(rng.random()))


def new_ppt(s: Setup, rng: np.random.Generator) -> list[Node]:
    """One root per tree of a team program (per action, and G with ``greediness``)."""
    return [new_node(s, rng) for _ in range(s.n_trees)]


def child(node: Node, j: int, s: Setup, rng: np.random.Generator) -> Node:
    """Child j of ``node``, created (and the PPT grown) if missing. Children are always
    requested in order 0, 1, ..., so exactly the missing one is appended."""
    while len(node.children) <= j:
        node.children.append(new_node(s, rng))
    return node.children[j]


# ---- programs ------------------------------------------------------------------------------
@dataclass
class Program:
    """A team program: prefix arrays of its trees (one per action, and G with ``greediness``), concatenated.

    ``ops`` int64 (L,), ``consts`` float64 (L,) (R values, 0 elsewhere), ``starts`` int64 (trees + 1,);
    ``fitness``: goals against - goals for of its game, or the mean over its ``games`` (None
    until played); ``total``: the sum over its games."""

    ops: np.ndarray
    consts: np.ndarray
    starts: np.ndarray
    fitness: Optional[float] = None
    games: int = 0
    total: float = 0.0

    def scored(self, goals_for: int, goals_against: int) -> None:
        """Add one game's goal difference; fitness = the mean over its games (one game: the
        difference itself, as a float)."""
        self.games += 1
        self.total += float(goals_against - goals_for)
        self.fitness = self.total / self.games

    @property
    def size(self) -> int:
        """|PROG|: nodes of all trees."""
        return int(self.ops.shape[0])

    def tree(self, a: int) -> tuple[np.ndarray, np.ndarray]:
        return self.ops[self.starts[a]:self.starts[a + 1]], self.consts[self.starts[a]:self.starts[a + 1]]


def make_program(trees: list[tuple[list[int], list[float]]]) -> Program:
    """A Program from per-tree (ops, consts) prefix lists."""
    ops = [op for t, _ in trees for op in t]
    consts = [c for _, cs in trees for c in cs]
    starts = np.zeros(len(trees) + 1, np.int64)
    starts[1:] = np.cumsum([len(t) for t, _ in trees])
    return Program(np.asarray(ops, np.int64), np.asarray(consts, np.float64), starts)


def _draw(p: np.ndarray, u: float) -> int:
    """Inverse-CDF draw of an index of the (possibly unnormalised) weights p with u in [0, 1).

    If the weights are all 0 (a guard excluded every instruction a node still allows, e.g. a
    node learnt to be a certain function at the depth limit), the draw is uniform over the
    terminals."""
    cum = np.cumsum(p)
    if not cum[-1] > 0.0:
        n_terminals = p.shape[0] - PK.N_FUNCTIONS
        return PK.N_FUNCTIONS + min(int(u * n_terminals), n_terminals - 1)
    i = int(np.searchsorted(cum, u * cum[-1], side="right"))
    if i >= p.shape[0]:  # rounding at the top end: the last positive entry
        i = int(np.flatnonzero(p > 0)[-1])
    return i


def sample_tree(root: Node, s: Setup, rng: np.random.Generator) -> tuple[list[int], list[float]]:
    """One tree drawn depth first from the PPT rooted at ``root`` ([PIPE97] 3.2), with the
    depth/size guard of ``s``. Returns prefix (ops, consts) lists."""
    ops: list[int] = []
    consts: list[float] = []
    op_r = s.op_r
    state = [0, 1]  # nodes placed, open argument slots (including the one being filled)

    def visit(node: Node, depth: int) -> None:
        used, open_slots = state
        room = s.cfg.guard.max_nodes - used - open_slots  # the largest arity that still fits
        if depth >= s.cfg.guard.max_depth:
            room = 0
        p = node.p
        if room < PK.MAX_ARITY:
            p = p.copy()
            for f in range(PK.N_FUNCTIONS):
                if ARITY[f] > room:
                    p[f] = 0.0
        op = _draw(p, rng.random())
        if op < PK.N_FUNCTIONS:
            ar = ARITY[op]
            state[0] += 1
            state[1] += ar - 1
            ops.append(op)
            consts.append(0.0)
            for j in range(ar):
                visit(child(node, j, s, rng), depth + 1)
            return
        state[0] += 1
        state[1] -= 1
        ops.append(op)
        if op == op_r:
            value = node.r if node.p[op_r] > s.cfg.t_r else s.constant(rng.random())
            consts.append(float(value))
        else:
            consts.append(0.0)

    visit(root, 0)
    return ops, consts


def sample_program(ppt: list[Node], s: Setup, rng: np.random.Generator) -> Program:
    """A team program: one tree from each action's PPT."""
    return make_program([sample_tree(root, s, rng) for root in ppt])


def used_nodes(ppt: list[Node], prog: Program, s: Setup, rng: np.random.Generator
               ) -> list[tuple[Node, int, float]]:
    """(PPT node, opcode, constant) of every node of ``prog``, in prefix order over the trees.

    Walks the PPT along the program's structure; nodes missing there (pruned since the program
    was drawn, e.g. for the elitist) are created as on generation."""
    out: list[tuple[Node, int, float]] = []
    for a, root in enumerate(ppt):
        ops, consts = prog.tree(a)
        pos = [0]

        def walk(node: Node) -> None:
            i = pos[0]
            op = int(ops[i])
            out.append((node, op, float(consts[i])))
            pos[0] += 1
            if op < PK.N_FUNCTIONS:
                for j in range(ARITY[op]):
                    walk(child(node, j, s, rng))

        walk(root)
        if pos[0] != ops.shape[0]:
            raise ValueError(f"tree {a} is not one prefix expression ({pos[0]} of {ops.shape[0]} nodes read)")
    return out


def probability(used: list[tuple[Node, int, float]]) -> float:
    """P(PROG) = product of the probabilities of the instructions it used (in prefix order)."""
    return math.prod(float(node.p[op]) for node, op, _ in used)


def fitness_ratio(fit_b: float, fit_el: float, s: Setup) -> float:
    """(eps + FIT(el)) / (eps + FIT(b)) on the fitness scale of ``s.cfg.fitness_offset``."""
    if s.cfg.fitness_offset is None:
        fb, fe = fit_b - fit_el, 0.0
    else:
        fb, fe = max(fit_b + s.cfg.fitness_offset, 0.0), max(fit_el + s.cfg.fitness_offset, 0.0)
    return (s.cfg.epsilon + fe) / (s.cfg.epsilon + fb)


def target_probability(p_b: float, fit_b: float, fit_el: float, s: Setup) -> float:
    """P_TARGET = P(b) + (1 - P(b)) lr (eps + FIT(el)) / (eps + FIT(b))."""
    return p_b + (1.0 - p_b) * s.cfg.lr * fitness_ratio(fit_b, fit_el, s)


def adapt(ppt: list[Node], prog: Program, fit_b: float, fit_el: float, s: Setup,
          rng: np.random.Generator) -> int:
    """Learning from ``prog`` ([PIPE97] 4.1 step 3): raise the probabilities of the
    instructions it used by c_lr lr (1 - P) until P(prog) >= P_TARGET, renormalise, and store
    its random constants. Returns the number of increments made.

    The loop also stops if an increment no longer changes any probability (all of them within
    rounding of 1, with a target that rounding puts out of reach)."""
    used = used_nodes(ppt, prog, s, rng)
    target = target_probability(probability(used), fit_b, fit_el, s)
    q = [float(node.p[op]) for node, op, _ in used]
    step = s.cfg.c_lr * s.cfg.lr
    k = 0
    while math.prod(q) < target:
        raised = [x + step * (1.0 - x) for x in q]
        if raised == q:
            break
        q = raised
        k += 1
    op_r = s.op_r
    for (node, op, value), new in zip(used, q):
        p = node.p
        others = float(p.sum() - p[op])
        if others > 0.0:
            p *= (1.0 - new) / others
        p[op] = new
        if op == op_r:
            node.r = value
    return k


def mutate(ppt: list[Node], prog: Program, s: Setup, rng: np.random.Generator) -> int:
    """Mutation of the nodes ``prog`` used ([PIPE97] 4.1 step 4). Returns entries mutated."""
    used = used_nodes(ppt, prog, s, rng)
    prob = s.cfg.p_m / (s.n_instructions * math.sqrt(len(used)))
    hits = 0
    for node, _, _ in used:
        hit = rng.random(s.n_instructions) < prob
        if hit.any():
            node.p[hit] += s.cfg.mr * (1.0 - node.p[hit])
            node.p /= node.p.sum()
            hits += int(hit.sum())
    return hits


def prune(node: Node, s: Setup) -> None:
    """[PIPE97] 4.1 step 5: below a node whose largest probability exceeds T_P, drop the
    children its most likely instruction does not use (all of them for a terminal)."""
    top = int(np.argmax(node.p))
    if node.p[top] > s.cfg.t_p:
        keep = ARITY[top] if top < PK.N_FUNCTIONS else 0
        del node.children[keep:]
    for c in node.children:
        prune(c, s)


def ppt_size(node: Node) -> int:
    """Nodes of the PPT below and including ``node``."""
    return 1 + sum(ppt_size(c) for c in node.children)


def tree_str(ops, consts, n_inputs: int) -> str:
    """A readable infix/prefix rendering of one prefix tree (x<k> = input k)."""
    pos = [0]
    op_r = PK.op_r(n_inputs)

    def rec() -> str:
        i = pos[0]
        pos[0] += 1
        op = int(ops[i])
        if op < PK.N_FUNCTIONS:
            args = [rec() for _ in range(ARITY[op])]
            name = PK.FUNCTION_NAMES[op]
            if ARITY[op] == 2:
                return f"({args[0]} {name} {args[1]})"
            return f"{name}({', '.join(args)})"
        if op == op_r:
            return f"{float(consts[i]):.3g}"
        return f"x{op - PK.FIRST_INPUT}"

    return rec()
