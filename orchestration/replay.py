"""Watch a match: replay a trial's learned team from its MLflow policy artifact.

``python launch.py stage=replay replay.run_id=RUN [replay.phase=GAMES] [replay.games=1]``
loads the trial's resolved configuration (``config.yaml``) and policy (``policy_final.npz``,
or ``policy_phase_GAMES.npz`` when the sweep kept every phase's) from the child run, plays a
seeded test match against the trial's opponent with trajectory recording, and writes an
animated GIF (matplotlib + pillow; an MP4 too where ffmpeg exists) with score and time on
screen, logged back to the run.

Trajectory frames (float64 (steps, 3n + 5), one row after every step; n players, west first):
x, y of every player, orientation of every player, ball x, y, owner (-1 free), west goals,
east goals (:func:`soccer._kernels.record_frame`).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from learners.base import unpack_policy
from orchestration.tracking import POLICY_FINAL, check_tracking_uri, policy_artifact, quiet_mlflow_logs  # noqa: F401


def split_frames(traj: np.ndarray, n: int) -> dict[str, np.ndarray]:
    """Named views of trajectory frames (steps, 3n + 5)."""
    return {"pos": traj[:, : 2 * n].reshape(-1, n, 2), "ori": traj[:, 2 * n: 3 * n],
            "ball": traj[:, 3 * n: 3 * n + 2], "owner": traj[:, 3 * n + 2].astype(int),
            "score": traj[:, 3 * n + 3: 3 * n + 5].astype(int)}


def render(trajs: list[np.ndarray], team_size: int, sim: DictConfig, path: Path, every: int, fps: int,
           title: str, learner_side: int = 0) -> int:
    """Animate the games' frames (every ``every``-th step) into a GIF at ``path``; an MP4 beside
    it when ffmpeg is available. Returns the number of frames written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from soccer.render import Pitch, caption

    n = 2 * team_size
    frames = [(g, t) for g, traj in enumerate(trajs) for t in range(0, traj.shape[0], every)]
    parts = [split_frames(traj, n) for traj in trajs]
    fig, ax = plt.subplots(figsize=(8, 4.6))
    pitch = Pitch(ax, sim, team_size, learner_side)  # the learner's team blue
    ax.set_title(title, fontsize=9, pad=18)

    def draw(k):
        g, t = frames[k]
        p = parts[g]
        return pitch.show(p["pos"][t], p["ori"][t], p["ball"][t], caption(t + 1, p["score"][t], g + 1))

    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    if shutil.which("ffmpeg"):
        anim.save(str(path.with_suffix(".mp4")), writer=FFMpegWriter(fps=fps))
    plt.close(fig)
    return len(frames)


def gif_frame_count(path: Path) -> int:
    from PIL import Image

    with Image.open(path) as im:
        return im.n_frames


def replay_run(client, run_id: str, out_dir: Path, phase: int | None = None, games: int = 1, seed: int = 0,
               frame_every: int = 10, fps: int = 25, log: bool = True) -> tuple[Path, list[tuple[int, int]]]:
    """Replay the trial of child run ``run_id``: returns the GIF and the games' scores."""
    from mlflow.exceptions import MlflowException

    from learners import make_learner
    from orchestration.config import validate
    from soccer.opponents import Opponent
    from soccer.sim import Match

    try:
        run = client.get_run(str(run_id))
    except MlflowException:
        raise ValueError(f"replay.run_id: {run_id!r} is not a run in this MLflow store") from None
    if run.data.tags.get("kind") != "trial":
        raise ValueError(f"replay.run_id: {run_id!r} is not a trial's child run (tag kind={run.data.tags.get('kind')!r})")
    name = policy_artifact(phase)
    with tempfile.TemporaryDirectory() as tmp:
        try:
            cfg_path = client.download_artifacts(run.info.run_id, "config.yaml", tmp)
            pol_path = client.download_artifacts(run.info.run_id, name, tmp)
        except (MlflowException, OSError):
            have = sorted(a.path for a in client.list_artifacts(run.info.run_id))
            raise ValueError(f"replay.run_id: run {run_id} has no {name} (artifacts: {', '.join(have) or 'none'})") from None
        trial_cfg = OmegaConf.load(cfg_path)
        policy = unpack_policy(Path(pol_path).read_bytes())
    spec = validate(trial_cfg)
    match = Match(spec.team_size, spec.sim)
    side = spec.side
    learner = make_learner(spec.learner, match, side, np.random.default_rng(0), 1)
    learner.load_policy_state(policy)
    opponent = Opponent(spec.opponent_pr)
    rng = np.random.default_rng(int(seed))
    trajs, scores = [], []
    for _ in range(int(games)):
        traj = match.trajectory()
        scores.append(learner.test_game(match, opponent, match.uniforms(rng), traj))
        trajs.append(traj)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    when = "final" if phase is None else f"after {phase} games"
    gif = out_dir / f"replay_{run_id[:8]}_{'final' if phase is None else phase}_seed{seed}.gif"
    title = (f"{spec.learner.name} (blue, seed {run.data.tags.get('seed')}, {when}) vs "
             f"Opponent({spec.opponent_pr:g}) (red), {spec.team_size} player(s); "
             f"score {', '.join(f'{a}-{b}' for a, b in scores)}")
    render(trajs, spec.team_size, spec.sim, gif, int(frame_every), int(fps), title, side)
    if log:
        client.log_artifact(run.info.run_id, str(gif), "replays")
        if gif.with_suffix(".mp4").exists():
            client.log_artifact(run.info.run_id, str(gif.with_suffix(".mp4")), "replays")
    return gif, scores


def run_replay(cfg: DictConfig) -> Path:
    """The stage: ``replay.*`` keys -> a GIF in ``replay.dir``, logged to the run."""
    from orchestration.tracking import check_tracking_uri, open_client

    rc = cfg.replay
    if not rc.run_id:
        raise ValueError("replay.run_id: missing (allowed: the id of a trial's child run in MLflow)")
    check_tracking_uri(cfg.mlflow.tracking_uri)
    client = open_client(cfg.mlflow.tracking_uri)
    gif, scores = replay_run(client, str(rc.run_id), Path(rc.dir).resolve(), rc.phase, int(rc.games), int(rc.seed),
                             int(rc.frame_every), int(rc.fps))
    print(f"replay: {gif} (score {', '.join(f'{a}-{b}' for a, b in scores)})")
    return gif
