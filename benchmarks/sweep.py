"""Speed of the CMAC model's prioritized sweep alone, on a recorded realistic workload (paper
appendices "Our Prioritized Sweeping" and "Non-Pessimistic Value Functions"; kernels in
:mod:`learners._sweep`, world model in :mod:`learners._world_model`).

The workload, recorded when the benchmark starts (a few seconds): a 3-player CMAC-model team
with the paper's settings (``conf/learner/cmac_model.yaml``: U_max = 1000, non-pessimistic
values) plays ``warmup_games`` training games against ``Opponent(1.0)`` (seeded, restarts off);
its world model is then copied (the *snapshot*) and one more training game is played step by
step from Python (the steps of :func:`learners._cmac_loop.play_game`), recording every learning
player's transition (cells before and after, action, reward, terminal) as it is learned. The
replay (:func:`learners._sweep.learn_stream`) learns that stream again, in one compiled call, on
a fresh copy of the snapshot sized for the whole game: the world-model updates and one sweep per
transition, what a training game spends most of its time on, without the simulator.

Checks (a failed one fails the benchmark): every replay ends with Q, V and Delta equal bit for
bit to the recorded game's (which grew its rows on the way: growing changes no bit), and to a
hash stored in :data:`EXPECTED` for the trials' behaviour version and this machine's
architecture (the workload depends on the simulator and the learner, which bump
``orchestration.identity.BEHAVIOUR`` when their results change). So a kernel change is timed,
and shown to keep every bit, in seconds. Without a stored hash (another architecture, a new
behaviour version) ``...hash_checked`` is 0 and the hash is printed to be stored.

Figures (``sweep.cmac_model.3v3``):

* ``.s_per_game``: seconds to replay the game's stream (best of ``repeats``), ``..._median``;
* ``.transitions``: the stream's length (learning players x steps), ``.goals_in_game`` its
  goals, ``.updates_per_game`` the sweeps' predecessor updates, ``.ns_per_update`` nanoseconds
  per update of the best replay;
* ``.record_s``: seconds to record the workload (the warm-up games included);
* ``.hash_checked``: 1 if the final arrays matched the stored hash, 0 if none is stored.

Side by side with a C reference of the sweep (:mod:`benchmarks._c_reference`: a measuring stick
outside the project, at ``$PSLIMIT`` or ``../shared/pslimit``, built at run time in a temporary
folder; without it, or without a C compiler, a one-line notice and none of these figures): the
stream replayed ``repeats`` more times through the project's kernel and through the reference's
``base`` (the project's operations in the project's order and layout) and its best exact variant
for this machine (AVX-512VL or AVX2), each from the snapshot, the runners taking turns every
:data:`CHUNK` transitions in an order that rotates with the chunk and the repeat, each turn timed
in thread CPU time. Every runner's end model must equal the project's bit for bit in every array
the reference carries (a difference fails the benchmark).

* ``.vs_c_best``, ``.vs_c_base``: the project's time over the reference's (median over the
  repeats of each repeat's ratio): the figure to drive down;
* ``.s_per_game_interleaved``, ``.s_per_game_c_best``, ``.s_per_game_c_base``: each runner's
  median seconds of those repeats;
* ``.c_best_avx512``: 1 if the best variant is the AVX-512VL one, 0 if the AVX2 one.

``--quick``: the same code path on 500-step games after one warm-up game; its figures mean nothing.
"""

from __future__ import annotations

import hashlib
import platform
import statistics
import sys
import time

from benchmarks.measure import best_and_median
from benchmarks.registry import at_most, benchmark

PR = 1.0
TEAM_SIZE = 3
LABEL = "sweep.cmac_model.3v3"

#: the workloads (seeds whose recorded game has goals and whose snapshot has nonzero Q-values, so
#: that the bit-for-bit check sees real values: a short early game of this team rarely scores)
FULL = dict(t_end=None, warmup_games=3, repeats=5, seed=31)
QUICK = dict(t_end=500, warmup_games=1, repeats=2, seed=1)

#: stream rows each runner replays in its turn, side by side with the C reference
CHUNK = 500

#: (behaviour version, architecture, "full" | "quick") -> the replay's final Q, V, Delta hash
EXPECTED = {
    (1, "x86_64", "full"): "6d47ac2fc2ca2ac2",
    (1, "x86_64", "quick"): "9f7dedc460507318",
}


def _copy(model):
    """A deep copy of a world model (``lp`` included)."""
    return type(model)(*(a.copy() for a in model))


def _sized(model, S, P):
    """A copy of ``model`` with successor rows of S and predecessor lists of P entries (at least
    its own), every list and its order kept (:func:`learners._world_model.resized`)."""
    from learners import _world_model as WM

    return WM.resized(_copy(model), S, P)


def final_hash(model) -> str:
    """16 hex digits of a hash of the model's Q, V and Delta (float64, bit for bit)."""
    h = hashlib.sha256()
    for name in ("Q", "V", "Delta"):
        arr = getattr(model, name)
        h.update(f"{name}{arr.dtype.str}{arr.shape}".encode())
        h.update(arr.tobytes())
    return h.hexdigest()[:16]


def record(t_end: int | None, warmup_games: int, seed: int) -> dict:
    """The workload (module docstring): ``snapshot`` (the world model after the warm-up games),
    ``stream`` (cells_t, actions, rewards, cells_next, terminal: int64 (T, z), int64 (T,),
    float64 (T,), int64 (T, z), bool (T,)), ``final`` (the model after the recorded game) and
    ``updates`` (the recorded game's predecessor updates). ``t_end``: the games' steps (None: the
    simulator's); ``seed``: the learner's generator is seeded with it, the games' with seed + 1."""
    import numpy as np

    from learners.cmac_model import CMACModel
    from orchestration.config import compose
    from soccer import Match, Opponent

    lcfg = compose([f"team.size={TEAM_SIZE}", "learner=cmac_model"]).learner
    match = Match(TEAM_SIZE, {"t_end": t_end} if t_end else None)
    learner = CMACModel(lcfg, match, 0, np.random.default_rng(seed), 200)
    learner.restart_enabled = False  # a restart would empty the model
    opp = Opponent(PR)
    rng = np.random.default_rng(seed + 1)
    for _ in range(warmup_games):
        learner.train_game(match, opp, match.uniforms(rng))
    snapshot = _copy(learner.model)

    # one training game, step by step, recording
    rows, updates = record_game(learner, match, match.game(0, opp, match.uniforms(rng)))
    model = learner.model
    stream = (np.array([x[0] for x in rows], np.int64), np.array([x[1] for x in rows], np.int64),
              np.array([x[2] for x in rows], np.float64), np.array([x[3] for x in rows], np.int64),
              np.array([x[4] for x in rows], np.bool_))
    return {"snapshot": snapshot, "stream": stream, "final": model, "updates": updates}


def record_game(learner, match, game) -> tuple[list, int]:
    """One training game of a CMAC model ``learner`` stepped from Python (the steps of
    ``learners._cmac_loop.play_game`` with learning), each transition learned by
    ``learners._sweep.learn_transition`` as the compiled loop does. Returns the transitions in
    order, (cells int64 (z,), action, reward, next cells int64 (z,), terminal) per learning player
    and step, and the predecessor updates made; ``learner.model`` ends as the loop leaves it
    (grown as needed)."""
    from learners import _cmac_loop as CL
    from learners import _sweep as SW
    from learners import _world_model as WM
    from soccer import _kernels as SK

    model, work, layout, ts = learner.model, learner.work, learner.filter_table, learner.team_size
    m, s = match.state, match.scratch
    p = WM.LP.values(model.lp)
    rule = (p.p_max, p.ties != 0.0, p.combine != 0.0)
    bootstrap_goals, last_rule = p.goal != 0.0, int(p.last_step)
    cells, cells_next = work.cells, work.cells_next
    CL.begin_team_game(m, s, game, layout, cells)
    steps = int(SK.game_length(m))
    first = game.side * ts
    rows, updates = [], 0
    for t in range(steps):
        if not WM.fits(model, ts):
            model = learner.model = WM.grown(model, ts)
        r = CL.team_step(m, s, game, t, layout, model.Q, model.n_ia, rule, cells, cells_next, work.qv)
        last = t == steps - 1
        if not (last and last_rule == CL.LastStep.drop):
            terminal = bool((r != 0.0 and not bootstrap_goals) or (last and last_rule == CL.LastStep.terminal))
            for p in range(ts):
                a = int(s.actions[first + p])
                rows.append((cells[p].copy(), a, float(r), cells_next[p].copy(), terminal))
                updates += SW.learn_transition(cells[p], a, r, cells_next[p], terminal, model)
        cells, cells_next = cells_next, cells
    learner.model = model
    return rows, updates


def replay(workload: dict):
    """The recorded stream learned on a fresh copy of the snapshot, sized for the whole game:
    (seconds, predecessor updates, the model after it)."""
    from learners import _sweep as SW

    final = workload["final"]
    model = _sized(workload["snapshot"], final.succ.shape[2], final.pred.shape[2])
    t0 = time.perf_counter()
    n = SW.learn_stream(*workload["stream"], model)
    return time.perf_counter() - t0, int(n), model


def check_replay(workload: dict, n: int, model) -> None:
    """Raise unless a replay of the workload's stream made the recorded game's ``n`` predecessor
    updates and ended on its Q, V and Delta, bit for bit."""
    import numpy as np

    if n != workload["updates"]:
        raise RuntimeError(f"the replay made {n} updates, the recorded game {workload['updates']}")
    for name in ("Q", "V", "Delta"):
        if not np.array_equal(getattr(model, name), getattr(workload["final"], name)):
            raise RuntimeError(f"the replay's final {name} differs from the recorded game's")


def measure(t_end: int | None, warmup_games: int, repeats: int, seed: int, size: str) -> dict[str, float]:
    """Record the workload, replay it ``repeats`` times (each checked bit for bit against the
    recorded game and against :data:`EXPECTED` under ``size``); the figures of the module
    docstring."""
    import numpy as np

    from orchestration.identity import BEHAVIOUR

    t0 = time.perf_counter()
    workload = record(t_end, warmup_games, seed)
    record_s = time.perf_counter() - t0
    if not (workload["snapshot"].Q.any() and workload["stream"][2].any()):
        raise RuntimeError("the workload has no goal in the recorded game or only zero Q-values before it: "
                           "the bit-for-bit check would compare zeros (choose another seed)")
    replay(workload)  # compiles learn_stream or loads it from the cache; not timed
    times = []
    for _ in range(repeats):
        seconds, n, model = replay(workload)
        check_replay(workload, n, model)
        times.append(seconds)
    got = final_hash(model)
    expected = EXPECTED.get((BEHAVIOUR, platform.machine(), size))
    if expected is not None and got != expected:
        raise RuntimeError(f"the replay's final Q, V, Delta hash {got} != the stored {expected}: the kernels "
                           "changed a result")
    if expected is None:
        print(f"{LABEL}: no stored hash for {(BEHAVIOUR, platform.machine(), size)}; this run's: {got!r}")
    best, median = best_and_median(times)
    transitions = workload["stream"][0].shape[0]
    figures = {
        f"{LABEL}.s_per_game": best,
        f"{LABEL}.s_per_game_median": median,
        f"{LABEL}.transitions": transitions,
        f"{LABEL}.goals_in_game": int(np.count_nonzero(workload["stream"][2])) // TEAM_SIZE,
        f"{LABEL}.updates_per_game": workload["updates"],
        f"{LABEL}.ns_per_update": 1e9 * best / max(workload["updates"], 1),
        f"{LABEL}.record_s": record_s,
        f"{LABEL}.hash_checked": 1.0 if expected is not None else 0.0,
    }
    figures.update(side_by_side(workload, repeats))
    return figures


def side_by_side(workload: dict, repeats: int) -> dict[str, float]:
    """The recorded stream replayed ``repeats`` times through the project's kernel and the C
    reference's ``base`` and best variants, interleaved (module docstring); the project's end
    model checked against the recorded game's, every C runner's bit for bit against the project's. The ``.vs_c_*`` figures, or none (and a
    one-line notice on stderr) when the reference cannot be built or run here."""
    from benchmarks import _c_reference as CR
    from learners import _sweep as SW

    final = workload["final"]
    S, P = final.succ.shape[2], final.pred.shape[2]
    try:
        library = CR.build()
        CR.CRunner(library, library.base, _sized(workload["snapshot"], S, P)).close()  # the model fits it
    except CR.Unavailable as exc:
        print(f"{LABEL}: not measured side by side with the C reference: {exc}", file=sys.stderr, flush=True)
        return {}
    stream = workload["stream"]
    T = stream[0].shape[0]
    names = ("project", library.base, library.best)
    seconds = {name: [] for name in names}
    for rep in range(repeats):
        model = _sized(workload["snapshot"], S, P)
        runners = [CR.CRunner(library, name, model) for name in names[1:]]  # from the same start

        def project(a, b, model=model):
            t0 = time.thread_time()
            n = SW.learn_stream(*(x[a:b] for x in stream), model)
            return int(n), time.thread_time() - t0

        for r in runners:
            r.bind(stream)
        steps = [project] + [r.replay for r in runners]
        spent = [0.0] * len(steps)
        updates = [0] * len(steps)
        for turn, a in enumerate(range(0, T, CHUNK)):
            b = min(a + CHUNK, T)
            for j in range(len(steps)):
                idx = (j + turn + rep) % len(steps)
                n, dt = steps[idx](a, b)
                updates[idx] += n
                spent[idx] += dt
        check_replay(workload, updates[0], model)
        for r, n in zip(runners, updates[1:]):
            bad = CR.differing_arrays(r.export(), model)
            r.close()
            if bad or n != updates[0]:
                raise RuntimeError(f"the C reference's {r.variant} ends on other bits than the project's kernel "
                                   f"(in {', '.join(bad) or 'the update count'})")
        for name, dt in zip(names, spent):
            seconds[name].append(dt)
    ratios = {name: statistics.median(p / c for p, c in zip(seconds["project"], seconds[name]))
              for name in names[1:]}
    return {
        f"{LABEL}.vs_c_best": ratios[library.best],
        f"{LABEL}.vs_c_base": ratios[library.base],
        f"{LABEL}.s_per_game_interleaved": statistics.median(seconds["project"]),
        f"{LABEL}.s_per_game_c_best": statistics.median(seconds[library.best]),
        f"{LABEL}.s_per_game_c_base": statistics.median(seconds[library.base]),
        f"{LABEL}.c_best_avx512": 1.0 if library.avx512 else 0.0,
    }


def nojit_hash() -> dict:
    """The quick workload's final hashes, replayed and as recorded (run in a subprocess with
    ``NUMBA_DISABLE_JIT=1``: the Python path of the same kernels)."""
    import numba

    if not numba.config.DISABLE_JIT:
        raise RuntimeError("nojit_hash needs NUMBA_DISABLE_JIT=1")
    workload = record(QUICK["t_end"], QUICK["warmup_games"], QUICK["seed"])
    return {"replay": final_hash(replay(workload)[2]), "recorded": final_hash(workload["final"])}


@benchmark("sweep", name="cmac_model.3v3", targets={f"{LABEL}.vs_c_best": at_most(1.15)})
def sweep_3v3(*, quick: bool = False) -> dict[str, float]:
    """CMAC model 3v3: one training game's world-model updates and sweeps, replayed alone."""
    cfg = QUICK if quick else FULL
    return measure(cfg["t_end"], cfg["warmup_games"], cfg["repeats"], cfg["seed"], "quick" if quick else "full")
