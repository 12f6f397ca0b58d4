"""Every key of every section, walked from the schemas (not from a hand list): a wrong value is
one line naming the key and its allowed values. Fast: the check itself
(:func:`soccer.schema.check`) on a composed configuration with one value replaced; slow: the
same through Hydra's composition and :func:`orchestration.config.validate`, as a plain value
and as each of Hydra's sweep forms (``a,b``, ``choice(...)``, ``range(...)``) expanded as the
farm's launcher expands them. (The command line's exit 2 and nothing written:
tests/orchestration/test_cli.py.)"""

import copy
import dataclasses
import re

import pytest
from omegaconf import OmegaConf

import learners
from orchestration.config import Config, compose, override_values, parse_overrides, validate
from soccer import schema

WRONG = "no-such-value"  # no rule of the project allows it where a rule restricts a string
#: sections checked by their own schema elsewhere: each learner's (learners.settings; below)
OWN_SCHEMA = {"learner"}


def leaves(cls, prefix=""):
    """(dotted YAML key, field) of every setting of ``cls``, sections walked."""
    for f in dataclasses.fields(cls):
        key = f"{prefix}{schema.key_name(f.name)}"
        sub = f.default_factory if f.default_factory is not dataclasses.MISSING else None
        if sub is not None and dataclasses.is_dataclass(sub):
            yield from leaves(sub, f"{key}.")
        else:
            yield key, f


def restricts(f) -> bool:
    """A string is not always allowed (a free text setting allows any)."""
    return f.metadata["rule"].text not in ("a string", "null | a string")


def wrong_value(f):
    """A value the field's rule rejects: a string no option is, or an empty list where a string
    or a list of them is allowed."""
    return [] if "or a list of them" in f.metadata["rule"].text else WRONG


TOP = [(k, f) for k, f in leaves(Config) if k.split(".")[0] not in OWN_SCHEMA and restricts(f)]
LEARNER = [(n, k, f) for n in learners.names("learner") for k, f in leaves(learners.learner_class(n).Conf)
           if k != "name"]


def with_value(data: dict, key: str, value) -> dict:
    node = data
    parts = key.split(".")
    for p in parts[:-1]:
        node = node[p]
    node[parts[-1]] = value
    return data


def one_line(err, key: str) -> None:
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{key}: ") and "(allowed: " in msg, msg


@pytest.fixture(scope="module")
def base():
    cfg = compose(["protocol=smoke"])
    data = OmegaConf.to_container(cfg, resolve=True)
    data.pop("hydra", None)
    return data


def test_the_walk_covers_every_section():
    sections = {k.split(".")[0] for k, _ in TOP}
    assert {"sim", "opponent", "team", "protocol", "mlflow", "ray", "report", "replay", "stage", "seeds"} <= sections
    assert len(LEARNER) > 40 and all("rule" in f.metadata for _, _, f in LEARNER)


@pytest.mark.parametrize("key,f", [pytest.param(k, f, id=k) for k, f in TOP])
def test_every_key_rejects_a_wrong_value_in_one_line(base, key, f):
    with pytest.raises(ValueError) as err:
        schema.check(Config, with_value(copy.deepcopy(base), key, wrong_value(f)))
    one_line(err, key)


@pytest.mark.parametrize("name,key,f", [pytest.param(n, k, f, id=f"{n}-{k}") for n, k, f in LEARNER])
def test_every_learner_key_rejects_a_wrong_value_in_one_line(name, key, f):
    defaults = dataclasses.asdict(learners.learner_class(name).Conf())
    data = with_value({schema.key_name(k): v for k, v in defaults.items()}, key, WRONG)
    with pytest.raises(ValueError) as err:
        learners.settings(OmegaConf.create(data))
    top = key.split(".")[0]
    msg = str(err.value)
    assert "\n" not in msg and (msg.startswith(f"learner.{key}: ") or msg.startswith(f"learner.{top}")), msg
    assert "(allowed: " in msg, msg


def jobs(override: str) -> list[list[str]]:
    """The jobs' overrides a sweep ``override`` expands to, as the farm's sweeper writes them."""
    (ov,) = parse_overrides([override])
    return [[f"{ov.key_or_group}={v}"] for v in override_values(ov)]


SWEEPS = ["{key}=0.5,{wrong}", "{key}=choice(0.5,{wrong})"]


@pytest.mark.slow
@pytest.mark.parametrize("key,f", [pytest.param(k, f, id=k) for k, f in TOP if wrong_value(f) == WRONG])
def test_every_key_through_composition_plain_and_swept(key, f):
    for form in ["{key}={wrong}", *SWEEPS]:
        bad = [job for job in jobs(form.format(key=key, wrong=WRONG)) if WRONG in job[0]]
        assert len(bad) == 1, form
        with pytest.raises(ValueError) as err:
            validate(compose(["protocol=smoke", *bad[0]]))
        one_line(err, key)


#: a rule bounded below by 0 or more: range(-3,0) sweeps -3, -2, -1, each out of it
BOUNDED = re.compile(r"^(a number (in [\[(]|>=? )|an integer >= )\d")


@pytest.mark.slow
@pytest.mark.parametrize("key", [k for k, f in TOP if BOUNDED.match(f.metadata["rule"].text)])
def test_a_range_sweep_out_of_bounds_names_the_key_for_each_job(key):
    errors = []
    for job in jobs(f"{key}=range(-3,0)"):
        with pytest.raises(ValueError) as err:
            validate(compose(["protocol=smoke", *job]))
        one_line(err, key)
        errors.append(job)
    assert len(errors) == 3
