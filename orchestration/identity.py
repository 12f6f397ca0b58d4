"""A trial's identity: the behaviour version and the trial key (docs/reading.md §4.2-4.4).

What a (configuration, seed) pair is called, apart from how it is computed: the MLflow writer,
the farm's driver and the report read these names without importing numba, the simulator or
any learner (``tests/orchestration/test_identity.py`` keeps it so).
"""

from __future__ import annotations

import hashlib
import json

from omegaconf import DictConfig, OmegaConf

import learners  # the registry only (no learner module, no numba)

# The version of what a trial computes. Bump it in the commit that changes the record some
# (configuration, seed) produces (a simulator rule, a learner's arithmetic, a stream's draws):
# resume then reruns the trials finished under an older version, and the report prefers the
# newer record of a trial. tests/orchestration/test_behaviour.py fails when the short trials it
# fingerprints change (a change elsewhere is the author's to notice).
BEHAVIOUR = 1


# Settings added after trials were stored, at the value that computes exactly what the code did
# before they existed: at that value they are left out of the trial key, so adding such a
# setting does not orphan every stored trial of its learner (any other value enters the key and
# names a new trial). tests/orchestration/test_identity.py pins a stored trial's key.
NEUTRAL = {("learner", "q_floor"): 0.0,
           # PIPE's departures (learners.pipe): off, each computes what PIPE computed without it
           ("learner", "action"): "softmax", ("learner", "inv_temp"): 1.0, ("learner", "greediness"): False,
           ("learner", "fitness_games"): 1, ("learner", "elitist_replay"): False}


def trial_config(cfg: DictConfig) -> dict:
    """The part of the configuration that names a trial's result (no stage/mlflow/ray).

    The protocol enters with the one schedule this learner trains by (its registry entry's), not
    the whole ``protocol.schedules`` table, so adding a learner or a schedule changes no other
    learner's keys. The reading's name enters too: two readings whose overrides resolve to the
    same configuration are still two experiments, and neither may skip the other's trials."""
    c = OmegaConf.to_container(cfg, resolve=True)
    protocol = dict(c["protocol"])
    schedules = protocol.pop("schedules", None) or {}
    protocol["schedule"] = schedules.get(learners.entry(c["learner"]["name"]).schedule)
    out = {k: dict(c[k]) for k in ("sim", "learner", "opponent", "team")}
    for (section, key), neutral in NEUTRAL.items():
        if key in out[section] and out[section][key] == neutral:
            del out[section][key]
    out.update(protocol=protocol, reading=c.get("reading", "default"))
    return out


def identity(cfg: DictConfig) -> str:
    """:func:`trial_config` as canonical JSON (sorted keys): what a trial key hashes besides the
    seed, computed once per configuration (a trial spec holds it)."""
    return json.dumps(trial_config(cfg), sort_keys=True)


def key_of(config_json: str, seed: int) -> str:
    """The trial key of the configuration whose :func:`identity` is ``config_json`` and ``seed``.
    The hashed text is ``json.dumps({"config": config, "seed": seed}, sort_keys=True)`` written
    out ("config" sorts before "seed"), so stored trials keep their keys."""
    blob = f'{{"config": {config_json}, "seed": {int(seed)}}}'
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def trial_key(cfg: DictConfig, seed: int) -> str:
    """A hash of the resolved configuration and the seed (docs/reading.md §4.2): 16 hex digits."""
    return key_of(identity(cfg), seed)
