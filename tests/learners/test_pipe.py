"""PIPE (paper sections 3-4; Salustowicz & Schmidhuber 1997): PPT sampling, learning from the
best program, mutation, pruning on hand-built trees; compiled program evaluation against a
plain Python tree walk; the whole compiled game (JIT vs no-JIT); the learner's generation
bookkeeping, determinism, and (slow) learning against Opponent(1.0)."""

import copy
import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from benchmarks.pipe import random_tree
from learners import _pipe as PK
from learners import pipe as P
from learners import ppt as PPT
from orchestration.config import compose, validate
from orchestration.trial import run_trial
from soccer import Match, Opponent
from soccer import _kernels as SK

ROOT = Path(__file__).resolve().parents[2]
D = 16  # 1-player observation size
OP_R = PK.op_r(D)
X = PK.FIRST_INPUT  # opcode of input 0


def cfg(**over):
    c = OmegaConf.structured(P.PIPEConf)  # the schema's defaults
    for k, v in over.items():
        OmegaConf.update(c, k, v)
    return c


def setup(**over) -> PPT.Setup:
    """The algorithm's setup of the schema's defaults with ``over`` (dotted keys), 1 player."""
    return PPT.Setup(P.PIPEConf.typed(cfg(**over)), D)


def vec(entries: dict) -> np.ndarray:
    """A probability vector over the 26 instructions with the given nonzero entries."""
    p = np.zeros(PK.n_instructions(D))
    for k, v in entries.items():
        p[k] = v
    assert math.isclose(p.sum(), 1.0)
    return p


# ---- PPT and sampling -------------------------------------------------------------------------
def test_initial_vector_and_config_defaults():
    s = setup()
    c = s.cfg
    assert (c.population, c.p_t, c.epsilon, c.lr, c.c_lr, c.p_el, c.p_m, c.mr, c.t_r, c.t_p) == \
        (10, 0.8, 1.0, 0.2, 0.1, 0.0, 0.1, 0.2, 0.3, 0.999999)
    p = PPT.initial_vector(s)
    assert p.shape == (PK.N_FUNCTIONS + D + 1,)
    assert math.isclose(p[: PK.N_FUNCTIONS].sum(), 0.2) and math.isclose(p[PK.N_FUNCTIONS:].sum(), 0.8)
    assert np.all(p[PK.N_FUNCTIONS:] == 0.8 / (D + 1))
    with pytest.raises(ValueError, match="learner.p_el"):
        setup(p_el=1.0)
    with pytest.raises(ValueError, match="learner.lr"):
        setup(lr=0.0)


def hand_ppt():
    """Root: + 0.3, sin 0.2, x0 0.25, x1 0.15, R 0.1 (< T_R: fresh constants).
    Child 0: x2 0.6, x3 0.4. Child 1: x4 0.5, R 0.5 (> T_R: its constant R = 0.625)."""
    root = PPT.Node(vec({PK.OP_ADD: 0.3, PK.OP_SIN: 0.2, X: 0.25, X + 1: 0.15, OP_R: 0.1}), 0.5)
    root.children = [PPT.Node(vec({X + 2: 0.6, X + 3: 0.4}), 0.1), PPT.Node(vec({X + 4: 0.5, OP_R: 0.5}), 0.625)]
    return root


def test_sampling_frequencies_match_node_vectors():
    s = setup()
    rng = np.random.default_rng(7)
    root = hand_ppt()
    n = 20000
    counts = {}
    child0, child1 = {}, {}
    fresh = []
    for _ in range(n):
        ops, consts = PPT.sample_tree(root, s, rng)
        counts[ops[0]] = counts.get(ops[0], 0) + 1
        if ops[0] in (PK.OP_ADD, PK.OP_SIN):
            child0[ops[1]] = child0.get(ops[1], 0) + 1
        if ops[0] == PK.OP_ADD:
            child1[ops[2]] = child1.get(ops[2], 0) + 1
            if ops[2] == OP_R:
                assert consts[2] == 0.625  # P(R) = 0.5 > T_R: the node's constant
        if ops[0] == OP_R:
            fresh.append(consts[0])  # P(R) = 0.1 <= T_R: a fresh uniform value
        assert len(ops) == {PK.OP_ADD: 3, PK.OP_SIN: 2}.get(ops[0], 1)

    def check(freq, p, total):
        assert set(freq) == {k for k in range(p.shape[0]) if p[k] > 0}
        for k, c in freq.items():
            sd = math.sqrt(p[k] * (1 - p[k]) / total)
            assert abs(c / total - p[k]) < 4 * sd, (k, c / total, p[k])

    check(counts, root.p, n)
    check(child0, root.children[0].p, sum(child0.values()))
    check(child1, root.children[1].p, sum(child1.values()))
    fresh = np.array(fresh)
    assert len(set(fresh)) == len(fresh) and fresh.min() >= 0.0 and fresh.max() < 1.0
    assert abs(fresh.mean() - 0.5) < 4 * math.sqrt(1 / 12 / len(fresh))
    assert len(root.children) == 2  # no node was grown: none was needed


def test_ppt_grows_on_demand_and_guard_bounds_trees():
    s = setup(**{"p_t": 0.0, "guard.max_depth": 4, "guard.max_nodes": 12})  # functions only, until the guard binds
    rng = np.random.default_rng(3)
    root = PPT.new_node(s, rng)
    assert root.children == []
    for _ in range(200):
        ops, _ = PPT.sample_tree(root, s, rng)
        assert len(ops) <= s.cfg.guard.max_nodes
        # depth of every node in the prefix tree
        depth, stack = 0, []
        for op in ops:
            d = stack.pop() if stack else 0
            depth = max(depth, d)
            if op < PK.N_FUNCTIONS:
                stack.extend([d + 1] * int(PK.ARITY[op]))
        assert depth <= s.cfg.guard.max_depth
    assert PPT.ppt_size(root) > 1 and len(root.children) == PK.MAX_ARITY


# ---- learning from the best program -----------------------------------------------------------
def random_ppt(rng, s, depth=3):
    """A PPT with random vectors, 3 levels deep, for one action."""
    def node(d):
        nd = PPT.Node(rng.dirichlet(np.ones(s.n_instructions)), rng.random())
        if d < depth:
            nd.children = [node(d + 1) for _ in range(PK.MAX_ARITY)]
        return nd
    return node(0)


@pytest.mark.parametrize("fit_b, fit_el, offset", [(3.0, 1.0, None), (-2.0, -2.0, None), (4.0, -5.0, 10.0)])
def test_learning_reaches_target_and_stops_within_one_increment(fit_b, fit_el, offset):
    s = setup(**{"fitness_offset": offset, "guard.max_depth": 3})
    rng = np.random.default_rng(11)
    ppt = [random_ppt(rng, s) for _ in range(SK.N_ACTIONS)]
    prog = PPT.sample_program(ppt, s, rng)
    before = copy.deepcopy(ppt)
    used0 = PPT.used_nodes(before, prog, s, rng)
    p0 = PPT.probability(used0)
    ratio = (s.cfg.epsilon + (0 if offset is None else fit_el + offset)) / \
        (s.cfg.epsilon + (fit_b - fit_el if offset is None else fit_b + offset))
    target = p0 + (1 - p0) * s.cfg.lr * ratio
    assert math.isclose(PPT.target_probability(p0, fit_b, fit_el, s), target)

    k = PPT.adapt(ppt, prog, fit_b, fit_el, s, rng)
    assert k >= 1
    used1 = PPT.used_nodes(ppt, prog, s, rng)
    assert PPT.probability(used1) >= target
    # replay by hand: k - 1 increments stay below the target, k reach it
    q = np.array([nd.p[op] for nd, op, _ in used0])
    step = s.cfg.c_lr * s.cfg.lr
    for _ in range(k - 1):
        q = q + step * (1 - q)
    assert math.prod(q) < target
    q = q + step * (1 - q)
    assert math.prod(q) >= target
    np.testing.assert_allclose([nd.p[op] for nd, op, _ in used1], q, rtol=1e-12)
    for (n0, op, value), (n1, _, _) in zip(used0, used1):
        assert math.isclose(n1.p.sum(), 1.0, rel_tol=1e-12)
        others = np.arange(n0.p.shape[0]) != op  # the others keep their proportions
        np.testing.assert_allclose(n1.p[others], n0.p[others] * (1 - n1.p[op]) / (1 - n0.p[op]), rtol=1e-9)
        if op == OP_R:
            assert n1.r == value  # the constant the best program used is stored
    # nodes the program did not use are untouched
    used_ids = {id(nd) for nd, _, _ in used1}

    def untouched(a, b):
        if id(b) not in used_ids:
            assert np.array_equal(a.p, b.p) and a.r == b.r
        for ca, cb in zip(a.children, b.children):
            untouched(ca, cb)
    for a, b in zip(before, ppt):
        untouched(a, b)


def test_learning_terminates_when_probabilities_are_within_rounding_of_one():
    s = setup(lr=1.0, c_lr=1e-3)  # target 1: reachable only up to rounding
    rng = np.random.default_rng(0)
    almost = np.nextafter(1.0, 0.0)
    ppt = [PPT.Node(vec({X: almost, X + 1: 1.0 - almost}), 0.0) for _ in range(SK.N_ACTIONS)]
    prog = PPT.make_program([([X], [0.0])] * SK.N_ACTIONS)
    assert PPT.adapt(ppt, prog, 0.0, 0.0, s, rng) >= 0
    assert all(math.isclose(n.p.sum(), 1.0) for n in ppt)


# ---- mutation and pruning ----------------------------------------------------------------------
def test_mutation_of_the_used_nodes():
    s = setup()
    rng = np.random.default_rng(5)
    root = hand_ppt()
    prog = PPT.make_program([([PK.OP_ADD, X + 2, OP_R], [0.0, 0.0, 0.625])] + [([X], [0.0])] * 3)
    ppt = [root] + [PPT.Node(vec({X: 1.0}), 0.0) for _ in range(3)]
    assert prog.size == 6
    # probability 0: nothing changes
    before = copy.deepcopy(ppt)
    assert PPT.mutate(ppt, prog, setup(p_m=0.0), rng) == 0
    assert all(np.array_equal(a.p, b.p) for a, b in zip(before, ppt))
    # P_M / (|S| sqrt|b|) >= 1: every entry of every used node mutates, then renormalises
    # (past p_m's range [0, 1]: the formula's saturation, set on the checked object directly)
    big = dataclasses.replace(s, cfg=dataclasses.replace(s.cfg, p_m=s.n_instructions * math.sqrt(prog.size)))
    PPT.mutate(ppt, prog, big, rng)
    for old, new in [(before[0], root), (before[0].children[0], root.children[0]),
                     (before[0].children[1], root.children[1])] + list(zip(before[1:], ppt[1:])):
        expect = old.p + s.cfg.mr * (1 - old.p)
        np.testing.assert_allclose(new.p, expect / expect.sum(), rtol=1e-12)
    # the default probability: each entry mutates with P_M / (|S| sqrt|b|) (statistically)
    prob = s.cfg.p_m / (s.n_instructions * math.sqrt(prog.size))
    total = trials = 0
    for _ in range(4000):
        total += PPT.mutate(copy.deepcopy(ppt), prog, s, rng)
        trials += prog.size * s.n_instructions
    assert abs(total / trials - prob) < 4 * math.sqrt(prob / trials)


def test_pruning_drops_unneeded_subtrees():
    s = setup()
    t_p = s.cfg.t_p
    hi = t_p + (1 - t_p) / 2  # just above T_P
    rest = (1 - hi)

    def leafy(p):
        n = PPT.Node(p, 0.0)
        n.children = [PPT.Node(vec({X: 1.0}), 0.0) for _ in range(3)]
        return n

    root = leafy(vec({PK.OP_ADD: hi, X: rest}))              # dominant binary: keep 2 children
    root.children[0] = leafy(vec({X + 1: hi, PK.OP_ADD: rest}))  # dominant terminal: drop all
    root.children[1] = leafy(vec({PK.OP_IFLTZ: 0.5, X: 0.5}))     # below T_P: untouched
    root.children[1].children[2] = leafy(vec({PK.OP_SIN: hi, X: rest}))  # dominant unary: keep 1
    PPT.prune(root, s)
    assert len(root.children) == 2
    assert root.children[0].children == []
    assert len(root.children[1].children) == 3
    assert len(root.children[1].children[2].children) == 1
    exact = leafy(vec({X + 1: t_p, PK.OP_ADD: 1 - t_p}))  # not *above* T_P: untouched
    PPT.prune(exact, s)
    assert len(exact.children) == 3


# ---- compiled evaluation ----------------------------------------------------------------------
def reference_eval(ops, consts, x, c):
    """A plain recursive Python evaluation of one prefix tree (the protected semantics of the
    module docstring of learners/_pipe.py, written independently)."""
    e = c.eval
    pos = [0]

    def clamp(v):
        return max(-e.value_bound, min(e.value_bound, v))

    def rec():
        i = pos[0]
        pos[0] += 1
        op = int(ops[i])
        if op == PK.op_r(len(x)):
            return float(consts[i])
        if op >= PK.FIRST_INPUT:
            return float(x[op - PK.FIRST_INPUT])
        args = [rec() for _ in range(int(PK.ARITY[op]))]
        a = args[0]
        if op == PK.OP_ADD:
            return clamp(a + args[1])
        if op == PK.OP_SUB:
            return clamp(a - args[1])
        if op == PK.OP_MUL:
            return clamp(a * args[1])
        if op == PK.OP_DIV:
            return 1.0 if abs(args[1]) < e.div_eps else clamp(a / args[1])
        if op == PK.OP_SIN:
            return math.sin(a)
        if op == PK.OP_COS:
            return math.cos(a)
        if op == PK.OP_EXP:
            return clamp(math.exp(min(a, e.exp_clip)))
        if op == PK.OP_LOG:
            return 0.0 if abs(a) < e.log_eps else math.log(abs(a))
        return args[1] if a < 0 else args[2]

    v = rec()
    assert pos[0] == len(ops)
    return v


EDGE = [0.0, -0.0, 1e-300, -1e-300, 1e-7, -1e-7, 1e-5, 1.0, -1.0, 20.0, 21.0, 700.0, 710.0, -750.0,
        1e6, -1e6, 1e12, 1e200, -1e200, math.pi, 2 * math.pi]


def test_compiled_evaluation_equals_python_tree_walk():
    c = cfg()
    ep = PK.named(P.eval_params(c))
    rng = np.random.default_rng(2)
    stack = np.zeros(256)
    n_checked = 0
    for trial in range(300):
        size = int(rng.integers(1, 80))
        ops, consts = random_tree(rng, D, size, p_function=0.6, r_low=-2.0, r_high=2.0)
        ops = np.asarray(ops, np.int64)
        consts = np.asarray(consts)
        for _ in range(5):
            if trial % 2:
                x = rng.choice(EDGE, D) * rng.choice([1.0, -1.0], D)
            else:
                x = rng.random(D) * rng.choice([1.0, 2 * math.pi], D)
            got = PK.eval_tree(ops, consts, 0, len(ops), x, stack, ep)
            want = reference_eval(ops, consts, x, c)
            assert math.isfinite(got)
            assert got == want or (got == 0.0 and want == 0.0), (PPT.tree_str(ops, consts, D), x, got, want)
            n_checked += 1
    assert n_checked == 1500


def test_protected_operators_on_edge_values():
    ep = PK.named(P.eval_params(cfg()))
    c = cfg().eval
    big = c.value_bound
    cases = [
        ((PK.OP_DIV, 3.0, 0.0), 1.0), ((PK.OP_DIV, 3.0, 1e-9), 1.0), ((PK.OP_DIV, 3.0, 2.0), 1.5),
        ((PK.OP_DIV, 1e11, 1e-5), big), ((PK.OP_DIV, -1e11, 1e-5), -big),
        ((PK.OP_LOG, 0.0, 0.0), 0.0), ((PK.OP_LOG, -math.e, 0.0), 1.0), ((PK.OP_LOG, 1e-300, 0.0), 0.0),
        ((PK.OP_EXP, 1e6, 0.0), math.exp(c.exp_clip)), ((PK.OP_EXP, -1e6, 0.0), 0.0),
        ((PK.OP_MUL, 1e10, 1e10), big), ((PK.OP_MUL, -big, big), -big), ((PK.OP_ADD, big, big), big),
        ((PK.OP_SUB, -big, big), -big), ((PK.OP_SIN, big, 0.0), math.sin(big)),
    ]
    for (op, a, b), want in cases:
        assert PK.apply_op(op, a, b, 0.0, ep) == want, (op, a, b)
    assert PK.apply_op(PK.OP_IFLTZ, -1e-300, 1.0, 2.0, ep) == 1.0
    assert PK.apply_op(PK.OP_IFLTZ, 0.0, 1.0, 2.0, ep) == 2.0
    assert PK.apply_op(PK.OP_IFLTZ, -0.0, 1.0, 2.0, ep) == 2.0
    # a deep product chain that would overflow without the bound
    ops, consts = [], []
    for _ in range(40):
        ops += [PK.OP_MUL, PK.OP_EXP, OP_R]
        consts += [0.0, 0.0, 1e3]
    ops += [PK.OP_EXP, OP_R]
    consts += [0.0, 1e3]
    v = PK.eval_tree(np.array(ops, np.int64), np.array(consts), 0, len(ops), np.zeros(D), np.zeros(len(ops)), ep)
    assert v == big


def test_softmax_pick_matches_softmax():
    o = np.array([0.0, 1.0, -1.0, 2.0])
    us = (np.arange(100000) + 0.5) / 100000
    for beta in (1.0, 3.0, 0.0):
        w = np.exp(beta * (o - o.max()))
        p = w / w.sum()
        picks = np.array([PK.softmax_pick(o, 4, beta, u)[0] for u in us])
        np.testing.assert_allclose(np.bincount(picks, minlength=4) / len(us), p, atol=2e-5)
        assert PK.softmax_pick(o, 4, beta, 0.5)[1] == pytest.approx(p.max(), rel=1e-12)
    huge = np.array([1e12, -1e12, 1e12, 0.0])
    assert {PK.softmax_pick(huge, 4, 1.0, u)[0] for u in (0.0, 0.3, 0.7, 0.999999)} == {0, 2}


def test_action_mappings_on_a_hand_computed_case():
    """Outputs (0.5, 1.0, 0.0, 1.0): the softmax at beta picks by inverse CDF over
    exp(beta (o - 1)) = (e^-b/2, 1, e^-b, 1); argmax takes action 1 (the first of the ties);
    with greediness the fifth output G = -2 makes beta = inv_temp * 2."""
    o = np.array([0.5, 1.0, 0.0, 1.0, -2.0])

    def ep(**over):
        return PK.named(P.eval_params(cfg(**over)))

    # beta = 1: weights (e^-0.5, 1, e^-1, 1), total 2.974...; u = 0.2 -> cum 0.6065 > 0.595: action 0
    total = math.exp(-0.5) + 2 + math.exp(-1)
    acc = np.zeros(2)
    assert PK.pick_action(o, 0.2, ep(), acc) == 0 and acc[1] == 1
    assert acc[0] == pytest.approx(1 / total)
    assert PK.pick_action(o, math.exp(-0.5) / total + 1e-9, ep(), acc) == 1
    # beta = 4: weights (e^-2, 1, e^-4, 1); u = 0.2 -> 0.2 * 2.1536 = 0.431 > e^-2 = 0.135: action 1
    assert PK.pick_action(o, 0.2, ep(inv_temp=4.0), np.zeros(2)) == 1
    assert PK.pick_action(o, 0.999, ep(inv_temp=4.0), np.zeros(2)) == 3
    # argmax: no draw; its largest probability is 1
    acc = np.zeros(2)
    assert [PK.pick_action(o, u, ep(action="argmax"), acc) for u in (0.0, 0.5, 0.99)] == [1, 1, 1]
    assert tuple(acc) == (3.0, 3.0)
    # greediness with inv_temp 2: beta = 2 * |-2| = 4, the same picks as inv_temp 4 without it
    g = ep(greediness=True, inv_temp=2.0)
    for u in (0.01, 0.06, 0.2, 0.6, 0.999):
        assert PK.pick_action(o, u, g, np.zeros(2)) == PK.pick_action(o[:4], u, ep(inv_temp=4.0), np.zeros(2))
    # G = 0: beta 0, uniform over the 4 actions
    o0 = o.copy()
    o0[4] = 0.0
    assert [PK.pick_action(o0, u, g, np.zeros(2)) for u in (0.1, 0.3, 0.6, 0.9)] == [0, 1, 2, 3]


# ---- whole games -----------------------------------------------------------------------------
def short_game(team_size, t_end, seed, nodes, over=None):
    """Score, final state and summed largest action probabilities of one short compiled PIPE
    game of a fixed random program (``over``: learner settings, e.g. the action mapping)."""
    import hashlib

    m = Match(team_size, {"t_end": t_end})
    c = cfg(**(over or {}))
    rng = np.random.default_rng(seed)
    trees = PK.n_trees(bool(c.greediness))
    prog = PPT.make_program([random_tree(rng, SK.obs_dim(team_size), nodes, 0.5, 0.0, 1.0) for _ in range(trees)])
    U = m.uniforms(rng)
    stack = np.zeros(int(np.diff(prog.starts).max()))
    pmax = np.zeros(2)
    gf, ga = PK.play_game(m.state, m.scratch, m.game(0, Opponent(0.5), U), PK.TeamProgram(prog.ops, prog.consts, prog.starts),
                          PK.Evaluator(P.eval_params(c), stack, np.zeros(trees), pmax))
    state = np.concatenate([m.pos.ravel(), m.ori, m.ball, m.ist.astype(float)])
    return {"score": [int(gf), int(ga)], "t": int(m.ist[SK.I_T]),
            "state": hashlib.sha256(state.tobytes()).hexdigest(), "pmax": pmax.tolist()}


@pytest.mark.parametrize("over", [{}, {"action": "argmax"}, {"greediness": True, "inv_temp": 10.0}])
def test_jit_and_no_jit_games_are_equal(over):
    args = dict(team_size=3, t_end=400, seed=4, nodes=15, over=over)
    jit = short_game(**args)
    code = ("import json, sys; sys.path.insert(0, {root!r});"
            "import numba; assert numba.config.DISABLE_JIT;"
            "from tests.learners.test_pipe import short_game; print(json.dumps(short_game(**{args})))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code.format(root=str(ROOT), args=args)],
                         env=env, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
    nojit = json.loads(out.stdout.strip().splitlines()[-1])
    assert nojit == jit
    assert jit["t"] == args["t_end"]


def make_learner(team_size=1, seed=0, **over):
    m = Match(team_size)
    return P.PIPE(cfg(**over), m, 0, np.random.default_rng(seed), 1000), m


def test_generations_and_test_program():
    L, m = make_learner()
    opp = Opponent(1.0)
    rng = np.random.default_rng(1)
    first = L.population[0]
    assert L.test_program() is first  # before any game: the generation's first program
    scores = []
    for g in range(L.cfg.population):
        if g:
            played = L.population[:g]
            assert L.test_program() is min(played, key=lambda p: p.fitness)
        scores.append(L.train_game(m, opp, m.uniforms(rng)))
    assert L.generations == 1 and L._next == 0 and L.games_trained == 10
    gen0 = [ga - gf for gf, ga in scores]
    best = L.test_program()
    assert best is L.best_of_last and best.fitness == min(gen0) and best is L.elitist
    assert best.fitness == gen0[int(np.argmin(gen0))]
    # a test game plays that program, and changes nothing
    state = copy.deepcopy(L.ppt)
    rng_state = L.rng.bit_generator.state
    L.test_game(m, opp, m.uniforms(rng))
    assert L.rng.bit_generator.state == rng_state
    assert all(np.array_equal(a.p, b.p) for a, b in zip(state, L.ppt))
    assert set(L.policy_state()) == {"ops", "consts", "starts"}


def test_training_is_deterministic_and_tests_do_not_change_it():
    def run(interleave_tests):
        L, m = make_learner(team_size=3, seed=9)
        opp = Opponent(0.5)
        train = np.random.default_rng(2)
        test = np.random.default_rng(3)
        out = []
        for g in range(12):
            out.append(L.train_game(m, opp, m.uniforms(train)))
            if interleave_tests:
                L.test_game(m, opp, m.uniforms(test))
        probs = [r.p.copy() for r in L.ppt]
        return out, probs, [L.describe(p) for p in L.population]

    a, b, c = run(False), run(False), run(True)
    assert a[0] == b[0] == c[0]
    assert all(np.array_equal(x, y) for x, y in zip(a[1], c[1]))
    assert a[2] == c[2]


def test_elitist_learning_runs_without_games():
    L, m = make_learner(seed=4, p_el=0.5)
    opp = Opponent(1.0)
    rng = np.random.default_rng(0)
    for _ in range(40):
        L.train_game(m, opp, m.uniforms(rng))
    assert L.generations == 4 and L.games_trained == 40
    assert L.elitist_learnings > 0


def test_fitness_over_several_games_is_their_mean():
    """fitness_games = 3: each program plays 3 consecutive training games, its fitness the mean
    of their goal differences; a generation of 10 programs costs 30 games."""
    L, m = make_learner(seed=2, fitness_games=3, population=4)
    opp = Opponent(1.0)
    rng = np.random.default_rng(5)
    gen = list(L.population)
    scores = [L.train_game(m, opp, m.uniforms(rng)) for _ in range(12)]
    assert L.generations == 1 and L.games_trained == 12
    for i, prog in enumerate(gen):
        diffs = [ga - gf for gf, ga in scores[3 * i:3 * i + 3]]
        assert prog.games == 3 and prog.fitness == sum(diffs) / 3
    assert L.best_of_last is min(gen, key=lambda q: q.fitness)


def test_elitist_replay_plays_the_elitist_again():
    """elitist_replay: from the second generation on, the first slot is the elitist itself; its
    fitness becomes the mean of all its games, and a program that beats that mean replaces it."""
    L, m = make_learner(seed=3, elitist_replay=True, population=3)
    opp = Opponent(1.0)
    rng = np.random.default_rng(6)
    first = [L.train_game(m, opp, m.uniforms(rng)) for _ in range(3)]
    el = L.elitist
    f1 = min(ga - gf for gf, ga in first)
    assert el.fitness == f1 and L.population[0] is el and len(L.population) == 3
    gf, ga = L.train_game(m, opp, m.uniforms(rng))
    assert el.games == 2 and el.fitness == (f1 + (ga - gf)) / 2
    gen2 = list(L.population)
    for _ in range(2):
        L.train_game(m, opp, m.uniforms(rng))
    best = min(gen2, key=lambda q: q.fitness)
    assert L.generations == 2 and L.best_of_last is best
    assert L.elitist is (best if best.fitness < el.fitness else el)
    assert L.population[0] is L.elitist


def test_greediness_adds_a_fifth_tree():
    L, m = make_learner(seed=1, greediness=True)
    assert len(L.ppt) == 5 and all(p.starts.shape == (6,) for p in L.population)
    assert len(L.describe()) == 5
    opp = Opponent(1.0)
    rng = np.random.default_rng(0)
    for _ in range(10):
        L.train_game(m, opp, m.uniforms(rng))
    assert L.generations == 1 and 0.25 <= L.last_pmax <= 1.0


def test_trial_runs_with_pipe():
    c = compose(["learner=pipe", "protocol=smoke", "team.size=3"])
    r = run_trial(validate(c), 0)
    assert [p["games"] for p in r["phases"]] == [10, 20]
    assert len(r["train"]["goals_for"]) == 20


# ---- learning --------------------------------------------------------------------------------
TEST_GAMES = 20


def phase(L, m, opp, rng):
    gd = 0
    for _ in range(TEST_GAMES):
        f, a = L.test_game(m, opp, m.uniforms(rng))
        gd += f - a
    return gd


@pytest.mark.slow
def test_learns_against_random_opponent():
    """Opponent(1.0), one player: within 300 games (30 generations), some test phase (every 50
    games) of the best program of the latest generation beats, in goal difference over 20 test
    games, the test phase of the first generation's best program, for >= 4 of 5 seeds."""
    wins = []
    for seed in range(5):
        L, m = make_learner(team_size=1, seed=100 + seed)
        opp = Opponent(1.0)
        train = np.random.default_rng(200 + seed)
        test = np.random.default_rng(300 + seed)
        first = later = None
        later = []
        for g in range(1, 301):
            L.train_game(m, opp, m.uniforms(train))
            if g == L.cfg.population:
                first = phase(L, m, opp, test)
            if g % 50 == 0:
                later.append(phase(L, m, opp, test))
        wins.append(max(later) > first)
        print(f"seed {seed}: first generation {first:+d}, later phases {later}")
    assert sum(wins) >= 4, wins


PIPE_READINGS = sorted(p.stem for p in (ROOT / "conf" / "reading").glob("pipe_*.yaml"))


@pytest.mark.parametrize("reading", PIPE_READINGS)
def test_each_pipe_reading_composes_and_runs_deterministically(reading):
    """Every PIPE reading (conf/reading/pipe_*.yaml) composes, validates, changes at least one
    PIPE setting, and runs a smoke trial that its seed decides bit for bit."""
    c = compose(["learner=pipe", f"reading={reading}", "protocol=smoke"])
    validate(c)
    assert c.reading == reading
    default = compose(["learner=pipe", "protocol=smoke"])
    assert OmegaConf.to_container(c.learner) != OmegaConf.to_container(default.learner)
    a, b = run_trial(validate(c), 1), run_trial(validate(c), 1)
    assert (a["phases"], a["train"]) == (b["phases"], b["train"])


def test_pipe_readings_are_refused_with_another_learner():
    with pytest.raises(ValueError, match="learner.inv_temp"):
        validate(compose(["learner=cmac_model", "reading=pipe_beta3"]))
