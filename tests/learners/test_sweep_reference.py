"""The CMAC model's sweep (learners._sweep.sweep: clean rows skipped, memoised Wilson bounds and
adjusted probabilities) against the straightforward reference (``sweep_reference``: every row
recomputed by ``_q_reference``) on recorded streams: real training games of 1 and 3 players,
with restarts and with the non-pessimistic update, replayed through the reference kernels, end
bit for bit on the same Q, V, Delta (and clean-row flags) after every game. The same with
``NUMBA_DISABLE_JIT=1`` (the Python path of the same code; slow)."""

import numpy as np
import pytest

from benchmarks.sweep import record_game
from learners import _sweep as SW
from learners import _world_model as WM
from learners.cmac_model import CMACModel
from orchestration.config import compose
from soccer import Match, Opponent

COMPARED = ("Q", "V", "Delta", "n_ia", "succ_n", "pred_n", "clean")


def _reference_replay(ref, rows, paths):
    """The rows learned by the reference kernels (world-model updates, then the straightforward
    sweep); returns the model (grown as needed) and the predecessor updates made. Counts in
    ``paths`` the sweeps in which the order of the queue matters beyond the active cells (which
    are queued at infinity, one a filter, and whose filters' models are independent): those whose
    active cells have U_max predecessors or more, or a predecessor of infinite Delta ("whole";
    "infinite": the latter, left by an active cell a sweep stopped by U_max did not pop), those
    that queued a predecessor ("queued") and of those the ones that U_max stopped ("capped")."""
    term = ref.Q.shape[1] - 1
    u_max = int(WM.LP.fields(ref.lp).u_max)
    n = 0
    for cells_t, a, r, cells_next, terminal in rows:
        if not WM.fits(ref, 1):
            ref = WM.grown(ref, 1)
        for k in range(cells_t.shape[0]):
            WM.model_add(ref, k, cells_t[k], a, term if terminal else cells_next[k], r)
        first = sum(int(ref.pred_n[k, c]) for k, c in enumerate(cells_t))
        infinite = any(bool(np.isinf(ref.Delta[k, WM.predecessors(ref, k, c)]).any()) for k, c in enumerate(cells_t))
        made = int(SW.sweep_reference(cells_t, ref))
        whole = first >= u_max or infinite  # Python ints and bools: the counts go through JSON
        paths["whole"] += int(whole)
        paths["infinite"] += int(infinite)
        paths["queued"] += int(not whole and made > first)
        paths["capped"] += int(not whole and made == u_max)
        n += made
    return ref, n


def compare_on_games(team_size, games, t_end, seed, overrides=(), restart_after=(), lp=None):
    """Train a CMAC-model learner ``games`` games of ``t_end`` steps against Opponent(0.5),
    restarting after the games in ``restart_after``; replay every game through the reference on
    its own model and compare after each game. Returns {"updates", "transitions", "restarts",
    "clean_skipped"} (JSON-serialisable, for the subprocess without JIT)."""
    cfg = compose([f"team.size={team_size}", "learner=cmac_model", *overrides])
    match = Match(team_size, {"t_end": t_end})
    learner = CMACModel(cfg.learner, match, 0, np.random.default_rng(seed), games)
    for key, value in (lp or {}).items():
        setattr(WM.LP.fields(learner.lp), key, value)
    z, C = learner.filters.z, learner.filters.max_cells + 1
    ref = WM.new_model(z, C, learner.lp.copy())
    ref.Q[:], ref.V[:] = learner.Q, learner.model.V
    rng = np.random.default_rng(seed + 1)
    out = {"updates": 0, "transitions": 0, "restarts": 0, "clean_skipped": 0, "whole": 0,
           "infinite": 0, "queued": 0, "capped": 0}
    for g in range(games):
        game = match.game(0, Opponent(0.5), match.uniforms(rng))
        rows, _ = record_game(learner, match, game)
        ref, n = _reference_replay(ref, rows, out)
        for name in COMPARED:
            got, want = getattr(learner.model, name), getattr(ref, name)
            if not np.array_equal(got.view(np.uint8), want.view(np.uint8)):  # bit for bit (signed zeros too)
                raise AssertionError(f"game {g}: {name} differs from the reference's")
        out["updates"] += int(n)
        out["transitions"] += len(rows)
        out["clean_skipped"] += int(np.count_nonzero(WM.clean_flags(learner.model) == WM.ALL_CLEAN))
        if g in restart_after:
            learner.reset()
            WM.clear_model(ref)
            ref.Q[:], ref.V[:] = learner.Q, learner.model.V
            out["restarts"] += 1
    return out


CASES = {
    "1 player": dict(team_size=1, games=4, t_end=800, seed=0, restart_after=(1,)),
    "1 player, non-pessimistic": dict(team_size=1, games=4, t_end=800, seed=1, restart_after=(2,),
                                      lp={"non_pessimistic": 1.0}),
    "3 players, non-pessimistic": dict(team_size=3, games=3, t_end=600, seed=2, restart_after=(0,)),
    "3 players, tried actions only, optimistic": dict(team_size=3, games=2, t_end=500, seed=3, restart_after=(0,),
                                          overrides=("learner.v_untried=exclude", "learner.q_init=0.5")),
    # sweeps whose queue orders the work: predecessors queued (a small epsilon), and sweeps
    # that U_max stops (a small U_max), leaving infinite Deltas behind
    "3 players, predecessors queued": dict(team_size=3, games=2, t_end=400, seed=4, restart_after=(0,),
                                           overrides=("learner.q_init=0.5",), lp={"epsilon": 1e-9}),
    "1 player, U_max reached": dict(team_size=1, games=2, t_end=800, seed=5, restart_after=(0,),
                                    overrides=("learner.q_init=0.5",), lp={"u_max": 80.0}),
}
#: the kinds of sweep each case must have had (the default: the active cells' predecessors, nothing queued)
PATHS = {"3 players, predecessors queued": ("queued",),
         "1 player, U_max reached": ("whole", "infinite", "queued", "capped")}


@pytest.mark.parametrize("case", list(CASES))
def test_sweep_equals_the_reference_on_recorded_games(case):
    out = compare_on_games(**CASES[case])
    assert out["updates"] > 1000 and out["restarts"] == 1
    for path in PATHS.get(case, ()):
        assert out[path] > 0, (path, out)


def compare_without_jit() -> dict:
    """Short games of 1 and 3 players (with a restart, non-pessimistic for 3) compared with the
    reference (run in a subprocess with ``NUMBA_DISABLE_JIT=1``)."""
    import numba

    if not numba.config.DISABLE_JIT:
        raise RuntimeError("compare_without_jit needs NUMBA_DISABLE_JIT=1")
    return {"1": compare_on_games(1, 3, 150, 0, restart_after=(0,)),
            "3": compare_on_games(3, 2, 100, 2, restart_after=(0,)),
            "1, U_max": compare_on_games(1, 2, 150, 5, restart_after=(0,), overrides=("learner.q_init=0.5",),
                                         lp={"u_max": 60.0})}


@pytest.mark.slow
def test_sweep_equals_the_reference_without_jit():
    from benchmarks.measure import run_in_subprocess

    out = run_in_subprocess("tests.learners.test_sweep_reference:compare_without_jit", {},
                            env={"NUMBA_DISABLE_JIT": "1"}, timeout=1800)
    assert out["1"]["updates"] > 0 and out["3"]["updates"] > 0
    assert out["1"]["restarts"] == out["3"]["restarts"] == out["1, U_max"]["restarts"] == 1
    assert all(out["1, U_max"][path] > 0 for path in PATHS["1 player, U_max reached"])


def replay_saved(path: str) -> dict:
    """The world model and stream saved at ``path`` (``np.savez``: the model's arrays by name and
    ``stream_0`` ... ``stream_4``) replayed by ``learn_stream`` in this process (run in a
    subprocess compiled for another CPU): the final Q, V, Delta hash, the updates made and the
    CPU numba compiled for."""
    import numba

    from benchmarks.sweep import final_hash

    saved = np.load(path)
    model = WM.Model(**{name: saved[name] for name in WM.Model._fields})
    stream = [saved[f"stream_{j}"] for j in range(5)]
    n = SW.learn_stream(*stream, model)
    return {"hash": final_hash(model), "updates": int(n), "cpu": numba.config.CPU_NAME,
            "features": numba.config.CPU_FEATURES}


@pytest.mark.slow
@pytest.mark.parametrize("cpu", ["generic", "haswell"])
def test_the_sweep_has_the_same_bits_on_other_cpus(cpu, tmp_path):
    """The sweep's vector lanes compiled for another CPU than this one: ``generic`` x86-64 (SSE2
    only: the <4 x double> operations lowered to pairs of 2-lane ones) and ``haswell`` (AVX2, no
    AVX-512), each in a fresh interpreter, replay a recorded 3-player game to the bits this
    machine's build gives and to the stored hash."""
    from benchmarks import sweep as S
    from benchmarks.measure import run_in_subprocess
    from orchestration.identity import BEHAVIOUR
    import platform

    work = S.record(S.QUICK["t_end"], S.QUICK["warmup_games"], S.QUICK["seed"])
    seconds, n, model = S.replay(work)
    start = S._sized(work["snapshot"], work["final"].succ.shape[2], work["final"].pred.shape[2])
    path = tmp_path / "workload.npz"
    np.savez(path, **start._asdict(), **{f"stream_{j}": x for j, x in enumerate(work["stream"])})
    out = run_in_subprocess("tests.learners.test_sweep_reference:replay_saved", {"path": str(path)},
                            env={"NUMBA_CPU_NAME": cpu, "NUMBA_CPU_FEATURES": ""}, timeout=1200)
    assert (out["cpu"], out["features"]) == (cpu, "")
    assert out["updates"] == n == work["updates"]
    assert out["hash"] == S.final_hash(model)
    expected = S.EXPECTED.get((BEHAVIOUR, platform.machine(), "quick"))
    assert expected is None or out["hash"] == expected
