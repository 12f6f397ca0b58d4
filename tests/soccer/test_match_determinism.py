"""Determinism (docs/reading.md §1.9: the same seed gives the same trial, bit for bit) and the
equality of the compiled and the ``NUMBA_DISABLE_JIT=1`` paths."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import soccer
from soccer import Opponent

STATE = ("pos", "ori", "ball", "ist", "obs")


def _game(team_size, seed, sim=None, sense=True):
    m = soccer.Match(team_size, sim)
    m.play_scripted(Opponent(0.25), Opponent(0.5), np.random.default_rng(seed), sense=sense)
    return {k: getattr(m, k).copy() for k in STATE}


@pytest.mark.parametrize("team_size", [1, 3])
def test_same_seed_same_game(team_size):
    a = soccer.play_match(Opponent(0.5), Opponent(0.25), team_size, seed=42, games=3)
    b = soccer.play_match(Opponent(0.5), Opponent(0.25), team_size, seed=42, games=3)
    np.testing.assert_array_equal(a, b)
    s1, s2 = _game(team_size, 42), _game(team_size, 42)
    for k in STATE:
        np.testing.assert_array_equal(s1[k], s2[k])


@pytest.mark.parametrize("team_size", [1, 3])
def test_different_seeds_differ(team_size):
    a = soccer.play_match(Opponent(0.5), Opponent(0.5), team_size, seed=1, games=3)
    b = soccer.play_match(Opponent(0.5), Opponent(0.5), team_size, seed=2, games=3)
    assert not np.array_equal(a, b)
    s1, s2 = _game(team_size, 1), _game(team_size, 2)
    assert not np.array_equal(s1["pos"], s2["pos"])


# ---- compiled vs NUMBA_DISABLE_JIT=1 ----------------------------------------------------
T_SHORT = 300

# Runs in the child (and, for the compiled side, in this process): a whole scripted game with
# sensing in compiled code, then the same match stepped from Python, recording the state and
# every player's observation after each step.
_RUN = textwrap.dedent(
    """
    import numpy as np
    import soccer
    from soccer import Opponent

    def run(team_size, t_end):
        out = {}
        m = soccer.Match(team_size, {"t_end": t_end})
        m.play_scripted(Opponent(0.25), Opponent(0.5), np.random.default_rng(7), sense=True)
        for k in ("pos", "ori", "ball", "ist", "obs"):
            out["game_" + k] = getattr(m, k).copy()
        m.reset()
        rng = np.random.default_rng(8)
        west, east = Opponent(0.0), Opponent(0.75)
        U = m.uniforms(rng)
        traj, obs = [], []
        for t in range(t_end):
            west.act(m, 0, U[t])
            east.act(m, 1, U[t])
            m.step(m.actions, U[t])
            traj.append(np.concatenate([m.pos.ravel(), m.ori, m.ball, m.ist.astype(float)]))
            obs.append(m.observe().copy())
        out["traj"] = np.array(traj)
        out["traj_obs"] = np.array(obs)
        return out
    """
)


def _compiled(team_size):
    ns = {}
    exec(_RUN, ns)
    return ns["run"](team_size, T_SHORT)


@pytest.fixture(scope="module")
def nojit(tmp_path_factory):
    """Both team sizes run once in a child process with NUMBA_DISABLE_JIT=1."""
    path = tmp_path_factory.mktemp("nojit") / "nojit.npz"
    script = _RUN + textwrap.dedent(
        f"""
        import sys
        from soccer import _kernels as K
        assert not hasattr(K.step, "py_func"), "the kernels are still compiled"
        res = {{}}
        for ts in (1, 3):
            for k, v in run(ts, {T_SHORT}).items():
                res[f"{{ts}}_{{k}}"] = v
        np.savez(sys.argv[1], **res)
        """
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    proc = subprocess.run([sys.executable, "-c", script, str(path)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def test_kernels_are_compiled_in_process():
    from soccer import _kernels as K

    assert hasattr(K.step, "py_func")


@pytest.mark.parametrize("team_size", [1, 3])
def test_compiled_and_pure_python_paths_agree(nojit, team_size):
    ours = _compiled(team_size)
    for k, v in ours.items():
        ref = nojit[f"{team_size}_{k}"]
        assert ref.shape == v.shape, k
        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12, err_msg=k)
    assert ours["game_ist"][1] == T_SHORT
    # the short games did something: goals or possession changes happened on the way
    owners = ours["traj"][:, -4]
    assert len(set(owners.tolist())) >= 2
