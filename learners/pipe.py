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

from dataclasses import dataclass
from typing import Optional

import numpy as np

from learners import _pipe as PK
from learners.base import Learner, LearnerConf
from learners.ppt import Node, Program, Setup, adapt, mutate, new_ppt, probability, prune, sample_program, tree_str
from soccer import _kernels as SK
from soccer.opponents import Scripted
from soccer.schema import MISSING, SettingError, choice, flag, integer, number, optional, pack, section
from soccer.sim import Match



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


def eval_params(cfg) -> np.ndarray:
    """The protected operators' constants and the action mapping, float64 (N_EP,)
    (``learner.eval.*``, ``action``, ``inv_temp``, ``greediness`` of ``cfg``, a :class:`PIPEConf`
    or a mapping typed and checked here)."""
    return pack(PK.EP, PIPEConf.typed(cfg))


# ---- the learner ---------------------------------------------------------------------------
class PIPE(Learner):
    """PIPE with one PPT per action and one shared team program per game (see module doc)."""

    name = "pipe"
    Conf = PIPEConf

    def __init__(self, cfg, match: Match, side: int, rng: np.random.Generator, train_games: int):
        super().__init__(cfg, match, side, rng, train_games)
        self.setup = Setup(self.cfg, SK.obs_dim(match.team_size))
        self.ep = eval_params(self.cfg)
        self.last_pmax = float("nan")
        self.reset()

    # ---- state -------------------------------------------------------------------------------
    def reset(self) -> None:
        s = self.setup
        self.ppt: list[Node] = new_ppt(s, self.rng)
        self.elitist: Optional[Program] = None
        self.best_of_last: Optional[Program] = None  # best of the latest completed generation
        self.generations = 0
        self.elitist_learnings = 0
        self.increments: list[int] = []  # increments of each learning from the population
        self._start_generation()

    def _start_generation(self) -> None:
        s = self.setup
        if s.cfg.p_el > 0.0 and self.elitist is not None:
            while self.rng.random() < s.cfg.p_el:
                adapt(self.ppt, self.elitist, self.elitist.fitness, self.elitist.fitness, s, self.rng)
                for root in self.ppt:
                    prune(root, s)
                self.elitist_learnings += 1
        replay = [self.elitist] if s.cfg.elitist_replay and self.elitist is not None else []
        self.population: list[Program] = replay + [sample_program(self.ppt, s, self.rng)
                                                   for _ in range(s.cfg.population - len(replay))]
        self._next = 0

    def _learn_generation(self) -> None:
        s = self.setup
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
        return PK.Evaluator(self.ep, np.zeros(longest), np.zeros(self.setup.n_trees), np.zeros(2))

    def train_game(self, match, opponent, U):
        prog = self.population[self._next]
        gf, ga = self.play(match, opponent, U, prog)
        prog.scored(gf, ga)
        if prog.games % self.cfg.fitness_games == 0:  # its k games of this generation played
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
        return [tree_str(*prog.tree(a), self.setup.n_inputs) for a in range(self.setup.n_trees)]
