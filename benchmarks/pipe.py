"""Speed of PIPE games (learner in :mod:`learners.pipe`).

Figures (``L`` is ``1v1`` or ``3v3``; the PIPE team plays west against ``Opponent(0.5)``):

* ``learner.pipe.L.s_per_game`` (best of several repeats, after a warm-up game so compile time
  is excluded) and ``..._median``: one whole compiled game (``PIPE.play``) of a fixed team
  program of 4 random trees of ``NODES_PER_TREE`` nodes each (``learner.pipe.L.program_nodes``
  in all), the per-game uniform draw included, as in :mod:`benchmarks.sim`.
* ``learner.pipe.L.ref_ms_per_game_sensing``: the reference measured here in the same run,
  interleaved with the PIPE games: a scripted ``Opponent(0.5)`` vs ``Opponent(0.5)`` game with
  every player's observation computed every step (what ``sim.L.ms_per_game_sensing`` measures).
* ``learner.pipe.L.game_over_sensing``: the ratio of the two (target: <= 2).
* ``learner.pipe.L.small_program_over_sensing``: the same ratio for a team program of about
  50 nodes in all (4 trees of ``SMALL_NODES_PER_TREE``), the other reading of "~50 nodes".
* ``learner.pipe.L.s_per_train_game``: a whole generation of ``PIPE.train_game`` (programs
  sampled from the learner's PPT, learning at the generation's end) divided by its games.
"""

from __future__ import annotations

from benchmarks.measure import best_and_median, timed
from benchmarks.registry import at_most, benchmark

PR = 0.5
SEED = 2024
NODES_PER_TREE = 50  # 4 trees: a 200-node team program (the conservative reading)
SMALL_NODES_PER_TREE = 13  # 4 trees: a ~50-node team program
P_FUNCTION = 0.5  # shape of the random trees (random_tree's p_function)
TRAIN_GENERATIONS = 2

FULL = dict(t_end=None, repeats=7, train_generations=TRAIN_GENERATIONS)
QUICK = dict(t_end=200, repeats=1, train_generations=1)


def random_tree(rng: np.random.Generator, n_inputs: int, size: int, p_function: float,
                r_low: float, r_high: float) -> tuple[list[int], list[float]]:
    """A random prefix tree of exactly ``size`` nodes (uniform instruction choice; a function
    with probability ``p_function`` while it fits, forced while the tree would close early): the
    programs these benchmarks time (and tests/learners/test_pipe.py evaluates)."""
    from learners import _pipe as PK
    from learners.ppt import ARITY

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
                   r_low: float = 0.0, r_high: float = 1.0):
    """A team program (:class:`learners.ppt.Program`) of 4 random trees of ``nodes_per_tree``
    nodes each."""
    from learners.ppt import make_program
    from soccer import _kernels as SK

    return make_program([random_tree(rng, n_inputs, nodes_per_tree, p_function, r_low, r_high)
                         for _ in range(SK.N_ACTIONS)])


def _speed(team_size: int, quick: bool) -> dict[str, float]:
    import numpy as np

    from learners import pipe as P
    from soccer import Match, Opponent
    from soccer import _kernels as SK

    cfg = QUICK if quick else FULL
    label = f"learner.pipe.{team_size}v{team_size}"
    match = Match(team_size, {"t_end": cfg["t_end"]} if cfg["t_end"] else None)
    rng = np.random.default_rng(SEED)
    d = SK.obs_dim(team_size)
    big = random_program(rng, d, NODES_PER_TREE, P_FUNCTION)
    small = random_program(rng, d, SMALL_NODES_PER_TREE, P_FUNCTION)
    learner = P.PIPE(P.PIPEConf(), match, 0, np.random.default_rng(SEED + 1), 1000)
    opp = Opponent(PR)

    def pipe_game(prog):
        learner.play(match, opp, match.uniforms(rng), prog)

    def sensing_game():
        match.play_scripted(opp, opp, rng, sense=True)

    pipe_game(big)  # warm-up: compiles or loads the cache
    sensing_game()
    big_s, small_s, sens_s = [], [], []
    for _ in range(cfg["repeats"]):  # interleaved, so slow drift hits all alike
        big_s.append(timed(lambda: pipe_game(big)))
        small_s.append(timed(lambda: pipe_game(small)))
        sens_s.append(timed(sensing_game))
    n_train = cfg["train_generations"] * learner.cfg.population
    train_s = timed(lambda: [learner.train_game(match, opp, match.uniforms(rng)) for _ in range(n_train)])
    big_best, big_median = best_and_median(big_s)
    sens_best, _ = best_and_median(sens_s)
    return {
        f"{label}.program_nodes": big.size,
        f"{label}.s_per_game": big_best,
        f"{label}.s_per_game_median": big_median,
        f"{label}.ref_ms_per_game_sensing": 1e3 * sens_best,
        f"{label}.game_over_sensing": big_best / sens_best,
        f"{label}.small_program_nodes": small.size,
        f"{label}.small_program_over_sensing": min(small_s) / sens_best,
        f"{label}.s_per_train_game": train_s / n_train,
    }


@benchmark("learner", name="pipe.1v1", targets={"learner.pipe.1v1.game_over_sensing": at_most(2.0)})
def pipe_1v1(*, quick: bool = False) -> dict[str, float]:
    """PIPE 1v1 games: a 200-node team program, relative to a sensing test game."""
    return _speed(1, quick)


@benchmark("learner", name="pipe.3v3", targets={"learner.pipe.3v3.game_over_sensing": at_most(2.0)})
def pipe_3v3(*, quick: bool = False) -> dict[str, float]:
    """PIPE 3v3 games: a 200-node team program, relative to a sensing test game."""
    return _speed(3, quick)
