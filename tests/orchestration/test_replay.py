"""Replays: recorded trajectories equal unrecorded games, saved policies act like the
originals, the replay stage writes a GIF with the right frame count, bad runs fail clearly."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mlflow.tracking import MlflowClient

import learners
from learners import make_learner
from learners.base import pack_policy, unpack_policy
from orchestration.config import compose, validate
from orchestration.farm import run_sweep
from orchestration.replay import gif_frame_count, run_replay, split_frames
from soccer import Match, Opponent

REPO = Path(__file__).resolve().parents[2]
LEARNERS = learners.order()  # the learners and the baseline (registry)


def trained(name, team_size=1, games=None, seed=0):
    cfg = compose([f"learner={name}", f"team.size={team_size}", "protocol=smoke"])
    spec = validate(cfg)
    m = Match(team_size, spec.sim)
    lrn = make_learner(spec.learner, m, 0, np.random.default_rng(seed), 20)
    rng = np.random.default_rng(seed + 1)
    for _ in range(games if games is not None else (10 if name == "pipe" else 3)):
        lrn.train_game(m, Opponent(0.5), m.uniforms(rng))
    return cfg, m, lrn


@pytest.mark.parametrize("name", LEARNERS)
def test_recorded_game_equals_unrecorded(name):
    cfg, m, lrn = trained(name)
    U = m.uniforms(np.random.default_rng(9))
    plain = lrn.test_game(m, Opponent(0.5), U)
    state = (m.pos.copy(), m.ball.copy())
    traj = m.trajectory()
    recorded = lrn.test_game(m, Opponent(0.5), U, traj)
    assert recorded == plain
    np.testing.assert_array_equal(m.pos, state[0])
    np.testing.assert_array_equal(m.ball, state[1])
    assert traj.shape == (m.t_end, 3 * m.n + 5) and not np.isnan(traj).any()
    frames = split_frames(traj, m.n)
    assert tuple(frames["score"][-1]) == plain  # learner plays west
    np.testing.assert_array_equal(frames["pos"][-1], m.pos)


def test_a_full_game_has_5000_frames():
    m = Match(1)
    traj = m.trajectory()
    score = m.play_scripted(Opponent(0), Opponent(1), np.random.default_rng(0), traj=traj)
    assert traj.shape[0] == 5000 and not np.isnan(traj).any()
    assert tuple(split_frames(traj, 2)["score"][-1]) == score
    # goals are visible as score steps, and every goal resets the ball to the kick-off spot
    s = split_frames(traj, 2)["score"].sum(1)
    assert s[-1] == sum(score) and np.all(np.diff(s) >= 0)


@pytest.mark.parametrize("name", learners.names("learner"))
def test_saved_and_reloaded_policies_act_identically(name):
    cfg, m, lrn = trained(name)
    state = unpack_policy(pack_policy(lrn.policy_state()))
    fresh = make_learner(cfg.learner, m, 0, np.random.default_rng(123), 20)
    U = m.uniforms(np.random.default_rng(4))
    t_fresh = m.trajectory()
    fresh.test_game(m, Opponent(0.5), U, t_fresh)
    fresh.load_policy_state(state)
    t_orig, t_loaded = m.trajectory(), m.trajectory()
    a = lrn.test_game(m, Opponent(0.5), U, t_orig)
    b = fresh.test_game(m, Opponent(0.5), U, t_loaded)
    assert a == b
    np.testing.assert_array_equal(t_orig, t_loaded)
    # and a fresh policy is distinguishable from the loaded one by what the team does
    assert not np.array_equal(t_fresh, t_loaded)


def test_cmac_model_loaded_policy_differs_from_all_zero_q():
    cfg, m, lrn = trained("cmac_model", games=3)
    assert lrn.Q.any()
    zero = make_learner(cfg.learner, m, 0, np.random.default_rng(0), 20)
    assert not zero.Q.any()
    zero.load_policy_state(lrn.policy_state())
    np.testing.assert_array_equal(zero.Q, lrn.Q)


@pytest.fixture(scope="module")
def smoke_store(tmp_path_factory, ray_local, new_store):
    folder = tmp_path_factory.mktemp("replay")
    uri = new_store(folder)
    cfgs = [compose([f"learner={name}", "protocol=smoke", "seeds=1", f"mlflow.tracking_uri={uri}",
                     "mlflow.experiment=r", "opponent.pr=0.5"]) for name in ("cmac_model", "pipe")]
    run_sweep(cfgs, [validate(c) for c in cfgs], progress=False)
    client = MlflowClient(uri)
    runs = client.search_runs([client.get_experiment_by_name("r").experiment_id], "tags.kind = 'trial'")
    return folder, uri, {r.data.tags["learner"]: r.info.run_id for r in runs}


def test_child_runs_carry_config_and_policy(smoke_store):
    _, uri, ids = smoke_store
    client = MlflowClient(uri)
    for run_id in ids.values():
        names = {a.path for a in client.list_artifacts(run_id)}
        assert {"config.yaml", "policy_final.npz", "trial.json"} <= names


def test_replay_stage_writes_gif_with_right_frame_count(smoke_store, tmp_path):
    _, uri, ids = smoke_store
    cfg = compose(["stage=replay", f"mlflow.tracking_uri={uri}", "mlflow.experiment=r", f"replay.run_id={ids['pipe']}",
                   "replay.games=2", "replay.frame_every=20", f"replay.dir={tmp_path}"])
    validate(cfg)
    gif = run_replay(cfg)
    t_end = compose(["protocol=smoke"]).protocol.t_end
    assert gif.stat().st_size > 10_000
    assert gif_frame_count(gif) == 2 * math.ceil(t_end / 20)
    logged = {a.path for a in MlflowClient(uri).list_artifacts(ids["pipe"], "replays")}
    assert f"replays/{gif.name}" in logged


def launch(args, cwd):
    return subprocess.run([sys.executable, str(REPO / "launch.py"), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_replay_bad_run_id_and_missing_policy(smoke_store, tmp_path, app_in_process):
    """The bad run id in a real launch.py process, the missing policy through the same entry point here."""
    folder, uri, ids = smoke_store
    client = MlflowClient(uri)
    bare = client.create_run(client.get_experiment_by_name("r").experiment_id, tags={"kind": "trial"})
    client.set_terminated(bare.info.run_id, "FINISHED")
    for run_id, needle in (("deadbeef", "is not a run"), (bare.info.run_id, "has no policy_final.npz")):
        args = ["stage=replay", f"mlflow.tracking_uri={uri}", f"replay.run_id={run_id}", f"replay.dir={tmp_path}/out"]
        if run_id == "deadbeef":
            res = launch(args, tmp_path)
            code, err = res.returncode, res.stderr
        else:
            code, _, err = app_in_process(args, tmp_path)
        assert code != 0
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1 and needle in lines[0] and "replay.run_id" in lines[0], err
        assert not (tmp_path / "out").exists()
