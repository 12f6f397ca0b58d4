"""PIPE, Probabilistic Incremental Program Evolution (paper section 3 "PIPE" and section 4
"PIPE set-up"; Salustowicz & Schmidhuber, Evolutionary Computation 5(2), 1997 — cited below
as [PIPE97] with its section numbers; docs/reading.md §2.4, ``learner=pipe``).

What is implemented, and where a reading of [PIPE97] or a default of ours was needed:

* **Programs** ([PIPE97] 2): instructions S = F u T, F = {+, -, *, % (protected division),
  sin, cos, exp (clipped), rlog (protected log), ifltz(a, b, c)}, T = the 16/24 inputs
  (docs/reading.md §1.10) and the generic random constant R. A *team program* is one tree per action
  (4 trees); all players of the team evaluate the same program (policy sharing, paper
  section 2) and draw their action from the softmax of the 4 outputs (compiled:
  :mod:`learners._pipe`).
* **PPT** ([PIPE97] 3.1): one probabilistic prototype tree per action. A node holds a
  probability vector over S, initialised to P_T / |T| for every terminal and (1 - P_T) / |F|
  for every function, and a random constant R_{d,w} drawn uniformly from
  [random_constant.low, random_constant.high).
* **Program generation** ([PIPE97] 3.2): depth first from the root; at each node an
  instruction is drawn from its vector; missing child nodes are created on demand (the PPT
  grows). If R is drawn, the program uses R_{d,w} when P_{d,w}(R) > T_R, else a fresh uniform
  value. Guard (ours, ``guard.*``): a node at depth ``max_depth`` (root = 0) may only draw a
  terminal, and a function whose arity would let the tree exceed ``max_nodes`` nodes is
  excluded; the remaining entries of the vector are renormalised for that draw only. With
  the defaults the guard almost never binds.
* **Generation-based learning** ([PIPE97] 4.1): a population of ``population`` programs is
  sampled at the start of a generation; each plays one training game; fitness = goals
  against - goals for (lower is better; default). PROG_b = the best of the generation
  (the first on ties), PROG_el = the best so far (replaced when PROG_b is strictly better).
  Learning from PROG_b: P(PROG_b) = product of the probabilities of the instructions it used
  (over all 4 trees), P_TARGET = P(PROG_b) + (1 - P(PROG_b)) lr (eps + FIT(el)) / (eps +
  FIT(b)); every used instruction probability is raised by c_lr lr (1 - P) repeatedly until
  P(PROG_b) >= P_TARGET; each touched vector's other entries are rescaled so it sums to 1;
  R_{d,w} := the value PROG_b used at every node where it used R (so that constants that PIPE
  reuses, P(R) > T_R, are the ones of good programs). Then **mutation** ([PIPE97] 4.1, step
  4): every node used by PROG_b mutates each entry with probability P_M / (|S| sqrt(|PROG_b|))
  (|PROG_b| = nodes of all 4 trees) by P += mr (1 - P), and a mutated vector is renormalised.
  Then **pruning** ([PIPE97] 4.1, step 5): where a node's largest probability exceeds T_P, the
  children its most likely instruction does not use are removed (all of them for a terminal).
* **Fitness scale** (ours, ``fitness_offset``): P_TARGET's ratio assumes FIT >= 0 (in
  [PIPE97] fitness is an error, 0 at best); goals against - goals for is often negative, and
  eps + FIT(b) can be 0. With ``fitness_offset: null`` (default) fitness is measured from the
  elitist's, FIT' = FIT - FIT(el) >= 0, so the ratio is eps / (eps + FIT(b) - FIT(el)) in
  (0, 1]; a number c instead uses max(FIT + c, 0) in the stated formula.
* **Elitist learning** ([PIPE97] 4.2): before each generation, with probability P_el
  (repeatedly, so a geometric number of times) the PPT is adapted towards PROG_el as above
  with PROG_b := PROG_el (ratio 1, no mutation), then pruned; it costs no game.
  P_el must be < 1.
* **Departures** (docs/fidelity.md round 4; each off by default, each a named reading in
  ``conf/reading/pipe_*.yaml``): the output mapping's sharpness ``inv_temp`` (softmax of
  inv_temp * o) or ``action: argmax``; ``greediness``, a fifth evolved tree G with the softmax
  at inv_temp * |G(x)|; ``fitness_games`` k > 1, each program plays k training games and its
  fitness is their mean (the budget of games stays, so a generation costs k times the games);
  ``elitist_replay``, the elitist takes the first slot of every population after the first and
  plays again, its fitness the mean of all its games (a lucky elitist regresses and can be
  replaced).
* **Test games** (paper section 4: "the best program found during the most recent
  generation"): the best program of the latest completed generation. Before the first
  generation completes: the best of the current generation's programs played so far, or, if
  none has played yet, its first program (no extra random draws, so testing never changes
  the training stream).

All random draws (PPT constants, program sampling, mutation, elitist coin) come from the
learner's own ``numpy.random.Generator`` ``self.rng``; games draw nothing (the trial's
uniforms U decide the actions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from learners import _pipe as PK
from learners.base import Learner, LearnerConf
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.schema import MISSING, SettingError, choice, flag, integer, number, optional, pack, section
from soccer.sim import Match

ARITY = [int(a) for a in PK.ARITY]


@dataclass
class RandomConstantConf:
    """``learner.random_constant.*`` (ours): R_{d,w} and fresh constants are uniform in [low,
    high) (PIPE paper)."""

    low: float = number(0.0)
    high: float = number(1.0)


@dataclass
class EvalConf:
    """``learner.eval.*`` (ours): the protected operators' constants (:mod:`learners._pipe`)."""

    exp_clip: float = number(20.0, doc="exp(a) = exp(min(a, exp_clip))")
    div_eps: float = number(1.0e-6, 0, doc="a % b = 1 if |b| < div_eps")
    log_eps: float = number(1.0e-6, 0, doc="rlog(a) = 0 if |a| < log_eps, else log|a|")
    value_bound: float = number(1.0e12, 0, lo_open=True,
                                doc="every +, -, *, %, exp result is clamped to [-value_bound, value_bound]")


@dataclass
class GuardConf:
    """``learner.guard.*`` (ours): bounds on a sampled tree (almost never binding with p_t = 0.8)."""

    max_depth: int = integer(17, 0, "a node at this depth (root = 0) draws only terminals (Koza's limit)")
    max_nodes: int = integer(256, 1, "no function is drawn whose arity would make a tree exceed this")


@dataclass
class PIPEConf(LearnerConf):
    """``learner=pipe`` (paper sections 3 and 4 "PIPE set-up"; docs/reading.md §2.4). The paper
    defers PIPE's parameters to its reference [22]; every default is the project's (the module
    docstring says what each one does)."""

    name: str = "pipe"
    population: int = integer(10, 1, "default: programs per generation, one training game each "
                              "(1000 games = 100 generations)")
    p_t: float = number(0.8, 0, 1, doc="default: initial total probability of the terminals in a PPT node")
    epsilon: float = number(1.0, 0, lo_open=True, doc="default: fitness constant eps in P_TARGET")
    lr: float = number(0.2, 0, 1, lo_open=True, doc="default: learning rate")
    c_lr: float = number(0.1, 0, 1, lo_open=True, doc="PIPE paper: each increment raises P by c_lr * lr * (1 - P)")
    p_el: float = number(0.0, 0, 1, hi_open=True, doc="default: probability of elitist learning before a "
                         "generation (< 1: it repeats while a coin says so)")
    p_m: float = number(0.1, 0, 1, doc="default: mutation probability P_M (per entry: P_M / (|S| sqrt|PROG_b|))")
    mr: float = number(0.2, 0, 1, doc="default: mutation rate (P += mr * (1 - P))")
    t_r: float = number(0.3, 0, 1, doc="default: a node reuses its constant R_{d,w} when P(R) > T_R")
    t_p: float = number(0.999999, 0, 1, doc="default: pruning threshold T_P")
    fitness_offset: Optional[float] = optional(None, number(MISSING), "ours: null = fitness measured from the "
                                               "elitist's (FIT - FIT(el) >= 0) in P_TARGET's ratio; a number c = "
                                               "use max(FIT + c, 0) (FIT = against - for)")
    action: str = choice("softmax", PK.ActionRule, "default: softmax = an action drawn from softmax(inv_temp * "
                         "outputs); argmax = the largest output (a departure)")
    inv_temp: float = number(1.0, 0, lo_open=True, doc="default 1: the softmax's inverse temperature (other "
                             "values are a departure)")
    greediness: bool = flag(False, "a departure: a fifth evolved tree G sets the inverse temperature to "
                            "inv_temp * |G(x)| in each state")
    fitness_games: int = integer(1, 1, "paper: 1 game per program; k > 1 (a departure): k games each, fitness "
                                 "their mean, the same budget of training games")
    elitist_replay: bool = flag(False, "a departure: the elitist plays again in the first slot of every "
                                "population, its fitness the mean of its games")
    random_constant: RandomConstantConf = section(RandomConstantConf)
    eval: EvalConf = section(EvalConf)
    guard: GuardConf = section(GuardConf)

    def validate(self) -> None:
        rc = self.random_constant
        if not rc.low < rc.high:
            raise SettingError("random_constant", {"low": rc.low, "high": rc.high}, "low < high")


@dataclass(frozen=True)
class Settings:
    """PIPE's parameters (:class:`PIPEConf`) for observations of ``n_inputs``."""

    n_inputs: int
    population: int
    p_t: float
    epsilon: float
    lr: float
    c_lr: float
    p_el: float
    p_m: float
    mr: float
    t_r: float
    t_p: float
    fitness_offset: Optional[float]
    r_low: float
    r_high: float
    max_depth: int
    max_nodes: int
    n_trees: int
    fitness_games: int
    elitist_replay: bool

    @property
    def n_instructions(self) -> int:
        """|S|: functions, inputs and R."""
        return PK.n_instructions(self.n_inputs)

    @property
    def op_r(self) -> int:
        return PK.op_r(self.n_inputs)

    @classmethod
    def from_cfg(cls, cfg, n_inputs: int) -> "Settings":
        """The parameters of ``cfg`` (a :class:`PIPEConf`, or a mapping typed and checked here)."""
        c = PIPEConf.typed(cfg)
        return cls(n_inputs=int(n_inputs), population=c.population, p_t=c.p_t, epsilon=c.epsilon, lr=c.lr,
                   c_lr=c.c_lr, p_el=c.p_el, p_m=c.p_m, mr=c.mr, t_r=c.t_r, t_p=c.t_p,
                   fitness_offset=c.fitness_offset, r_low=c.random_constant.low, r_high=c.random_constant.high,
                   max_depth=c.guard.max_depth, max_nodes=c.guard.max_nodes, n_trees=PK.n_trees(c.greediness),
                   fitness_games=c.fitness_games, elitist_replay=c.elitist_replay)


def eval_params(cfg) -> np.ndarray:
    """The protected operators' constants and the action mapping, float64 (N_EP,)
    (``learner.eval.*``, ``action``, ``inv_temp``, ``greediness`` of ``cfg``, a :class:`PIPEConf`
    or a mapping typed and checked here)."""
    return pack(PK.EP, PIPEConf.typed(cfg))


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


def initial_vector(s: Settings) -> np.ndarray:
    """P_T / |T| for every terminal, (1 - P_T) / |F| for every function: float64 (|S|,)."""
    p = np.empty(s.n_instructions)
    p[: PK.N_FUNCTIONS] = (1.0 - s.p_t) / PK.N_FUNCTIONS
    p[PK.N_FUNCTIONS:] = s.p_t / (s.n_inputs + 1)
    return p


def new_node(s: Settings, rng: np.random.Generator) -> Node:
    """A fresh PPT node (initial vector, R uniform in [r_low, r_high))."""
    return Node(initial_vector(s), s.r_low + (s.r_high - s.r_low) * rng.random())


def new_ppt(s: Settings, rng: np.random.Generator) -> list[Node]:
    """One root per tree of a team program (per action, and G with ``greediness``)."""
    return [new_node(s, rng) for _ in range(s.n_trees)]


def child(node: Node, j: int, s: Settings, rng: np.random.Generator) -> Node:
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


def sample_tree(root: Node, s: Settings, rng: np.random.Generator) -> tuple[list[int], list[float]]:
    """One tree drawn depth first from the PPT rooted at ``root`` ([PIPE97] 3.2), with the
    depth/size guard of ``s``. Returns prefix (ops, consts) lists."""
    ops: list[int] = []
    consts: list[float] = []
    op_r = s.op_r
    state = [0, 1]  # nodes placed, open argument slots (including the one being filled)

    def visit(node: Node, depth: int) -> None:
        used, open_slots = state
        room = s.max_nodes - used - open_slots  # the largest arity that still fits
        if depth >= s.max_depth:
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
            value = node.r if node.p[op_r] > s.t_r else s.r_low + (s.r_high - s.r_low) * rng.random()
            consts.append(float(value))
        else:
            consts.append(0.0)

    visit(root, 0)
    return ops, consts


def sample_program(ppt: list[Node], s: Settings, rng: np.random.Generator) -> Program:
    """A team program: one tree from each action's PPT."""
    return make_program([sample_tree(root, s, rng) for root in ppt])


def used_nodes(ppt: list[Node], prog: Program, s: Settings, rng: np.random.Generator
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


def fitness_ratio(fit_b: float, fit_el: float, s: Settings) -> float:
    """(eps + FIT(el)) / (eps + FIT(b)) on the fitness scale of ``s.fitness_offset``."""
    if s.fitness_offset is None:
        fb, fe = fit_b - fit_el, 0.0
    else:
        fb, fe = max(fit_b + s.fitness_offset, 0.0), max(fit_el + s.fitness_offset, 0.0)
    return (s.epsilon + fe) / (s.epsilon + fb)


def target_probability(p_b: float, fit_b: float, fit_el: float, s: Settings) -> float:
    """P_TARGET = P(b) + (1 - P(b)) lr (eps + FIT(el)) / (eps + FIT(b))."""
    return p_b + (1.0 - p_b) * s.lr * fitness_ratio(fit_b, fit_el, s)


def adapt(ppt: list[Node], prog: Program, fit_b: float, fit_el: float, s: Settings,
          rng: np.random.Generator) -> int:
    """Learning from ``prog`` ([PIPE97] 4.1 step 3): raise the probabilities of the
    instructions it used by c_lr lr (1 - P) until P(prog) >= P_TARGET, renormalise, and store
    its random constants. Returns the number of increments made.

    The loop also stops if an increment no longer changes any probability (all of them within
    rounding of 1, with a target that rounding puts out of reach)."""
    used = used_nodes(ppt, prog, s, rng)
    target = target_probability(probability(used), fit_b, fit_el, s)
    q = [float(node.p[op]) for node, op, _ in used]
    step = s.c_lr * s.lr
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


def mutate(ppt: list[Node], prog: Program, s: Settings, rng: np.random.Generator) -> int:
    """Mutation of the nodes ``prog`` used ([PIPE97] 4.1 step 4). Returns entries mutated."""
    used = used_nodes(ppt, prog, s, rng)
    prob = s.p_m / (s.n_instructions * math.sqrt(len(used)))
    hits = 0
    for node, _, _ in used:
        hit = rng.random(s.n_instructions) < prob
        if hit.any():
            node.p[hit] += s.mr * (1.0 - node.p[hit])
            node.p /= node.p.sum()
            hits += int(hit.sum())
    return hits


def prune(node: Node, s: Settings) -> None:
    """[PIPE97] 4.1 step 5: below a node whose largest probability exceeds T_P, drop the
    children its most likely instruction does not use (all of them for a terminal)."""
    top = int(np.argmax(node.p))
    if node.p[top] > s.t_p:
        keep = ARITY[top] if top < PK.N_FUNCTIONS else 0
        del node.children[keep:]
    for c in node.children:
        prune(c, s)


def ppt_size(node: Node) -> int:
    """Nodes of the PPT below and including ``node``."""
    return 1 + sum(ppt_size(c) for c in node.children)


# ---- helpers for tests, benchmarks and logs --------------------------------------------------
def random_tree(rng: np.random.Generator, n_inputs: int, size: int, p_function: float,
                r_low: float, r_high: float) -> tuple[list[int], list[float]]:
    """A random prefix tree of exactly ``size`` nodes (uniform instruction choice; a function
    with probability ``p_function`` while it fits, forced while the tree would close early)."""
    ops: list[int] = []
    consts: list[float] = []
    used, open_slots = 0, 1
    op_r = PK.op_r(n_inputs)
    while open_slots > 0:
        room = size - used - open_slots
        funcs = [f for f in range(PK.N_FUNCTIONS) if ARITY[f] <= room]
        if funcs and (open_slots == 1 or rng.random() < p_function):
            op = funcs[int(rng.integers(len(funcs)))]
            ops.append(op)
            consts.append(0.0)
            used, open_slots = used + 1, open_slots + ARITY[op] - 1
        else:
            op = PK.FIRST_INPUT + int(rng.integers(n_inputs + 1))
            ops.append(op)
            consts.append(r_low + (r_high - r_low) * rng.random() if op == op_r else 0.0)
            used, open_slots = used + 1, open_slots - 1
    return ops, consts


def random_program(rng: np.random.Generator, n_inputs: int, nodes_per_tree: int, p_function: float,
                   r_low: float = 0.0, r_high: float = 1.0) -> Program:
    """A team program of 4 random trees of ``nodes_per_tree`` nodes each."""
    return make_program([random_tree(rng, n_inputs, nodes_per_tree, p_function, r_low, r_high)
                         for _ in range(SK.N_ACTIONS)])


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


# ---- the learner ---------------------------------------------------------------------------
class PIPE(Learner):
    """PIPE with one PPT per action and one shared team program per game (see module doc)."""

    name = "pipe"
    Conf = PIPEConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        self.settings = Settings.from_cfg(self.cfg, SK.obs_dim(match.team_size))
        self.ep = eval_params(self.cfg)
        self.last_pmax = float("nan")
        self.reset()

    # ---- state -------------------------------------------------------------------------------
    def reset(self) -> None:
        s = self.settings
        self.ppt: list[Node] = new_ppt(s, self.rng)
        self.elitist: Optional[Program] = None
        self.best_of_last: Optional[Program] = None  # best of the latest completed generation
        self.generations = 0
        self.elitist_learnings = 0
        self.increments: list[int] = []  # increments of each learning from the population
        self._start_generation()

    def _start_generation(self) -> None:
        s = self.settings
        if s.p_el > 0.0 and self.elitist is not None:
            while self.rng.random() < s.p_el:
                adapt(self.ppt, self.elitist, self.elitist.fitness, self.elitist.fitness, s, self.rng)
                for root in self.ppt:
                    prune(root, s)
                self.elitist_learnings += 1
        replay = [self.elitist] if s.elitist_replay and self.elitist is not None else []
        self.population: list[Program] = replay + [sample_program(self.ppt, s, self.rng)
                                                   for _ in range(s.population - len(replay))]
        self._next = 0

    def _learn_generation(self) -> None:
        s = self.settings
        best = min(self.population, key=lambda p: p.fitness)  # the first on ties
        if self.elitist is None or best.fitness < self.elitist.fitness:
            self.elitist = best
        self.increments.append(adapt(self.ppt, best, best.fitness, self.elitist.fitness, s, self.rng))
        mutate(self.ppt, best, s, self.rng)
        for root in self.ppt:
            prune(root, s)
        self.best_of_last = best
        self.generations += 1

    # ---- games -------------------------------------------------------------------------------
    def play(self, match: Match, opponent: Scripted, U: np.ndarray, prog: Program,
             traj: Optional[np.ndarray] = None) -> tuple[int, int]:
        """One game of ``prog`` in compiled code; (goals for, goals against). ``last_pmax``: the
        mean of the largest action probability over the game's picks."""
        ev = self.evaluator(prog)
        gf, ga = PK.play_game(match.state, match.scratch, match.game(self.side, opponent, U, traj),
                              PK.TeamProgram(prog.ops, prog.consts, prog.starts), ev)
        self.last_pmax = float(ev.pmax[0] / ev.pmax[1]) if ev.pmax[1] > 0 else float("nan")
        return int(gf), int(ga)

    def evaluator(self, prog: Program) -> PK.Evaluator:
        """The evaluation constants and scratch for ``prog`` (a stack as long as its longest tree)."""
        longest = int(np.diff(prog.starts).max(initial=1))
        return PK.Evaluator(self.ep, np.zeros(longest), np.zeros(self.settings.n_trees), np.zeros(2))

    def train_game(self, match, opponent, U):
        prog = self.population[self._next]
        gf, ga = self.play(match, opponent, U, prog)
        prog.scored(gf, ga)
        if prog.games % self.settings.fitness_games == 0:  # its k games of this generation played
            self._next += 1
        self.games_trained += 1
        if self._next == len(self.population):
            self._learn_generation()
            self._start_generation()
        return gf, ga

    def test_program(self) -> Program:
        """The program test games play (see the module docstring)."""
        if self.best_of_last is not None:
            return self.best_of_last
        played = self.population[: self._next]
        if played:
            return min(played, key=lambda p: p.fitness)
        return self.population[0]

    def test_game(self, match, opponent, U, traj=None):
        return self.play(match, opponent, U, self.test_program(), traj)

    def policy_state(self):
        prog = self.test_program()
        return {"ops": prog.ops.copy(), "consts": prog.consts.copy(), "starts": prog.starts.copy()}

    def load_policy_state(self, state):
        """Test games play the saved program from now on."""
        self.best_of_last = Program(np.asarray(state["ops"], np.int64), np.asarray(state["consts"], np.float64),
                                    np.asarray(state["starts"], np.int64))

    def describe(self, prog: Optional[Program] = None) -> list[str]:
        """One readable line per action tree of ``prog`` (default: the test program)."""
        prog = prog or self.test_program()
        return [tree_str(*prog.tree(a), self.settings.n_inputs) for a in range(self.settings.n_trees)]
