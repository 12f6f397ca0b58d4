"""Every entry of the registry (learners.LEARNERS), whatever it holds: it loads, composes and
validates for both team sizes, has a schedule in every protocol, runs a short trial, and runs it
again to the same record; every setting of its schema is checked by its declared rule (a wrong
type is one line naming the key and the allowed values the field declares). A new learner gets
all of these by its registry entry alone."""


import pytest

import learners
from learners.base import LearnerConf
from orchestration.config import compose, group_options, schedule, validate
from orchestration.trial import run_trial
from tests.orchestration.test_every_key import leaves

NAMES = tuple(learners.LEARNERS)
PROTOCOLS = group_options("protocol")


def test_the_registry_and_its_derived_lists_agree():
    assert set(learners.names()) == set(NAMES) and NAMES
    assert learners.order() == tuple(n for n in NAMES if learners.entry(n).kind in ("learner", "baseline"))
    assert set(learners.scripted_teams()) == {n for n in NAMES if learners.entry(n).scripted}
    assert set(learners.baselines()) | set(learners.fact_teams()) == set(learners.scripted_teams())
    assert all(learners.entry(n).kind in learners.KINDS for n in NAMES)
    assert group_options("learner") == sorted(NAMES)  # learner=<name>: the registry, through Hydra's ConfigStore


def test_the_learners_the_report_names_are_registered_in_their_roles():
    """The claims name the paper's methods they are about, the fidelity study the learner it
    studies and the fact teams of F4: each a registry entry of that role."""
    from orchestration import claim_rules, claims, fidelity

    assert (claim_rules.CM, claim_rules.CQ, claim_rules.PIPE) == learners.paper_methods()
    named = {v for c in claims.CLAIMS for t in c.tests for k, v in t.items() if k in ("a", "b", "learner")}
    named |= {ln for c in claims.CLAIMS for t in c.tests for ln in t.get("others", ())}
    assert named == set(learners.paper_methods())
    assert fidelity.STUDIED in learners.paper_methods()
    assert {fidelity.STILL, fidelity.FORWARD} <= set(learners.fact_teams())
    assert all(learners.entry(n).title for n in learners.order())  # named in prose by the report


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("team_size", [1, 3])
def test_every_entry_loads_composes_and_validates(name, team_size):
    cls = learners.learner_class(name)
    assert issubclass(cls.Conf, LearnerConf) and cls.name == name
    cfg = compose([f"learner={name}", f"team.size={team_size}"])
    validate(cfg)
    typed = learners.settings(cfg.learner)
    assert type(typed) is cls.Conf and typed.name == name


@pytest.mark.parametrize("protocol", PROTOCOLS)
@pytest.mark.parametrize("name", NAMES)
def test_every_entry_has_a_schedule_in_every_protocol(name, protocol):
    s = schedule(compose([f"protocol={protocol}", f"learner={name}"]))
    assert s.train_games >= s.test_every >= 1 and s.train_games % s.test_every == 0, (name, protocol)


def test_the_paper_protocol_has_the_papers_schedules():
    """Paper section 4: 200 games tested every 10 (CMAC model), every 20 (CMAC-Q); PIPE 1000, every 50."""
    got = {n: tuple(schedule(compose([f"learner={n}"])).values()) for n in ("cmac_model", "cmac_q", "pipe")}
    assert got == {"cmac_model": (200, 10), "cmac_q": (200, 20), "pipe": (1000, 50)}


def record(name: str, seed: int) -> dict:
    cfg = compose([f"learner={name}", "protocol=smoke", "protocol.t_end=200", "protocol.test_games=1",
                   f"protocol.schedules.{learners.entry(name).schedule}.train_games=2",
                   f"protocol.schedules.{learners.entry(name).schedule}.test_every=1"])
    rec = run_trial(validate(cfg), seed, keep_policies="final")
    rec.pop("wall_s")
    return rec


@pytest.mark.parametrize("name", NAMES)
def test_every_entry_runs_a_trial_deterministically(name):
    a = record(name, 5)
    assert a["learner"] == name and [p["games"] for p in a["phases"]] == [1, 2] and len(a["train"]["goals_for"]
                                                                                          if isinstance(a["train"], dict) else a["train"]) >= 1
    assert record(name, 5) == a


def wrong(f) -> str:
    """A value no rule of the project allows for this field: a string that is no option."""
    return "no-such-value"


@pytest.mark.slow  # (the check itself, for every key of every learner: tests/orchestration/test_every_key.py)
@pytest.mark.parametrize("name,key,f", [pytest.param(n, k, f, id=f"{n}-{k}") for n in NAMES
                                        for k, f in leaves(learners.learner_class(n).Conf) if k != "name"])
def test_every_setting_rejects_a_wrong_value_by_its_declared_rule(name, key, f):
    assert f.metadata.get("doc") is not None and "rule" in f.metadata, f"{name}: learner.{key} has no rule"
    with pytest.raises(ValueError) as err:
        validate(compose([f"learner={name}", f"learner.{key}={wrong(f)}"]))
    msg = str(err.value)
    top = key.split(".")[0]
    assert "\n" not in msg and msg.startswith(f"learner.{key}: ") or msg.startswith(f"learner.{top}"), msg
    assert "(allowed: " in msg, msg
