"""The sweep benchmark (benchmarks/sweep.py) on its tiny --quick workload, the same code path as a
full run: the recorded game is the learner's own training game, and its replay ends bit for bit
where the game did and where the stored hash says. Never asserts on timings."""

import platform

import numpy as np
import pytest

from benchmarks import sweep as S
from orchestration.config import compose
from orchestration.identity import BEHAVIOUR

pytestmark = pytest.mark.xdist_group("benchmarks-quick-run")  # the modules reading quick_run (conftest.py)


def test_the_recorded_game_is_the_learners_own_training_game():
    """The game recorded step by step from Python equals the same game played by the learner's
    compiled loop (CMACModel.train_game), bit for bit."""
    from learners.cmac_model import CMACModel
    from soccer import Match, Opponent

    t_end, warmup, seed = S.QUICK["t_end"], S.QUICK["warmup_games"], S.QUICK["seed"]
    work = S.record(t_end, warmup, seed)
    match = Match(S.TEAM_SIZE, {"t_end": t_end})
    lcfg = compose([f"team.size={S.TEAM_SIZE}", "learner=cmac_model"]).learner
    learner = CMACModel(lcfg, match, 0, np.random.default_rng(seed), 200)
    learner.restart_enabled = False
    rng = np.random.default_rng(seed + 1)
    updates = 0
    for _ in range(warmup + 1):
        before = learner.updates
        learner.train_game(match, Opponent(S.PR), match.uniforms(rng))
        updates = learner.updates - before
    for name in ("Q", "V", "Delta", "n_ia"):
        np.testing.assert_array_equal(getattr(work["final"], name), getattr(learner.model, name), err_msg=name)
    assert work["updates"] == updates > 0
    assert work["snapshot"].Q.any() and work["stream"][2].any()  # real values, a goal in the game
    cells_t, actions, rewards, cells_next, terminal = work["stream"]
    assert cells_t.shape == cells_next.shape == (S.TEAM_SIZE * t_end, learner.filters.z)
    assert actions.shape == rewards.shape == terminal.shape == (S.TEAM_SIZE * t_end,)


@pytest.mark.slow  # the benchmarks' --quick run: a measurement, run with the slow tests
def test_quick_run_replays_bit_for_bit_and_matches_the_stored_hash(quick_run):
    """The sweep's figures in ``python -m benchmarks --quick`` (a replay that does not end on the
    recorded bits, or on the stored hash, fails the benchmark: an error, not a figure)."""
    assert quick_run.returncode == 0, quick_run.stderr[-3000:]
    out = quick_run.data
    assert out[f"{S.LABEL}.transitions"] == S.TEAM_SIZE * S.QUICK["t_end"]
    assert out[f"{S.LABEL}.updates_per_game"] > 0 and out[f"{S.LABEL}.s_per_game"] > 0
    stored = (BEHAVIOUR, platform.machine(), "quick") in S.EXPECTED
    assert out[f"{S.LABEL}.hash_checked"] == (1.0 if stored else 0.0)


def test_a_changed_result_fails_the_benchmark(monkeypatch):
    key = (BEHAVIOUR, platform.machine(), "quick")
    monkeypatch.setitem(S.EXPECTED, key, "0" * 16)
    with pytest.raises(RuntimeError, match="changed a result"):
        S.measure(S.QUICK["t_end"], S.QUICK["warmup_games"], 1, S.QUICK["seed"], "quick")


@pytest.mark.slow
def test_the_replay_without_jit_ends_on_the_same_bits():
    """The quick workload recorded and replayed with NUMBA_DISABLE_JIT=1 (about a minute): the
    compiled kernels' final Q, V, Delta hash."""
    from benchmarks.measure import run_in_subprocess

    out = run_in_subprocess("benchmarks.sweep:nojit_hash", {}, env={"NUMBA_DISABLE_JIT": "1"})
    expected = S.EXPECTED.get((BEHAVIOUR, platform.machine(), "quick"))
    if expected is None:
        work = S.record(S.QUICK["t_end"], S.QUICK["warmup_games"], S.QUICK["seed"])
        expected = S.final_hash(S.replay(work)[2])
    assert out == {"replay": expected, "recorded": expected}


# ---- side by side with the C reference (benchmarks/_c_reference.py) ------------------------
def _reference_here() -> bool:
    from benchmarks import _c_reference as CR

    try:
        CR.reference_dir(), CR.compiler()
    except CR.Unavailable:
        return False
    return True


SIDE_BY_SIDE = ("vs_c_best", "vs_c_base", "s_per_game_interleaved", "s_per_game_c_best", "s_per_game_c_base",
                "c_best_avx512")


@pytest.fixture(scope="module")
def quick_workload():
    return S.record(S.QUICK["t_end"], S.QUICK["warmup_games"], S.QUICK["seed"])


@pytest.mark.slow  # the benchmarks' --quick run: a measurement, run with the slow tests
def test_quick_run_reports_the_side_by_side_ratios_or_says_why_not(quick_run):
    """With the reference beside the checkout and a C compiler, ``--quick`` reports the ratios to
    the C reference (its replays ended on the project's bits, or the benchmark would have failed);
    without them, a one-line notice and none of those figures."""
    assert quick_run.returncode == 0, quick_run.stderr[-3000:]
    keys = [f"{S.LABEL}.{leaf}" for leaf in SIDE_BY_SIDE]
    if _reference_here():
        assert all(quick_run.data[k] > 0 for k in keys[:-1]), {k: quick_run.data.get(k) for k in keys}
        assert quick_run.data[keys[-1]] in (0.0, 1.0)
    else:
        assert not any(k in quick_run.data for k in keys)
        assert "not measured side by side with the C reference" in quick_run.stderr


@pytest.mark.skipif(not _reference_here(), reason="no C reference or no C compiler here")
def test_every_c_runner_is_compared_bit_for_bit(quick_workload, monkeypatch):
    """Each repeat compares the reference's base and best runners' end models with the project's,
    in every array the reference carries; they are equal."""
    from benchmarks import _c_reference as CR

    seen = []
    compare = CR.differing_arrays

    def spy(got, model):
        bad = compare(got, model)
        seen.append(bad)
        return bad

    monkeypatch.setattr(CR, "differing_arrays", spy)
    figures = S.side_by_side(quick_workload, 2)
    assert seen == [[], [], [], []]
    assert set(figures) == {f"{S.LABEL}.{leaf}" for leaf in SIDE_BY_SIDE}
    library = CR.build()
    assert library.best == (CR.BEST_AVX512 if library.avx512 else CR.BEST_AVX2)
    assert figures[f"{S.LABEL}.c_best_avx512"] == float(library.avx512)


@pytest.mark.skipif(not _reference_here(), reason="no C reference or no C compiler here")
def test_a_c_runner_on_other_bits_fails_the_benchmark(quick_workload, monkeypatch):
    from benchmarks import _c_reference as CR

    export = CR.CRunner.export

    def flipped(self):
        out = export(self)
        out["Q"].view(np.uint64).flat[0] ^= 1  # one bit of one Q-value
        return out

    monkeypatch.setattr(CR.CRunner, "export", flipped)
    with pytest.raises(RuntimeError, match=r"other bits than the project's kernel \(in Q\)"):
        S.side_by_side(quick_workload, 1)


def test_without_the_reference_a_one_line_notice(quick_workload, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PSLIMIT", str(tmp_path))  # an empty folder
    assert S.side_by_side(quick_workload, 1) == {}
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not measured side by side with the C reference" in err[0] and str(tmp_path) in err[0]


def test_without_a_compiler_a_one_line_notice(quick_workload, tmp_path, monkeypatch, capsys):
    (tmp_path / "psref.c").write_text("")
    (tmp_path / "variants.py").write_text("")
    monkeypatch.setenv("PSLIMIT", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.setenv("PATH", str(tmp_path))
    assert S.side_by_side(quick_workload, 1) == {}
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no C compiler" in err[0]


def test_the_reference_reads_the_projects_parameters_by_name():
    """The reference's parameter vector holds the project's settings at its own indices."""
    from benchmarks import _c_reference as CR
    from learners._world_model import LP, N_LP

    lp = np.arange(1.0, N_LP + 1.0)
    ref = CR.reference_lp(lp)
    assert ref.shape == (CR.REF_N_LP,)
    for idx, name in CR.REF_LP.items():
        assert ref[idx] == lp[LP.index(name)]
    assert not np.delete(ref, list(CR.REF_LP)).any()
