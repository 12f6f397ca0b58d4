"""A trial's identity: the behaviour version and the trial key (SPEC section 5, "Resume").

What a (configuration, seed) pair is called, apart from how it is computed: the MLflow writer,
the farm's driver and the report read these names without importing numba, the simulator or
any learner (``tests/orchestration/test_identity.py`` keeps it so).
"""

from __future__ import annotations

import hashlib
import json

from omegaconf import DictConfig, OmegaConf

# The version of what a trial computes. Bump it in the commit that changes the record some
# (configuration, seed) produces (a simulator rule, a learner's arithmetic, a stream's draws):
# resume then reruns the trials finished under an older version, and the report prefers the
# newer record of a trial. tests/orchestration/test_behaviour.py fails when the short trials it
# fingerprints change (a change elsewhere is the author's to notice).
BEHAVIOUR = 1


def trial_config(cfg: DictConfig) -> dict:
    """The part of the configuration that determines a trial's result (no stage/mlflow/ray)."""
    c = OmegaConf.to_container(cfg, resolve=True)
    return {k: c[k] for k in ("sim", "learner", "opponent", "team", "protocol")}


def trial_key(cfg: DictConfig, seed: int) -> str:
    """A hash of the resolved configuration and the seed (SPEC section 5): 16 hex digits."""
    blob = json.dumps({"config": trial_config(cfg), "seed": int(seed)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
