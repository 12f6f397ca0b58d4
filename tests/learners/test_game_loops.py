"""Every compiled game loop is the simulator's shared step plus the learner's own action choice
(and learning). Each registered team's compiled test game (every entry of learners.LEARNERS:
a scripted team by its own ``team()``, a learner by its action rule written out here, skipped
with the reason where there is none), on either side and for both team sizes, equals the same game stepped from Python through the public per-step API
(``Scripted.act``, ``Match.step``, ``Match.observe``) with the learner's action rule written out
here; the reward a learning loop sees is its own side's goal difference of the step; and the
CMAC model's compiled training games equal the NUMBA_DISABLE_JIT ones on both sides."""

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from learners import _cmac_action as CA
from learners import _sweep as SW
from learners import _world_model as WM
from learners import _pipe as PK
from learners import pipe as P
import learners
from orchestration.config import compose
from soccer import Match, Opponent
from soccer.opponents import Scripted
from soccer import _kernels as SK

ROOT = Path(__file__).resolve().parents[2]
T = 1000


def make(name, team_size, side, t_end=T, **over):
    cfg = compose([f"team.size={team_size}", f"learner={name}"] + [f"learner.{k}={v}" for k, v in over.items()])
    m = Match(team_size, {"t_end": t_end})
    return learners.make_learner(cfg.learner, m, side, np.random.default_rng(2), 20), m


def python_game(m, side, opponent, U, choose):
    """The game stepped from Python: the scripted opponent, the learner's ``choose(obs, u)``
    for each of its players (on the observation before the step; a Scripted team instead acts
    for its players itself), the step. Returns the frames (t_end, frame_size) and (goals for,
    against)."""
    ts = m.team_size
    frames = np.zeros((m.t_end, m.frame_size))
    m.reset()
    for t in range(m.t_end):
        obs = m.observe().copy()
        opponent.act(m, 1 - side, U[t])
        if isinstance(choose, Scripted):
            choose.act(m, side, U[t])
            obs = None
        for i in range(side * ts, (side + 1) * ts) if obs is not None else ():
            m.actions[i] = choose(obs[i], U[t, i])
        m.step(m.actions, U[t])
        n = m.n
        frames[t, :2 * n] = m.pos.ravel()
        frames[t, 2 * n:3 * n] = m.ori
        frames[t, 3 * n:] = (m.ball[0], m.ball[1], m.owner, *m.score)
    west, east = m.score
    return frames, ((west, east) if side == 0 else (east, west))


def cmac_rule(lrn, p_max, ties_first=False):
    def choose(x, u):
        qv = np.zeros(SK.N_ACTIONS)
        CA.q_values(lrn.Q, lrn.filters.cells(x), qv)
        return CA.max_random_rule(qv, u[SK.U_COIN], u[SK.U_PICK], p_max, ties_first)
    return choose


def pipe_rule(lrn):
    prog = lrn.test_program()

    def choose(x, u):
        out = np.zeros(lrn.setup.n_trees)
        e = PK.named(lrn.ep)
        PK.eval_program(prog.ops, prog.consts, prog.starts, x, np.zeros(prog.size), e, out)
        return PK.pick_action(out, u[SK.U_PICK], e, np.zeros(2))
    return choose


#: the action rule of each learner (and of the scripted team that plays a Q-table), written out
#: from its policy (its learner after training); a scripted team plays its own ``team()``
RULES = {
    "cmac_model": lambda lrn: cmac_rule(lrn, float(WM.LP.fields(lrn.lp).p_max)),
    "cmac_q": lambda lrn: cmac_rule(lrn, lrn.test_p_max()),
    "pipe": pipe_rule,
    "handset": lambda lrn: cmac_rule(SimpleNamespace(Q=lrn.model.Q, filters=lrn.filters), 1.0),  # greedy
}


def rule(name: str):
    """``name``'s action rule (RULES, else a scripted team's ``team()``); None for a learner
    without one here."""
    if name in RULES:
        return RULES[name]
    return (lambda lrn: lrn.team()) if learners.entry(name).scripted else None


def test_every_rule_here_is_of_a_registered_team():
    assert set(RULES) <= set(learners.LEARNERS)


@pytest.mark.parametrize("team_size", [1, 3])
@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("name", list(learners.LEARNERS))
def test_compiled_test_game_is_the_shared_step_plus_the_action_rule(name, side, team_size):
    if rule(name) is None:
        pytest.skip(f"learner {name!r} has no action rule written out in RULES: its compiled test game is not "
                    "checked against the per-step API")
    lrn, m = make(name, team_size, side)
    rng = np.random.default_rng([side, team_size])
    opp = Opponent(0.5)
    for _ in range(2):
        lrn.train_game(m, opp, m.uniforms(rng))
    if not learners.entry(name).scripted and hasattr(lrn, "Q"):
        assert lrn.Q.any()
        # random Q-values (in place): every filter's cell now matters for the greedy action
        lrn.Q[...] = rng.normal(size=lrn.Q.shape)
    choose = rule(name)(lrn)
    U = m.uniforms(rng)
    traj = m.trajectory()
    score = lrn.test_game(m, opp, U, traj)
    frames, want = python_game(m, side, opp, U, choose)
    assert score == want
    np.testing.assert_array_equal(traj, frames)
    if name != "still":  # the game did something: the ball changed hands
        assert len(set(frames[:, 3 * m.n + 2].tolist())) >= 2


@pytest.mark.parametrize("side", [0, 1])
def test_the_learning_loop_sees_its_own_sides_reward(side):
    """CMAC-Q's recorded stream: the reward of step t is the learning side's goal difference
    of that step, read off the recorded frames; goals are the nonzero rewards."""
    lrn, m = make("cmac_q", 1, side, t_end=2000)
    U = m.uniforms(np.random.default_rng(7))
    traj = m.trajectory()
    (gf, ga), st = lrn.play(m, Opponent(0.0), U, False, 0.0, record=True, traj=traj)  # P_max 0: random play
    n = m.n
    score = np.vstack([[0, 0], traj[:, 3 * n + 3:3 * n + 5]])
    d_west, d_east = np.diff(score, axis=0).T
    want = (d_west - d_east) if side == 0 else (d_east - d_west)
    np.testing.assert_array_equal(st["rewards"], want)
    np.testing.assert_array_equal(st["goals"], want != 0)
    assert gf + ga > 0 and (st["rewards"] == 1).sum() == gf and (st["rewards"] == -1).sum() == ga


# ---- the CMAC model: compiled vs NUMBA_DISABLE_JIT ------------------------------------------
def cmac_model_games(out_path: str) -> None:
    """Two short training games and a test game per side and team size (U_max 30 keeps the
    pure-Python sweeps short); writes scores, updates and Q as JSON."""
    res = {}
    for ts in (1, 3):
        for side in (0, 1):
            lrn, m = make("cmac_model", ts, side, t_end=150, u_max=30)
            rng = np.random.default_rng([ts, side, 5])
            scores = [lrn.train_game(m, Opponent(0.5), m.uniforms(rng)) for _ in range(2)]
            scores.append(lrn.test_game(m, Opponent(0.5), m.uniforms(rng)))
            res[f"{ts}/{side}"] = {"scores": scores, "updates": lrn.updates, "Q": lrn.Q.ravel().tolist(),
                                   "n_ia": float(lrn.model.n_ia.sum())}
    Path(out_path).write_text(json.dumps(res))


def test_cmac_model_compiled_equals_nojit(tmp_path):
    jit, nojit = tmp_path / "jit.json", tmp_path / "nojit.json"
    cmac_model_games(str(jit))
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    code = ("from learners import _sweep as K; assert not hasattr(K.sweep, 'py_func'); "
            f"from tests.learners.test_game_loops import cmac_model_games; cmac_model_games({str(nojit)!r})")
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert hasattr(SW.sweep, "py_func")  # this process runs the compiled kernels
    a, b = json.loads(jit.read_text()), json.loads(nojit.read_text())
    for key in a:
        assert a[key]["scores"] == b[key]["scores"], key
        assert a[key]["updates"] == b[key]["updates"] > 0, key
        assert a[key]["n_ia"] == b[key]["n_ia"] == 2 * 150 * int(key[0]) * (32 if key[0] == "1" else 48)
        np.testing.assert_array_equal(a[key]["Q"], b[key]["Q"], err_msg=key)
