"""Typed learner settings: every bad ``learner.*`` value of every learner, a wrong type,
a value out of range and an unknown choice, is one line naming the key and the allowed values,
raised by the same compose + validate the farm runs before any work; the registry's derived
lists. (Through the real entry point: tests/orchestration/test_cli.py; over the whole registry:
tests/orchestration/test_registry.py.)"""

import dataclasses

import pytest

import learners
from learners.base import LearnerConf
from orchestration.config import compose, reading_learner_keys, validate

UNIT = "a number in [0, 1]"
NUMBER = "a number"
#: learner -> dotted key -> (bad values, the key the error names, the allowed values it states).
#: Per key: a wrong type first, then values out of range / unknown choices. Hand-written: the
#: ranges below are the oracle (gamma a discount in [0, 1], epsilon a cutoff > 0, ...).
BAD = {
    "cmac_model": {
        "gamma": (["abc", "1.5", "-0.1"], "gamma", UNIT),
        "n_c": (["abc", "2.5", "1"], "n_c", "an integer >= 2"),
        "epsilon": (["abc", "0"], "epsilon", "a number > 0"),
        "u_max": (["abc", "-5", "0"], "u_max", "an integer >= 1"),
        "p_max": (["abc", "1.5"], "p_max", UNIT),
        "z_alpha": (["abc", "-1"], "z_alpha", "a number >= 0"),
        "non_pessimistic": (["maybe", "3"], "non_pessimistic", "true | false, or one per team size"),
        "non_pessimistic.team1": (["maybe", "2"], "non_pessimistic", "true | false, or one per team size"),
        "restart.enabled": (["maybe"], "restart.enabled", "true | false"),
        "restart.every": (["abc", "0"], "restart.every", "an integer >= 1"),
        "restart.no_goal_games": (["abc", "0"], "restart.no_goal_games", "an integer >= 1"),
        "restart.rule": (["nope", "1"], "restart.rule", "recent | window"),
        "ties": (["sideways"], "ties", "random | first"),
        "combine": (["median"], "combine", "mean | tried"),
        "v_untried": (["maybe"], "v_untried", "include | exclude"),
        "goal": (["own"], "goal", "terminal | bootstrap"),
        "last_step": (["skip"], "last_step", "transition | terminal | drop"),
        "q_init": (["high", "nan", "inf"], "q_init", NUMBER),
        "q_floor": (["abc", "-1e-200", "nan"], "q_floor", "a number >= 0"),
        "filters": (["hex", "[]"], "filters", ""),
    },
    "cmac_q": {
        "gamma": (["abc", "1.01"], "gamma", UNIT),
        "n_c": (["abc", "1"], "n_c", "an integer >= 2"),
        "alpha_c": (["abc", "0", "-1"], "alpha_c", "a number > 0"),
        "beta": (["abc", "-0.3"], "beta", "a number >= 0"),
        "lambda": (["abc", "1.5"], "lambda", "a number in [0, 1], or one per team size"),
        "lambda.team1": (["abc", "-0.5"], "lambda", "a number in [0, 1], or one per team size"),
        "p_max_start": (["abc", "1.5"], "p_max_start", UNIT),
        "p_max_end": (["abc", "-1"], "p_max_end", UNIT),
        "q_init": (["abc", "nan"], "q_init", NUMBER),
        "traces": (["slow"], "traces", "fast | plain"),
        "rescale_below": (["abc", "0", "1"], "rescale_below", "a number in (0, 1)"),
        "alpha_table": (["abc", "0"], "alpha_table", "an integer >= 1"),
        "filters": (["hex", "7"], "filters", ""),
    },
    "pipe": {
        "population": (["abc", "0"], "population", "an integer >= 1"),
        "p_t": (["abc", "1.5"], "p_t", UNIT),
        "epsilon": (["abc", "0"], "epsilon", "a number > 0"),
        "lr": (["abc", "0", "1.5"], "lr", "a number in (0, 1]"),
        "c_lr": (["abc", "0"], "c_lr", "a number in (0, 1]"),
        "p_el": (["abc", "1.0", "-0.1"], "p_el", "a number in [0, 1)"),
        "p_m": (["abc", "2"], "p_m", UNIT),
        "mr": (["abc", "-0.2"], "mr", UNIT),
        "t_r": (["abc", "1.3"], "t_r", UNIT),
        "t_p": (["abc", "1.000001"], "t_p", UNIT),
        "fitness_offset": (["abc", "nan"], "fitness_offset", "null | a number"),
        "random_constant.low": (["abc", "1.0"], None, None),  # type: its own key; 1.0: low < high
        "random_constant.high": (["abc", "0.0"], None, None),
        "eval.exp_clip": (["abc", "inf"], "eval.exp_clip", NUMBER),
        "eval.div_eps": (["abc", "-1e-6"], "eval.div_eps", "a number >= 0"),
        "eval.log_eps": (["abc", "-1"], "eval.log_eps", "a number >= 0"),
        "eval.value_bound": (["abc", "0"], "eval.value_bound", "a number > 0"),
        "guard.max_depth": (["abc", "-1"], "guard.max_depth", "an integer >= 0"),
        "guard.max_nodes": (["abc", "0"], "guard.max_nodes", "an integer >= 1"),
    },
}
# a bound of random_constant is checked against the other one: the type error names the key,
# the order error the pair
RANDOM_CONSTANT = {"abc": ("{key}", NUMBER), "1.0": ("random_constant", "low < high"),
                   "0.0": ("random_constant", "low < high")}


def leaf_keys(schema) -> set[str]:
    """The dotted YAML keys of a schema's settings (name excluded)."""
    out = set()
    for f in dataclasses.fields(schema):
        key = f.name[:-1] if f.name == "lambda_" else f.name
        factory = f.default_factory
        if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory):
            out |= {f"{key}.{k}" for k in leaf_keys(factory)}
        elif key != "name":
            out.add(key)
    return out


def cases():
    for learner, keys in BAD.items():
        for key, (values, named, allowed) in keys.items():
            for value in values:
                n, a = (named, allowed) if named else RANDOM_CONSTANT[value]
                yield pytest.param(learner, key, value, n.format(key=key), a, id=f"{learner}-{key}={value}")


def test_the_matrix_names_settings_its_learners_have():
    """Every key here is a setting of its learner (the hand-written ranges are an oracle for the
    paper's learners; every setting of every registered learner, these and any new one, is
    checked by its declared rule in tests/orchestration/test_registry.py); scripted teams have no
    settings."""
    for name in learners.LEARNERS:
        schema = learners.learner_class(name).Conf
        assert issubclass(schema, LearnerConf)
        if learners.entry(name).scripted:
            assert leaf_keys(schema) == set(), name
    for name in BAD:
        keys = leaf_keys(learners.learner_class(name).Conf)
        assert {k for k in BAD[name] if "." not in k or k.split(".")[0] not in ("non_pessimistic", "lambda")} \
            <= keys, name


@pytest.mark.parametrize("learner,key,value,named,allowed", list(cases()))
def test_every_bad_learner_value_is_one_line_naming_key_and_allowed(learner, key, value, named, allowed):
    with pytest.raises(ValueError) as err:
        validate(compose([f"learner={learner}", f"learner.{key}={value}"]))
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"learner.{named}: "), msg
    assert f"(allowed: {allowed}" in msg, msg


def test_the_paper_values_pass_and_are_typed():
    for name in learners.LEARNERS:
        cfg = compose([f"learner={name}"])
        validate(cfg)
        s = learners.settings(cfg.learner)
        assert type(s) is learners.learner_class(name).Conf and s.name == name
    q = learners.settings(compose(["learner=cmac_q"]).learner)
    assert (q.gamma, q.alpha_c, q.beta, q.lambda_, q.p_max_start, q.p_max_end) == \
        (0.98, 1.0, 0.3, {"team1": 0.8, "team3": 0.5}, 0.7, 1.0)
    m = learners.settings(compose(["learner=cmac_model", "learner.gamma=1"]).learner)
    assert m.gamma == 1.0 and isinstance(m.gamma, float) and m.restart.every == 5 and m.u_max == 1000


@pytest.mark.parametrize("learner,override", [
    ("cmac_model", "learner.traces=fast"),      # a CMAC-Q key
    ("cmac_q", "+learner.u_max=10"),            # a CMAC-model key, added explicitly
    ("pipe", "learner.n_c=10"),
    ("random", "+learner.gamma=0.9"),           # scripted teams have no settings of their own
    ("cmac_model", "learner.restart.often=1"),
])
def test_a_key_the_learner_lacks_is_one_line(learner, override):
    key = override.lstrip("+").partition("=")[0]
    with pytest.raises(ValueError) as err:
        validate(compose([f"learner={learner}", override]))
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{key}: ") and "allowed: " in msg, msg


def test_a_reading_setting_a_key_the_learner_lacks():
    assert reading_learner_keys("paper_fit") == ("n_c",)
    assert set(reading_learner_keys("combo_tried_exclude_nonpess")) == \
        {"combine", "v_untried", "non_pessimistic", "non_pessimistic.team1"}
    for learner, reading in (("pipe", "paper_fit"), ("cmac_q", "nonpess"), ("pipe", "no_restart")):
        with pytest.raises(ValueError) as err:
            validate(compose([f"learner={learner}", f"reading={reading}"]))
        msg = str(err.value)
        assert "\n" not in msg and f"reading {reading!r}" in msg and msg.startswith("learner."), msg
    validate(compose(["learner=cmac_q", "reading=nc10"]))  # CMAC-Q has n_c: the reading applies


@pytest.mark.parametrize("team", learners.scripted_teams())
def test_scripted_teams_take_a_readings_sim_keys_and_ignore_its_learner_keys(team):
    for reading in ("paper_fit", "combo_tried_exclude_nonpess", "optimistic_polar", "sim_steal"):
        cfg = compose([f"learner={team}", f"reading={reading}"])
        validate(cfg)
        assert learners.settings(cfg.learner) == LearnerConf(name=team)
    assert compose([f"learner={team}", "reading=sim_steal"]).sim.steal_on_touch is True


def test_unknown_learner_and_missing_schedule_are_one_line():
    with pytest.raises(ValueError, match=r"^learner: 'nope' is not allowed \(allowed: cmac_model \| cmac_q"):
        learners.entry("nope")
    with pytest.raises(ValueError, match=r"^protocol\.schedules\.pipe: missing in protocol 'paper'.*allowed: "):
        validate(compose(["learner=pipe", "~protocol.schedules.pipe"]))


def test_the_registry_is_light():
    """The report and the MLflow code may ask the registry for names and roles: importing it loads
    no learner, no simulator and no numba."""
    import subprocess
    import sys

    code = ("import sys, learners\nlearners.order(), learners.entry('pipe')\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('learners', 'soccer', 'numba')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert res.stdout.strip() == "['learners']"
