"""The installed app (packaging): a non-editable install of the package into a fresh
venv, its sources deleted, runs ``soccer-farm`` from a folder outside the checkout: conf and the
paper's reference file are package data, the farm's Hydra launcher works installed, the
compiled kernels are cached in the user's cache folder (site-packages stays untouched)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import zipfile

import pytest

REPO = Path(__file__).resolve().parents[1]


def finished_trials(uri: str, experiment: str) -> list:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(experiment)
    return client.search_runs([exp.experiment_id], "tags.kind = 'trial' and attributes.status = 'FINISHED'")


@pytest.mark.slow
def test_installed_app_runs_from_another_folder(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(REPO, src, ignore=shutil.ignore_patterns(
        ".venv", ".git", ".numba_cache", "mlruns", "*.egg-info", "build", "__pycache__", "*.db", "report", "replays"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    install = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", str(src)],
                             capture_output=True, text=True, timeout=1800)
    assert install.returncode == 0, install.stderr[-3000:]
    shutil.rmtree(src)  # the install must not need its sources
    site = Path(subprocess.run([str(venv / "bin" / "python"), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               capture_output=True, text=True, check=True).stdout.strip())
    conf = site / "orchestration" / "conf"
    assert (conf / "config.yaml").is_file() and (conf / "protocol" / "paper.yaml").is_file()
    assert not (site / "conf").exists() and not (site / "benchmarks").exists()
    assert (site / "orchestration" / "paper_reference.yaml").is_file()

    work = tmp_path / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR", "VIRTUAL_ENV")}
    env.update(PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}", XDG_CACHE_HOME=str(tmp_path / "xdg"),
               PYTHONUNBUFFERED="1")

    def app(*args):
        return subprocess.run([str(venv / "bin" / "soccer-farm"), *args], cwd=work, env=env, capture_output=True,
                              text=True, timeout=900)

    uri = f"sqlite:///{tmp_path}/m.db"
    res = app("learner=random", "seeds=1", "protocol=smoke", f"mlflow.tracking_uri={uri}")
    assert res.returncode == 0, res.stderr[-3000:]
    assert len(finished_trials(uri, "soccer")) == 1
    # a sweep: the farm's Hydra launcher and sweeper, found installed
    res = app("-m", "learner=random", "opponent.pr=choice(0,1)", "seeds=1", "protocol=smoke",
              f"mlflow.tracking_uri={uri}", "mlflow.experiment=sweep")
    assert res.returncode == 0, res.stderr[-3000:]
    assert sorted(float(r.data.tags["opponent_pr"]) for r in finished_trials(uri, "sweep")) == [0.0, 1.0]
    # bad input: one line, exit 2, no store
    bad = tmp_path / "bad.db"
    res = app("learner.gamma=1.5", f"mlflow.tracking_uri=sqlite:///{bad}")
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "learner.gamma" in lines[0], res.stderr
    assert not bad.exists()
    # the kernels went to the user's cache folder; nothing was written beside the install
    assert list((tmp_path / "xdg" / "soccer-farm" / "numba").rglob("*_kernels*.nbi"))
    assert not (site / ".numba_cache").exists()
    assert list(work.iterdir()) in ([], [work / "mlruns"])  # MLflow's default artifact folder at most


@pytest.mark.slow
def test_the_wheel_installs_the_projects_packages_only(tmp_path):
    """A real wheel: its top-level names are the project's four packages (no top-level ``conf``,
    which any other project could shadow, no ``benchmarks``, run from a checkout); the
    configuration is the package data of ``orchestration.conf``."""
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", str(REPO), "-w", str(tmp_path), "--no-deps", "-q"],
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    (wheel,) = tmp_path.glob("*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert top == {"soccer", "learners", "orchestration", "hydra_plugins"}, top
    assert {"orchestration/conf/config.yaml", "orchestration/conf/protocol/paper.yaml",
            "orchestration/conf/reading/default.yaml", "orchestration/paper_reference.yaml"} <= set(names)
