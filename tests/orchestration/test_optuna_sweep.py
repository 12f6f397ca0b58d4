"""Hydra's Optuna sweeper drives the farm: each batch of sampled configurations goes through the
farm's launcher (one Ray queue, every trial into MLflow), and each job's value (mean final
points) reaches the study, which writes its best parameters."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mlflow.tracking import MlflowClient

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_optuna_searches_a_learner_setting_through_the_farm(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    sweeps = tmp_path / "sweeps"
    res = subprocess.run(
        [sys.executable, str(REPO / "launch.py"), "-m", "hydra/sweeper=optuna", "hydra.sweeper.n_trials=3",
         "hydra.sweeper.n_jobs=1", "hydra.sweeper.direction=maximize", "hydra.sweeper.sampler.seed=0",
         "learner.gamma=interval(0.9,0.99)", "learner=cmac_model", "protocol=smoke", "opponent.pr=1", "seeds=2",
         f"mlflow.tracking_uri={uri}", "mlflow.experiment=optuna", f"hydra.sweep.dir={sweeps}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    best = yaml.safe_load((sweeps / "optimization_results.yaml").read_text())
    assert 0.9 <= best["best_params"]["learner.gamma"] <= 0.99
    assert 0.0 <= best["best_value"] <= 2.0
    # every sampled configuration's trials went through the farm into MLflow
    c = MlflowClient(uri)
    exp = c.get_experiment_by_name("optuna")
    trials = c.search_runs([exp.experiment_id], "tags.kind = 'trial' and attributes.status = 'FINISHED'")
    gammas = {r.data.params.get("learner.gamma") for r in trials}
    assert len(trials) == 3 * 2 and len(gammas) == 3
    parents = c.search_runs([exp.experiment_id], "tags.kind = 'config'")
    assert len(parents) == 3


def test_an_interval_needs_a_sampling_sweeper(tmp_path):
    res = subprocess.run([sys.executable, str(REPO / "launch.py"), "-m", "learner.gamma=interval(0.9,0.99)",
                          "protocol=smoke", f"mlflow.tracking_uri=sqlite:///{tmp_path}/m.db"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "learner.gamma" in lines[0], res.stderr
    assert not (tmp_path / "m.db").exists()
