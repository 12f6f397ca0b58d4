"""The export stage: the grid's results as one CSV, from MLflow records alone (the paper's
section 4 protocol: a test phase after every 10/20/50 training games; the records:
docs/reading.md §5.4). ``stage=report report.results=FILE`` builds the report
from such a file alone.

``python launch.py stage=export [mlflow.tracking_uri=...] [mlflow.experiment=...]
[export.path=...]`` writes one row per (trial, test phase) of every FINISHED trial run of the
current behaviour version (:data:`orchestration.identity.BEHAVIOUR`), the newest run of each
cell and seed (as the report chooses, :func:`orchestration.collect.collect`), so anyone can
analyse the results without MLflow or a rerun. Columns (:data:`EXPORT_COLUMNS`): ``learner``,
``reading``, ``opponent_pr``, ``team_size``, ``seed``, ``training_games`` (games trained before
the phase), ``goals_for``, ``goals_against`` (summed over the phase's test games), ``points``
(2 win, 1 tie, 0 loss of the phase), ``restarts`` (the CMAC model's restarts so far), then
``protocol``, ``behaviour``, ``trial_key``, ``run_id`` (the MLflow child run), ``test_games``
(per phase) and ``game_steps`` (per game): the shape of a test phase. Rows are sorted
by learner, reading, opponent Pr, team size, seed, training games (then protocol and run), so
the same store always gives the same file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from omegaconf import DictConfig

from orchestration.collect import RESULT_COLUMNS, collect
from orchestration.identity import BEHAVIOUR
from orchestration.tables import write_csv

EXPORT_COLUMNS = RESULT_COLUMNS
#: a row's place in the file: unique per row (a run has one row per training-games step)
SORT_KEY = ("learner", "reading", "opponent_pr", "team_size", "seed", "training_games", "protocol", "run_id")


def export_rows(tracking_uri: str, experiment: str) -> tuple[list[dict], int]:
    """The export's rows (dicts with :data:`EXPORT_COLUMNS`), sorted, and the number of trial
    runs left out because their newest finished run is of an older behaviour version.

    Raises ValueError (one line) for a missing store, an unknown experiment, or no finished
    trials of the current behaviour."""
    rows = collect(tracking_uri, experiment)
    current = [dict(r, training_games=r["games"]) for r in rows if r["behaviour"] == BEHAVIOUR]
    older = len({r["run_id"] for r in rows if r["behaviour"] != BEHAVIOUR})
    if not current:
        raise ValueError(f"mlflow.experiment: {experiment!r} has no finished trials of the current behaviour "
                         f"version {BEHAVIOUR} in {tracking_uri} (rerun the sweep)")
    current.sort(key=lambda r: tuple(r[c] for c in SORT_KEY))
    return current, older


def check_path(path: str) -> Path:
    """``export.path`` as a Path; ValueError (one line) if it cannot be a CSV file."""
    if not isinstance(path, str) or not path.strip():
        raise ValueError(f"export.path: {path!r} is not allowed (allowed: a file path, e.g. results.csv)")
    target = Path(path).expanduser()
    if target.is_dir():
        raise ValueError(f"export.path: {path!r} is a folder (allowed: a file path, e.g. {path.rstrip('/')}/results.csv)")
    parent = target.resolve().parent
    existing = next(p for p in (parent, *parent.parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise ValueError(f"export.path: {path!r} cannot be written (folder {existing} is not a writable folder)")
    return target


def run_export(cfg: DictConfig) -> Path:
    """The stage: check ``export.path``, read MLflow, write the CSV atomically (a temporary file
    beside the target, renamed over it: a failure leaves no half-written file). Returns the path."""
    target = check_path(cfg.export.path)
    rows, older = export_rows(cfg.mlflow.tracking_uri, cfg.mlflow.experiment)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}-", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        write_csv(rows, Path(tmp), EXPORT_COLUMNS)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    trials = len({r["run_id"] for r in rows})
    note = f"; {older} trial run(s) of older behaviour versions left out" if older else ""
    print(f"export: {len(rows)} test phases of {trials} trials -> {target}{note}")
    return target
