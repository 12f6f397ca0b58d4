"""CMAC-Q(lambda) (paper appendix "Q(lambda)-learning"; docs/reading.md §2.3): lambda-returns
on a hand-made chain, the learning-rate schedule, the lazy fast form against the plain
reference on real game streams (rescaling, goals, three players), compiled vs
NUMBA_DISABLE_JIT, determinism, the P_max schedule, and learning against Opponent(1.0)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from learners import _cmac_q as QK
from learners.cmac_q import CMACQ, p_max_schedule
from soccer import Match, Opponent
from soccer.schema import node

ROOT = Path(__file__).resolve().parents[2]
GAMMA = 0.98
MODES = {m.name: m.value for m in QK.Traces}


def cfg(**over):
    c = node(CMACQ.Conf)  # the paper's values (the schema's defaults, with YAML keys: lambda)
    for k, v in over.items():
        c[k] = v
    return c


def learner(team_size=1, t_end=None, train_games=200, **over):
    m = Match(team_size, {"t_end": t_end} if t_end else None)
    return CMACQ(cfg(**over), m, 0, np.random.default_rng(0), train_games), m


# ---- hand-made streams: one filter, cells 0..C-1, A = 4 actions -------------------------
def tables(n_cells, players=1, alpha_c=1.0, beta=0.3, lam=0.8, gamma=GAMMA, rescale=1e-6, table=64):
    z, A = 1, QK.A
    t = dict(Q=np.zeros((z, n_cells, A)), alpha=np.zeros((z, n_cells, A)), nupd=np.zeros((z, n_cells, A)),
             E=np.zeros((players, z, n_cells, A)), dl=np.zeros((players, z, n_cells)), Dl=np.zeros((players, z)),
             atab=np.zeros(table), tstate=np.array([1.0, 0.0, 0.0]), lp=np.zeros(QK.N_LP))
    QK.alpha_table(alpha_c, beta, t["atab"])
    p = QK.LP.fields(t["lp"])
    p.gamma, p.lambda_, p.alpha_c, p.beta, p.rescale_below = gamma, lam, alpha_c, beta, rescale
    return t


def run_stream(t, mode, cells, actions, rewards, goals):
    """One filter, one player: cells (T + 1,), actions/rewards/goals (T,)."""
    rec = QK.Record(np.asarray(cells, np.int64).reshape(-1, 1, 1), np.asarray(actions, np.int64).reshape(-1, 1),
                    np.asarray(rewards, np.float64), np.asarray(goals, np.bool_))
    QK.replay(MODES[mode], rec, QK.Tables(**t))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("lam", [0.8, 0.5])  # the paper's 1-player and 3-player lambda
def test_chain_lambda_returns_by_hand(mode, lam):
    """Two episodes of the chain 0 -> 1 -> 2 -> goal with action 0: reward +1, then -1."""
    g, L = GAMMA, lam
    a2 = 1.0 / 2 ** 0.3  # the rate of each FCAP's 2nd update (alpha_c = 1)
    t = tables(3, lam=lam)
    run_stream(t, mode, cells=[0, 1, 2, 0], actions=[0, 0, 0], rewards=[0, 0, 1], goals=[0, 0, 1])
    # the first update of every FCAP has rate 1: Q is the lambda-return of V = 0 estimates
    np.testing.assert_allclose(t["Q"][0, :, 0], [(g * L) ** 2, g * L, 1.0], rtol=0, atol=1e-15)
    assert not t["Q"][0, :, 1:].any() and not t["E"].any()  # other actions untouched; traces cleared
    run_stream(t, mode, cells=[0, 1, 2, 0], actions=[0, 0, 0], rewards=[0, 0, -1], goals=[0, 0, 1])
    # episode 2, by hand (V(c) = Q(c, 0) while Q >= 0 elsewhere; alpha = a2 from each 2nd visit on):
    # t0: e'0 = e0 = g V1 - Q0 = g^2 L (1 - L)         -> Q0 += a2 e'0
    # t1: e'1 = e1 = g V2 - V1 = g (1 - L)              -> Q1 += a2 e'1;  Q0 += a2 (g L) e1
    # t2: e'2 = e2 = -1 - V2 = -2 (terminal)            -> Q2 += a2 e'2;  Q1 += a2 (g L) e2;
    #                                                      Q0 += a2 (g L)^2 e2
    q0 = (g * L) ** 2 + a2 * g * g * L * (1 - L) + a2 * g * L * g * (1 - L) + a2 * (g * L) ** 2 * -2
    q1 = g * L + a2 * g * (1 - L) + a2 * g * L * -2
    q2 = 1.0 + a2 * -2
    np.testing.assert_allclose(t["Q"][0, :, 0], [q0, q1, q2], rtol=0, atol=1e-14)
    # the same as Peng-Williams lambda-returns minus Q, e.g. for cell 0: e'0 + gL e1 + (gL)^2 e2
    assert q0 - (g * L) ** 2 == pytest.approx(a2 * (g * g * L * (1 - L) + g * L * g * (1 - L) + (g * L) ** 2 * -2))
    np.testing.assert_array_equal(t["nupd"][0, :, 0], [2, 2, 2])
    np.testing.assert_allclose(t["alpha"][0, :, 0], [a2] * 3, rtol=1e-15)


@pytest.mark.parametrize("mode", MODES)
def test_replacing_traces_zero_the_other_actions(mode):
    """Cell 0 with action 0, then cell 0 again with action 1, then a goal from cell 1: action
    0's trace was replaced (set to 0), so the goal's e_t reaches (0, 1) through its trace but
    not (0, 0)."""
    t = tables(2, lam=0.8)
    run_stream(t, mode, cells=[0, 0, 1, 0], actions=[0, 1, 2], rewards=[0, 0, 1], goals=[0, 0, 1])
    g, L = GAMMA, 0.8
    assert t["Q"][0, 0, 0] == 0.0  # its trace was zeroed at t = 1, before any TD error
    assert t["Q"][0, 0, 1] == pytest.approx(g * L * 1.0)  # (gL) e2, e2 = 1 - V(1) = 1
    assert t["Q"][0, 1, 2] == pytest.approx(1.0)


@pytest.mark.parametrize("mode", MODES)
def test_alpha_schedule_nth_update_uses_alpha_c_over_n_to_the_beta(mode):
    """One-step episodes in one cell: Q_n = Q_{n-1} + alpha_n (r_n - Q_{n-1}), alpha_n = alpha_c / n^beta.
    A 4-entry table: updates 1-3 are tabulated, the rest computed; both are the schedule."""
    alpha_c, beta = 0.9, 0.3
    rewards = np.random.default_rng(3).uniform(-1, 1, 40)
    q = 0.0
    t = tables(1, alpha_c=alpha_c, beta=beta, table=4)
    for n, r in enumerate(rewards, start=1):
        run_stream(t, mode, cells=[0, 0], actions=[2], rewards=[r], goals=[1])
        got_alpha = (t["Q"][0, 0, 2] - q) / (r - q)
        assert got_alpha == pytest.approx(alpha_c / n ** beta, rel=1e-12)
        assert t["alpha"][0, 0, 2] == pytest.approx(alpha_c / n ** beta, rel=1e-15)
        assert t["nupd"][0, 0, 2] == n
        q = t["Q"][0, 0, 2]
    big = tables(1, alpha_c=alpha_c, beta=beta, table=1 << 12)  # all tabulated: the same numbers
    for r in rewards:
        run_stream(big, mode, cells=[0, 0], actions=[2], rewards=[r], goals=[1])
    assert big["Q"][0, 0, 2] == q


def test_trace_updates_between_visits_use_the_rate_of_the_latest_visit():
    """FCAP (0, 0) is visited 4 times, then a traced TD error arrives: it uses alpha_4."""
    beta = 0.3
    t = tables(3, beta=beta, lam=0.8)
    # three one-step episodes in cell 0 with reward 0, then 0 -> 1 -> goal (+1)
    run_stream(t, "fast", cells=[0, 0, 0, 0, 1, 0], actions=[0, 0, 0, 0, 3],
               rewards=[0, 0, 0, 0, 1], goals=[1, 1, 1, 0, 1])
    # visit 4 of (0, 0) at t = 3 uses alpha_4 for e' = 0; then e_4 = 1 - V(1) = 1 via the trace gL
    assert t["Q"][0, 0, 0] == pytest.approx((1 / 4 ** beta) * GAMMA * 0.8, rel=1e-14)


# ---- real game streams ------------------------------------------------------------------
def recorded_games(team_size, games, pr, **over):
    """Streams of ``games`` training games of a fast learner (its own in-game Q afterwards)."""
    lrn, m = learner(team_size, **over)
    rng = np.random.default_rng([team_size, 7])
    streams = []
    for _ in range(games):
        _, st = lrn.play(m, Opponent(pr), m.uniforms(rng), True, lrn.p_max(), record=True)
        lrn.games_trained += 1
        streams.append(st)
    return lrn, m, streams


def replayed(team_size, streams, mode, **over):
    lrn, _ = learner(team_size, **over)
    for st in streams:
        lrn.replay(st, MODES[mode])
    return lrn


def assert_same_tables(a, b, atol):
    np.testing.assert_allclose(a.Q, b.Q, rtol=0, atol=atol)
    np.testing.assert_allclose(a.tables.alpha, b.tables.alpha, rtol=0, atol=atol)
    np.testing.assert_array_equal(a.tables.nupd, b.tables.nupd)


@pytest.mark.parametrize("team_size,pr", [(1, 0.0), (3, 0.25)])
def test_fast_equals_plain_on_real_game_streams(team_size, pr):
    """Two 5000-step games (goals included: Opponent(0) scores often) of a learning team:
    the lazy form with the default and with a forced, frequent rescaling equals the plain form
    that updates every trace, to 1e-9; the in-game Q equals the replayed one exactly."""
    ingame, m, streams = recorded_games(team_size, 2, pr)
    goals = sum(int(st["goals"].sum()) for st in streams)
    assert goals >= 4 and m.t_end == 5000
    plain = replayed(team_size, streams, "plain")
    fast = replayed(team_size, streams, "fast")
    np.testing.assert_array_equal(fast.Q, ingame.Q)  # the game loop makes exactly these updates
    assert fast.rescales > 0
    assert_same_tables(fast, plain, 1e-9)
    forced = replayed(team_size, streams, "fast", rescale_below=0.5)  # every 3 (2) steps
    assert forced.rescales > 1000
    assert_same_tables(forced, plain, 1e-9)
    assert np.abs(plain.Q).max() > 0.1  # the streams taught something


def test_rescaling_over_a_goalless_game_stays_exact_and_finite():
    """5000 steps without a goal: (gamma lambda)^5000 ~ 1e-528 would underflow; the rescaled
    lazy form stays finite and equals the plain form."""
    rng = np.random.default_rng(11)
    T = 5000
    cells = np.cumsum(rng.integers(-1, 2, T + 1)) % 5  # a random walk over 5 cells
    actions = rng.integers(0, QK.A, T)
    rewards = np.where(rng.random(T) < 0.01, rng.choice([-1.0, 1.0], T), 0.0)  # rewards, no episode end
    out = {}
    for mode in MODES:
        t = tables(5, lam=0.8)
        run_stream(t, mode, cells, actions, rewards, np.zeros(T, np.bool_))
        out[mode] = t
    assert out["fast"]["tstate"][QK.TS_RESCALES] > 0
    assert np.isfinite(out["fast"]["Q"]).all()
    np.testing.assert_allclose(out["fast"]["Q"], out["plain"]["Q"], rtol=0, atol=1e-9)


def test_players_have_their_own_traces():
    """Player 0 in cell 0, player 1 in cell 1, then both in cell 2 and a goal: each player's
    e_t reaches only its own earlier FCAPs (per-player traces over the shared Q; with one
    shared trace table player 0's e_t = 1 would also reach player 1's (1, 1))."""
    cells = np.array([[[0], [1]], [[2], [2]], [[0], [1]]], np.int64)  # (T + 1, P, z)
    actions = np.array([[0, 1], [2, 3]], np.int64)
    for mode in MODES:
        t = tables(3, players=2, lam=0.8)
        QK.replay(MODES[mode], QK.Record(cells, actions, np.array([0.0, 1.0]), np.array([False, True])),
                  QK.Tables(**t))
        gL = GAMMA * 0.8
        # player 0's step 1 (terminal, +1): e'(2, 2) = 1, e = 1 - V(2) = 1 -> Q(0, 0) += gL
        # player 1's step 1: e'(2, 3) = 1, e = 1 - V(2) = 0 (player 0 just set Q(2, 2) = 1)
        assert t["Q"][0, 0, 0] == pytest.approx(gL)
        assert t["Q"][0, 1, 1] == pytest.approx(0.0, abs=1e-15)
        assert t["Q"][0, 2, 2] == pytest.approx(1.0)
        assert t["Q"][0, 2, 3] == pytest.approx(1.0)


# ---- the learner --------------------------------------------------------------------------
def test_config_values_and_team_size_lambda():
    c = CMACQ.Conf()  # the schema's defaults: the paper's values
    assert (c.name, c.gamma, c.n_c, c.alpha_c, c.beta, c.p_max_start, c.p_max_end, c.q_init) == \
        ("cmac_q", 0.98, 10, 1.0, 0.3, 0.7, 1.0, 0.0)
    l1, _ = learner(1, t_end=50)
    l3, _ = learner(3, t_end=50)
    assert l1.lam == 0.8 and l3.lam == 0.5
    assert l1.Q.shape == (32, 11, 4) and l3.Q.shape == (48, 11, 4) and l3.tables.E.shape == (3, 48, 11, 4)
    with pytest.raises(ValueError, match="learner.traces"):
        learner(1, t_end=50, traces="slow")


def test_p_max_rises_linearly_and_tests_use_the_current_value():
    assert p_max_schedule(0, 200, 0.7, 1.0) == 0.7
    assert p_max_schedule(199, 200, 0.7, 1.0) == pytest.approx(1.0)
    assert p_max_schedule(99, 199, 0.7, 1.0) == pytest.approx(0.85)
    lrn, m = learner(1, t_end=20, train_games=5)
    assert lrn.test_p_max() == 0.7
    rng = np.random.default_rng(0)
    for g in range(5):
        assert lrn.p_max() == pytest.approx(0.7 + 0.3 * g / 4)
        lrn.train_game(m, Opponent(1.0), m.uniforms(rng))
        assert lrn.test_p_max() == pytest.approx(0.7 + 0.3 * g / 4)


def test_training_learns_and_test_games_do_not():
    lrn, m = learner(1, t_end=1000)
    rng = np.random.default_rng(5)
    lrn.test_game(m, Opponent(0.0), m.uniforms(rng))
    assert not lrn.Q.any() and not lrn.tables.nupd.any()
    lrn.train_game(m, Opponent(0.0), m.uniforms(rng))
    assert lrn.tables.nupd.sum() == 1000 * 32  # one e'-update per filter per step
    assert lrn.Q.any() and not lrn.tables.E.any()  # the game's end flushed and cleared the traces
    q = lrn.Q.copy()
    lrn.test_game(m, Opponent(0.0), m.uniforms(rng))
    np.testing.assert_array_equal(q, lrn.Q)
    l3, m3 = learner(3, t_end=100)
    l3.train_game(m3, Opponent(1.0), m3.uniforms(rng))
    assert l3.tables.nupd.sum() == 100 * 3 * 48  # every player's transition, shared tables
    l3.reset()
    assert not l3.Q.any() and not l3.tables.nupd.any() and l3.tables.tstate[QK.TS_PHI] == 1.0


def test_same_seed_same_q():
    runs = []
    for _ in range(2):
        lrn, m = learner(1, t_end=1000)
        rng = np.random.default_rng(42)
        scores = [lrn.train_game(m, Opponent(0.5), m.uniforms(rng)) for _ in range(3)]
        scores.append(lrn.test_game(m, Opponent(0.5), m.uniforms(rng)))
        runs.append((scores, lrn.Q.copy()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


# ---- compiled vs NUMBA_DISABLE_JIT ---------------------------------------------------------
def short_games(out_path: str) -> None:
    """Two training games and one test game, 1 and 3 players, 250 steps; writes JSON.
    (Q starts at 0.5, so TD errors are non-zero from the first step.)"""
    res = {}
    for ts in (1, 3):
        lrn, m = learner(ts, t_end=250, alpha_table=256, rescale_below=0.05, q_init=0.5)
        rng = np.random.default_rng([ts, 3])
        scores = [lrn.train_game(m, Opponent(0.0), m.uniforms(rng)) for _ in range(2)]
        scores.append(lrn.test_game(m, Opponent(0.0), m.uniforms(rng)))
        res[str(ts)] = {"scores": scores, "Q": lrn.Q.ravel().tolist(), "rescales": lrn.rescales}
    Path(out_path).write_text(json.dumps(res))


def test_compiled_equals_nojit(tmp_path):
    jit = tmp_path / "jit.json"
    nojit = tmp_path / "nojit.json"
    short_games(str(jit))
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    code = (f"import sys; sys.path.insert(0, {str(ROOT / 'tests' / 'learners')!r}); "
            "from learners import _cmac_q as K; assert not hasattr(K.fast_step, 'py_func'); "
            f"import test_cmac_q as T; T.short_games({str(nojit)!r})")
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert hasattr(QK.fast_step, "py_func")  # this process runs the compiled kernels
    a, b = json.loads(jit.read_text()), json.loads(nojit.read_text())
    for ts in ("1", "3"):
        assert a[ts]["scores"] == b[ts]["scores"]
        assert a[ts]["rescales"] == b[ts]["rescales"] > 0
        np.testing.assert_allclose(a[ts]["Q"], b[ts]["Q"], rtol=0, atol=1e-12)
        assert np.abs(np.array(a[ts]["Q"]) - 0.5).max() > 0.1
        assert sum(sum(s) for s in a[ts]["scores"]) > 0  # goals happened (terminal updates)


# ---- learning ------------------------------------------------------------------------------
@pytest.mark.slow
def test_learns_to_concede_less_against_random_opponent():
    """The learning criterion: against Opponent(1.0), one player, within 100 training games (P_max 0.7 -> 1.0)
    the final test phase (20 games) concedes at most half of what the untrained team concedes
    in the same test games, for at least 3 of 5 seeds."""
    ok = []
    for seed in range(5):
        m = Match(1)
        lrn = CMACQ(cfg(), m, 0, np.random.default_rng(seed), 100)
        opp = Opponent(1.0)
        test_U = [m.uniforms(np.random.default_rng([seed, 99, g])) for g in range(20)]
        before = sum(lrn.test_game(m, opp, U)[1] for U in test_U)
        train = np.random.default_rng([seed, 1])
        for _ in range(100):
            lrn.train_game(m, opp, m.uniforms(train))
        after = sum(lrn.test_game(m, opp, U)[1] for U in test_U)
        ok.append(after <= before / 2)
    assert sum(ok) >= 3, ok
