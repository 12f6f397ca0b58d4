"""The README's command lines, as printed: every ``python launch.py`` line of its shell blocks
composes and validates, and the quick start and the export run for real (with
``protocol=smoke`` for ``protocol=quick`` and a temporary MLflow store), exiting 0 and writing
what they promise. The README's Python example runs in tests/soccer/test_task_env.py."""

from __future__ import annotations

import csv
import itertools
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from orchestration.config import compose, validate
from tests.configurations import covering

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()


def launch_lines() -> list[list[str]]:
    """The words after ``launch.py`` of every ``python launch.py`` command in the README's bash
    blocks (a line may chain several commands with ``&&``; comments are dropped)."""
    lines = []
    for block in re.findall(r"```bash\n(.*?)```", README, re.S):
        for line in block.replace("\\\n", " ").splitlines():  # a continued line is one command
            for command in line.split("&&"):
                words = shlex.split(command, comments=True)
                if words[:2] == ["python", "launch.py"]:
                    lines.append(words[2:])
    return lines


def jobs(words: list[str]) -> list[list[str]]:
    """The configurations one line runs: itself, or a ``-m`` sweep's comma lists expanded. A
    sampling sweeper's line (``hydra/sweeper=optuna``) is its fixed part: the sampler's settings
    and intervals are the sweeper's (tests/orchestration/test_optuna_sweep.py runs one)."""
    if not words or words[0] != "-m":
        return [words]
    if any(w.startswith("hydra/sweeper=") for w in words):
        words = ["-m", *(w for w in words[1:] if not w.startswith(("hydra/sweeper=", "hydra.sweeper."))
                         and "interval(" not in w)]
    choices = [[f"{k}={v}" for v in vals.split(",")] for w in words[1:] for k, _, vals in [w.partition("=")]]
    return [list(combo) for combo in itertools.product(*choices)]


def the_line(predicate) -> list[str]:
    (words,) = [w for w in launch_lines() if predicate(w)]
    return words


QUICK = the_line(lambda w: "protocol=quick" in w)
EXPORT = the_line(lambda w: "stage=export" in w)


def test_the_readme_shows_the_commands_it_describes():
    stages = {next((w for w in words if w.startswith("stage=")), "stage=run") for words in launch_lines()}
    assert {"stage=run", "stage=report", "stage=export"} <= stages
    # the quick start is the 1-player grid of four learners and five opponents on `quick`
    assert len(jobs(QUICK)) == 4 * 5 and "team.size=3" not in QUICK


def test_every_readme_launch_line_composes_and_validates():
    """Every configuration, and every opponent, at least once (tests.configurations.covering)."""
    configurations = sorted({tuple(overrides) for words in launch_lines() for overrides in jobs(words)})
    for overrides in covering([list(c) for c in configurations]):
        validate(compose(overrides))


def launch(words: list[str], cwd: Path, uri: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "launch.py"), *words, f"mlflow.tracking_uri={uri}"],
                          cwd=cwd, capture_output=True, text=True, timeout=600,
                          env=dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg"))


@pytest.mark.slow
def test_the_quick_start_and_the_export_run_as_printed(tmp_path):
    """The quick start's grid (``protocol=smoke``: 20 configurations x 2 seeds) and then the
    export, in a folder of their own: both exit 0; the CSV holds every trial's test phases."""
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    grid = launch([w.replace("protocol=quick", "protocol=smoke") for w in QUICK], tmp_path, uri)
    assert grid.returncode == 0, grid.stderr[-2000:]
    assert "40 trials run, 0 resumed, 0 failed" in grid.stdout
    export = launch(EXPORT, tmp_path, uri)
    assert export.returncode == 0, export.stderr[-2000:]
    with open(tmp_path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    smoke = compose(["protocol=smoke"]).protocol.schedules
    phases = {"pipe": smoke.pipe.train_games // smoke.pipe.test_every,
              "cmac_q": smoke.cmac_q.train_games // smoke.cmac_q.test_every}
    default = smoke.default.train_games // smoke.default.test_every
    per_learner = {name: 5 * 2 * phases.get(name, default) for name in ("cmac_model", "cmac_q", "pipe", "random")}
    assert {name: sum(r["learner"] == name for r in rows) for name in per_learner} == per_learner
