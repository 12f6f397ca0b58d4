"""The trials' behaviour version (orchestration.identity.BEHAVIOUR) moves with what they compute.

Each fingerprint hashes one short trial's whole record (test phases, training goals) and its
final policy arrays. A code change that alters any of them must bump ``BEHAVIOUR`` (so resume
reruns the trials finished by the older code, and the report prefers the newer records) and
record the new fingerprints here under the new version. A change that should not alter
results (a speed-up, a refactor) must leave them as they are. The fingerprints see only what
these trials run (the smoke protocol, the default reading and opponent): a change confined to
another reading or a later game passes unseen, so the bump stays the author's duty. They hash
floats bit for bit, as trials are on any worker (docs/reading.md §1.9).

The learners covered are the registry's (its learners and baselines); the table only records
their hashes. A registered learner without recorded fingerprints is skipped with the values to
record (``-ra`` lists it); a recorded one the registry no longer has fails."""

import hashlib
import json
import platform

import numpy as np
import pytest

import learners
from learners.base import unpack_policy
from orchestration.config import compose, validate
from orchestration.identity import BEHAVIOUR
from orchestration.trial import run_trial

LEARNERS = learners.order()  # every learner and the baseline (registry; fact teams: scripted)
TEAM_SIZES = (1, 3)

# (BEHAVIOUR, machine architecture) -> "learner/team size" -> fingerprint of seed 3. Per
# architecture: another CPU's maths library may round a sin or an exp differently in the last
# bit, and a game diverges from there (the same architecture gives the same bits: docs/reading.md §1.9).
FINGERPRINTS = {
    (1, "x86_64"): {"cmac_model/1": "0d81a9bd7c47ba2e", "cmac_model/3": "ac2d3f174d5d7ddf",
                    "cmac_q/1": "4f66d0b33cf419bd", "cmac_q/3": "b0892dee98fbefba",
                    "pipe/1": "5d8a5cafae86c75c", "pipe/3": "41dace4ba1a726e2",
                    "random/1": "7e501b7372a2d4ab", "random/3": "74f390b584ee0ccd"},
}


def fingerprint(learner: str, team: int, t_end: int = 1000) -> str:
    cfg = compose(["protocol=smoke", f"protocol.t_end={t_end}", f"learner={learner}", f"team.size={team}"])
    record = run_trial(validate(cfg), 3, keep_policies="final")
    h = hashlib.sha256(json.dumps({"phases": record["phases"], "train": record["train"],
                                   "restarts": record["restarts"]}, sort_keys=True).encode())
    for name, arr in sorted(unpack_policy(record["policies"]["final"]).items()):
        arr = np.ascontiguousarray(arr)
        h.update(f"{name}{arr.dtype.str}{arr.shape}".encode())
        h.update(arr.tobytes())
    return h.hexdigest()[:16]


def recorded() -> dict[str, str]:
    """This architecture's fingerprints of the present behaviour version (skip or fail, saying
    what to record, where there are none)."""
    arch = platform.machine()
    if not any(a == arch for _, a in FINGERPRINTS):
        pytest.skip(f"no fingerprints recorded for {arch} yet: record FINGERPRINTS[({BEHAVIOUR}, {arch!r})]")
    assert (BEHAVIOUR, arch) in FINGERPRINTS, f"record FINGERPRINTS[({BEHAVIOUR}, {arch!r})]"
    return FINGERPRINTS[(BEHAVIOUR, arch)]


@pytest.mark.parametrize("learner", LEARNERS)
def test_fingerprints_match_the_behaviour_version(learner):
    table, arch = recorded(), platform.machine()
    got = {f"{learner}/{team}": fingerprint(learner, team) for team in TEAM_SIZES}
    if not any(k in table for k in got):
        pytest.skip(f"learner {learner!r} has no recorded fingerprints: record "
                    + ", ".join(f"FINGERPRINTS[({BEHAVIOUR}, {arch!r})][{k!r}] = {v!r}" for k, v in got.items()))
    assert got == {k: table.get(k) for k in got}, (
        f"learner {learner!r}: trial results changed: if intended, bump orchestration.identity.BEHAVIOUR and record "
        f"FINGERPRINTS[({BEHAVIOUR} + 1, {arch!r})] (these: {got}); if not, the change broke determinism or a method")


def test_every_recorded_fingerprint_is_of_a_registered_learner():
    stale = sorted({k.split("/")[0] for k in recorded()} - set(LEARNERS))
    assert not stale, f"fingerprints recorded for {', '.join(stale)}, which the registry no longer has: remove them"


@pytest.mark.parametrize("learner", LEARNERS)
def test_fingerprint_sees_longer_games(learner):
    """The fingerprint is sensitive: 10% longer games change it (one step more need not: the
    CMAC model does not learn from a game's last step by default)."""
    assert fingerprint(learner, 1) != fingerprint(learner, 1, t_end=1100)
