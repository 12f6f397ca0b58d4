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
        np.testing.assert_array_equal(getattr(work["final"], name), getattr(learner, name), err_msg=name)
    assert work["updates"] == updates > 0
    assert work["snapshot"].Q.any() and work["stream"][2].any()  # real values, a goal in the game
    cells_t, actions, rewards, cells_next, terminal = work["stream"]
    assert cells_t.shape == cells_next.shape == (S.TEAM_SIZE * t_end, learner.filters.z)
    assert actions.shape == rewards.shape == terminal.shape == (S.TEAM_SIZE * t_end,)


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
    from benchmarks.registry import run_in_subprocess

    out = run_in_subprocess("benchmarks.sweep:nojit_hash", {}, env={"NUMBA_DISABLE_JIT": "1"})
    expected = S.EXPECTED.get((BEHAVIOUR, platform.machine(), "quick"))
    if expected is None:
        work = S.record(S.QUICK["t_end"], S.QUICK["warmup_games"], S.QUICK["seed"])
        expected = S.final_hash(S.replay(work)[2])
    assert out == {"replay": expected, "recorded": expected}
