"""The trial's identity (orchestration.identity) and the light modules: the MLflow writer, the
farm's driver, the report and the fidelity table import neither numba nor any learner or
simulator module; tracking and replay import each other in one direction only."""

import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from omegaconf import OmegaConf

from orchestration import identity
from orchestration.config import compose, validate

REPO = Path(__file__).resolve().parents[2]
LIGHT = ("orchestration.identity", "orchestration.tracking", "orchestration.statistics", "orchestration.collect",
         "orchestration.tables", "orchestration.figures", "orchestration.report", "orchestration.fidelity",
         "orchestration.farm", "orchestration.inbox")
# the learners package itself is the registry (light); its learner modules are not
HEAVY = ("numba", "soccer", "learners.base", "learners.filters", "learners.cmac_model", "learners.cmac_q", "learners.pipe",
         "learners.scripted", "orchestration.trial", "orchestration.replay")


def imported_after(modules: tuple[str, ...]) -> set[str]:
    """The top-level packages and orchestration modules a fresh interpreter has loaded after
    importing ``modules``."""
    code = (f"import sys\nimport {', '.join(modules)}\n"
            "print('\\n'.join(sorted(sys.modules)))")
    res = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120, check=True)
    return set(res.stdout.split())


def test_the_stage_and_tracking_modules_are_light():
    loaded = imported_after(LIGHT)
    assert not {m for m in HEAVY if m in loaded}, sorted(m for m in HEAVY if m in loaded)


@pytest.mark.parametrize("module", LIGHT)
def test_each_light_module_alone(module):
    loaded = imported_after((module,))
    assert not {m for m in HEAVY if m in loaded}, sorted(m for m in HEAVY if m in loaded)


def test_tracking_does_not_import_replay_and_replay_uses_its_names():
    assert "orchestration.replay" not in imported_after(("orchestration.tracking",))
    from orchestration import replay, tracking

    assert replay.policy_artifact is tracking.policy_artifact
    assert tracking.policy_artifact(None) == "policy_final.npz" and tracking.policy_artifact(40) == "policy_phase_00040.npz"


def test_the_key_is_the_result_determining_config_and_the_seed():
    base = compose(["protocol=smoke"])
    key = identity.trial_key(base, 0)
    assert len(key) == 16 and int(key, 16) >= 0
    assert identity.trial_key(compose(["protocol=smoke"]), 0) == key  # the same configuration: the same key
    assert identity.trial_key(base, 1) != key
    assert identity.trial_key(compose(["protocol=smoke", "opponent.pr=0.5"]), 0) != key
    assert identity.trial_key(compose(["protocol=smoke", "sim.goal_width=0.6"]), 0) != key
    # where results go and how the stage runs are not part of a trial
    for other in ("mlflow.experiment=elsewhere", "stage=report", "ray.num_cpus=1", "report.seed=3", "seeds=9"):
        assert identity.trial_key(compose(["protocol=smoke", other]), 0) == key, other
    assert set(identity.trial_config(base)) == {"sim", "learner", "opponent", "team", "protocol", "reading"}


def test_readings_with_the_same_overrides_do_not_share_trials():
    """paper_fit is nc10 under another name: the same resolved learner, two experiments."""
    nc10, fit = compose(["protocol=smoke", "reading=nc10"]), compose(["protocol=smoke", "reading=paper_fit"])
    assert OmegaConf.to_container(nc10.learner) == OmegaConf.to_container(fit.learner)
    assert identity.trial_key(nc10, 0) != identity.trial_key(fit, 0)
    assert identity.trial_key(nc10, 0) != identity.trial_key(compose(["protocol=smoke"]), 0)


def test_the_key_holds_the_learners_own_schedule_only():
    """Another learner's schedule is not part of a trial: changing it keeps the key; changing the
    learner's own changes it."""
    base = compose(["protocol=smoke", "learner=cmac_q"])
    key = identity.trial_key(base, 0)
    assert identity.trial_config(base)["protocol"]["schedule"] == {"train_games": 4, "test_every": 2}
    assert identity.trial_key(compose(["protocol=smoke", "learner=cmac_q", "protocol.schedules.pipe.train_games=30"]), 0) == key
    assert identity.trial_key(compose(["protocol=smoke", "learner=cmac_q", "protocol.schedules.cmac_q.train_games=6"]), 0) != key


@pytest.mark.parametrize("overrides, seed, stored", [
    (["learner=cmac_model", "opponent.pr=0", "team.size=1"], 0, "914f5fdad82e1a3a"),
    (["learner=cmac_model", "reading=joint", "opponent.pr=1", "team.size=3"], 0, "3ae9ed41fd966fcb"),
])
def test_stored_trials_keep_their_keys(overrides, seed, stored):
    """Keys of trials published in docs/paper/results.csv (paper protocol): a setting added since
    (``learner.q_floor``) at its neutral value leaves them as they were; any other value names a
    new trial."""
    cfg = compose(overrides)
    assert identity.trial_key(cfg, seed) == stored
    spec = validate(cfg)  # the key a sweep gives the trial: the checked spec's, also after the trip to a worker
    assert spec.trial_key(seed) == pickle.loads(pickle.dumps(spec)).trial_key(seed) == stored
    assert "q_floor" not in identity.trial_config(cfg)["learner"] and cfg.learner.q_floor == 0.0
    floored = compose(overrides + ["learner.q_floor=1e-200"])
    assert identity.trial_key(floored, seed) != stored
    assert identity.trial_config(floored)["learner"]["q_floor"] == 1e-200


@pytest.mark.parametrize("setting, departure", [
    ("action", "argmax"), ("inv_temp", 3.0), ("greediness", True), ("fitness_games", 3), ("elitist_replay", True)])
def test_stored_pipe_trials_keep_their_keys(setting, departure):
    """A published PIPE trial (docs/paper/results.csv: pipe, default, Pr 0, 1 player, seed 0) keeps
    its key with PIPE's departures off; each one on names a new trial."""
    cfg = compose(["learner=pipe", "opponent.pr=0", "team.size=1"])
    assert identity.trial_key(cfg, 0) == validate(cfg).trial_key(0) == "cc247589fda2058e"
    assert setting not in identity.trial_config(cfg)["learner"]
    changed = compose(["learner=pipe", "opponent.pr=0", "team.size=1", f"learner.{setting}={departure}"])
    assert identity.trial_key(changed, 0) != "cc247589fda2058e"
