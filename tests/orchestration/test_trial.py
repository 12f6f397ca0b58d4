"""One trial (paper section 4 protocol): record shape, streaming callback, determinism."""

import numpy as np
import pytest

from orchestration.config import compose, validate
from orchestration.trial import points, run_trial


def smoke(*extra):
    return validate(compose(["protocol=smoke", *extra]))


def test_points():
    assert (points(3, 1), points(2, 2), points(0, 1)) == (2, 1, 0)


def test_record_and_callback():
    cfg = smoke("learner=cmac_model")
    seen = []
    rec = run_trial(cfg, 7, seen.append)
    sched = cfg.schedule
    assert [p["games"] for p in rec["phases"]] == list(range(sched.test_every, sched.train_games + 1, sched.test_every))
    assert [p["games"] for p in seen] == [p["games"] for p in rec["phases"]]
    assert all(p["trial_key"] == rec["trial_key"] for p in seen)
    assert len(rec["train"]["goals_for"]) == sched.train_games
    for p in rec["phases"]:
        assert p["points"] == points(p["goals_for"], p["goals_against"])


def test_same_seed_same_record_and_key():
    cfg = smoke("learner=cmac_model", "opponent.pr=0.5")
    a, b = run_trial(cfg, 3), run_trial(cfg, 3)
    a.pop("wall_s"), b.pop("wall_s")
    assert a == b
    assert a["trial_key"] == cfg.trial_key(3) != cfg.trial_key(4)
    assert cfg.trial_key(3) != smoke("learner=cmac_model", "opponent.pr=0.25").trial_key(3)


def test_different_seeds_differ():
    cfg = smoke("learner=random", "opponent.pr=0.5", "protocol.t_end=2000")
    a, b = run_trial(cfg, 1), run_trial(cfg, 2)
    assert a["train"] != b["train"]


def test_team_size_three_trial():
    rec = run_trial(smoke("team.size=3", "learner=cmac_model"), 0)
    assert rec["team_size"] == 3 and rec["phases"]


@pytest.mark.parametrize("bad,key", [(["team.size=2"], "team.size"), (["opponent.pr=1.5"], "opponent.pr"),
                                     (["seeds=0"], "seeds"), (["sim.catch=nope"], "sim.catch")])
def test_validation_names_the_key(bad, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        validate(compose(bad))


def test_unknown_learner_names_allowed_values():
    with pytest.raises(ValueError, match=r"learner: 'nope' is not allowed \(allowed: .*cmac_model"):
        compose(["learner=nope"])
