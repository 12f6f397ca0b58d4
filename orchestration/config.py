"""Configuration: dataclass schemas registered in Hydra's ConfigStore, composition, and the
checks that turn bad input into one clear line (docs/reading.md §5.3).

The values live in ``conf/``; the schemas here give them types (``learner.*``: each learner's
own schema, :mod:`learners.base`). Every bad value, type or key, from the command line or a
sweep (Hydra's ``a,b``, ``choice``, ``range``, ``glob``), raises ValueError with one line naming
the key and the allowed values, before any work starts.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Dict, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from soccer.config import CONF_DIR, SimConf, check_pr, check_team_size, validate_sim

STAGES = ("run", "report", "replay", "fidelity", "export")
POLICY_KEEP = ("final", "every_phase", "none")
#: the config groups of conf/ a command line chooses from
GROUPS = ("learner", "protocol", "team", "opponent", "sim", "reading")


@dataclass
class ScheduleConf:
    train_games: int = MISSING
    test_every: int = MISSING


@dataclass
class ProtocolConf:
    name: str = MISSING
    seeds: int = MISSING
    test_games: int = MISSING
    t_end: Optional[int] = None
    test_at_start: bool = False
    #: schedule name -> training games and test interval; a learner's schedule is named by its
    #: registry entry (learners.LEARNERS)
    schedules: Dict[str, ScheduleConf] = field(default_factory=dict)


@dataclass
class OpponentConf:
    pr: float = MISSING


@dataclass
class TeamConf:
    size: int = MISSING


@dataclass
class MlflowConf:
    tracking_uri: str = MISSING
    experiment: str = MISSING
    policies: str = MISSING
    flush_s: float = MISSING


@dataclass
class ReplayConf:
    run_id: Optional[str] = None
    phase: Optional[int] = None
    games: int = MISSING
    seed: int = MISSING
    frame_every: int = MISSING
    fps: int = MISSING
    dir: str = MISSING


@dataclass
class ReportConf:
    dir: str = MISSING
    seed: int = MISSING
    bootstrap: int = MISSING
    replay: bool = MISSING
    reading: Any = MISSING  # a reading, or a list of them shown side by side
    results: Optional[str] = None  # a results CSV (stage=export's) to build from instead of MLflow


@dataclass
class ExportConf:
    path: str = MISSING  # the CSV file stage=export writes


@dataclass
class RayConf:
    address: Optional[str] = None
    num_cpus: Optional[int] = None
    object_store_mb: int = MISSING
    max_retries: int = MISSING
    poll_s: float = MISSING


@dataclass
class Config:
    sim: SimConf = field(default_factory=SimConf)
    learner: Any = MISSING
    opponent: OpponentConf = field(default_factory=OpponentConf)
    team: TeamConf = field(default_factory=TeamConf)
    protocol: ProtocolConf = field(default_factory=ProtocolConf)
    stage: str = "run"
    reading: str = "default"
    seeds: int = MISSING
    seed_base: int = 0
    mlflow: MlflowConf = field(default_factory=MlflowConf)
    report: ReportConf = field(default_factory=ReportConf)
    replay: ReplayConf = field(default_factory=ReplayConf)
    export: ExportConf = field(default_factory=ExportConf)
    ray: RayConf = field(default_factory=RayConf)


def register() -> None:
    ConfigStore.instance().store(name="config_schema", node=Config)


register()


def group_options(group: str) -> list[str]:
    """The options of a config group (the YAML files under conf/<group>/)."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


class _GroupOptions:
    """What Hydra's override parser asks a config loader for ``glob(...)`` over a group."""

    def get_group_options(self, group: str, results_filter: Any = None) -> list[str]:
        return group_options(group)


def parse_overrides(overrides: list[str]) -> list:
    """``overrides`` parsed by Hydra's own grammar (hydra.core.override_parser): a list of
    ``Override`` (sweeps: ``a,b``, ``choice(...)``, ``range(...)``, ``glob(...)``)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    parser = OverridesParser.create(config_loader=_GroupOptions())  # type: ignore[arg-type]
    parsed = []
    for ov in overrides:
        try:
            parsed += parser.parse_overrides([ov])
        except HydraException as exc:
            key = ov.partition("=")[0].lstrip("+~") or ov
            reason = " ".join(str(exc).split("\n")[0].split())
            raise ValueError(f"{key}: {ov!r} is not an override Hydra can read ({reason})") from None
    return parsed


def override_values(ov) -> list[str]:
    """The values an override sets, as Hydra writes them for a job (``key=value``): one, or every
    value of a sweep. ValueError for a sweep the farm cannot enumerate (an interval)."""
    if not ov.is_sweep_override():
        return [ov.get_value_element_as_str()]
    key, text = ov.key_or_group, ov.get_value_string()
    if not ov.is_discrete_sweep():
        raise ValueError(f"{key}: {text!r} is not allowed "
                         f"(allowed: a value, or a sweep a,b | choice(...) | range(...) | glob(...))")
    glob = ov.value_type is not None and ov.value_type.name == "GLOB_CHOICE_SWEEP"
    if glob and key not in GROUPS:
        raise ValueError(f"{key}: {text!r} is not allowed (allowed: glob(...) over a config group: "
                         f"{' | '.join(GROUPS)})")
    values = list(ov.sweep_string_iterator())
    if not values:
        allowed = " | ".join(group_options(key)) if glob else "a sweep of at least one value"
        raise ValueError(f"{key}: {text!r} gives no value (allowed: {allowed})")
    return values


def check_group_overrides(overrides: list[str], multirun: bool = True) -> None:
    """Reject, before Hydra composes, an unparsable override, an unknown choice of a config group
    (every value of a sweep checked) and, without ``multirun``, a sweep (one line each)."""
    for ov in parse_overrides(list(overrides)):
        if ov.is_sweep_override() and not multirun:
            raise ValueError(f"{ov.key_or_group}: {ov.get_value_string()!r} is a sweep "
                             f"(allowed: one value; add -m to run a sweep)")
        override_values(ov)  # an interval, an empty sweep
        if ov.key_or_group in GROUPS and not ov.is_delete():
            check_group_values(ov)


def check_group_values(ov) -> None:
    """Every value of a config group override (one, or each of a sweep) must be an option, and a
    string: Hydra reads ``team=3`` as the number 3, which it cannot look up."""
    from hydra.core.override_parser.types import QuotedString

    key = ov.key_or_group
    options = group_options(key)
    for item in (ov.sweep_iterator() if ov.is_sweep_override() else [ov.value()]):
        value = item.text if isinstance(item, QuotedString) else item
        if str(value) not in options:
            raise ValueError(f"{key}: {value!r} is not allowed (allowed: {' | '.join(options)})")
        if not isinstance(value, str):
            hint = f"; or {key}.size={value}" if key == "team" else ""
            raise ValueError(f"{key}: {value!r} is a number, not an option name (allowed: "
                             f"{key}='\"{value}\"'{hint})")


def compose(overrides: list[str] | None = None) -> DictConfig:
    """The resolved configuration for command-line style ``overrides`` (no sweeps), as Hydra
    composes it for a run. ValueError: one line naming the key (a bad value, type or key)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    overrides = list(overrides or [])
    check_group_overrides(overrides, multirun=False)
    try:
        with initialize_config_module(config_module="conf", version_base="1.3"):
            return hydra_compose(config_name="config", overrides=overrides)
    except Exception as exc:  # Hydra's and OmegaConf's multi-line errors
        raise ValueError(composition_error(exc, overrides)) from None


#: OmegaConf's names of the types it converts to, as the allowed values of a key
_TYPE_WORDS = {"Integer": "an integer", "Float": "a number", "String": "a string", "Boolean": "true | false"}


def composition_error(exc: BaseException, overrides: list[str], compose_fn=None) -> str:
    """One line for an error Hydra raised composing ``overrides``: the key, the value and the
    allowed values where OmegaConf names them (a wrong type, an unknown key). ``compose_fn``
    (overrides -> config; default :func:`compose`) composes the configuration without the
    offending key, to list the keys beside it."""
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException, ValidationError

    cause: BaseException | None = exc
    while cause is not None and not (isinstance(cause, OmegaConfBaseException) and cause.full_key):
        cause = cause.__cause__  # Hydra raises its errors from OmegaConf's
    if cause is None:
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        return lines[0] if lines else type(exc).__name__
    key = str(cause.full_key)
    if isinstance(cause, (ConfigAttributeError, ConfigKeyError)):
        return f"{key}: {_unknown_key(key, overrides, compose_fn or compose)}"
    msg = str(getattr(cause, "msg", cause))
    if isinstance(cause, ValidationError):
        word = re.search(r"converted to (\w+)|not a valid (bool)", msg)
        if word:
            allowed = _TYPE_WORDS.get(word.group(1) or "Boolean", word.group(1))
            return f"{key}: {cause.value!r} is not allowed (allowed: {allowed})"
    return f"{key}: {msg.splitlines()[0]}"


def _unknown_key(key: str, overrides: list[str], compose_fn) -> str:
    """``no such key (allowed: ...)``: the keys beside ``key`` in the configuration composed
    without the overrides that set it."""
    parent, _, _ = key.rpartition(".")
    name = (lambda ov: ov.partition("=")[0].lstrip("+~"))
    rest = [ov for ov in overrides if name(ov) != key and not name(ov).startswith(f"{key}.")]
    node = None
    if len(rest) < len(overrides):  # else the key comes from a conf file: no composition to compare
        try:
            cfg = compose_fn(rest)
            node = OmegaConf.select(cfg, parent) if parent else cfg
        except Exception:
            pass
    if not isinstance(node, DictConfig):
        return "no such key"
    keys = [str(k) for k in node if not (parent == "" and k == "hydra")]
    where = f"learner {cfg.learner.name!r} has no such setting" if key.startswith("learner.") else "no such key"
    return f"{where} (allowed: {', '.join(keys)})"


def reading_learner_keys(reading: str) -> tuple[str, ...]:
    """The dotted ``learner.*`` keys (every prefix) that ``conf/reading/<reading>.yaml`` sets."""
    path = CONF_DIR / "reading" / f"{reading}.yaml"
    if not path.is_file():
        return ()
    node = OmegaConf.load(path).get("learner") or {}
    keys: list[str] = []

    def walk(d, prefix: str) -> None:
        for k, v in d.items():
            keys.append(f"{prefix}{k}")
            if isinstance(v, DictConfig):
                walk(v, f"{prefix}{k}.")

    walk(node, "")
    return tuple(keys)


def validate(cfg: DictConfig) -> None:
    """Raise ValueError with one line naming the key and the allowed values."""
    from learners import entry, settings

    if cfg.stage not in STAGES:
        raise ValueError(f"stage: {cfg.stage!r} is not allowed (allowed: {' | '.join(STAGES)})")
    entry(cfg.learner.name)
    if cfg.mlflow.policies not in POLICY_KEEP:
        raise ValueError(f"mlflow.policies: {cfg.mlflow.policies!r} is not allowed (allowed: {' | '.join(POLICY_KEEP)})")
    for key, value in (("mlflow.flush_s", cfg.mlflow.flush_s), ("ray.poll_s", cfg.ray.poll_s)):
        if not value > 0:
            raise ValueError(f"{key}: {value!r} is not allowed (allowed: a number of seconds > 0)")
    check_team_size(cfg.team.size)
    check_pr(cfg.opponent.pr)
    settings(cfg.learner, str(cfg.reading), reading_learner_keys(str(cfg.reading)))
    if not isinstance(cfg.seeds, int) or cfg.seeds < 1:
        raise ValueError(f"seeds: {cfg.seeds!r} is not allowed (allowed: an integer >= 1)")
    validate_sim(cfg.sim)
    sched = schedule(cfg)
    for key in ("train_games", "test_every"):
        if sched[key] < 1:
            raise ValueError(f"protocol.schedules.{schedule_name(cfg)}.{key}: {sched[key]!r} is not allowed "
                             f"(allowed: an integer >= 1)")
    if cfg.protocol.test_games < 1:
        raise ValueError(f"protocol.test_games: {cfg.protocol.test_games!r} is not allowed (allowed: an integer >= 1)")


def schedule_name(cfg: DictConfig) -> str:
    """The name of ``cfg.learner``'s schedule in ``protocol.schedules`` (its registry entry's)."""
    from learners import entry

    return entry(cfg.learner.name).schedule


def schedule(cfg: DictConfig) -> ScheduleConf:
    """Training games and test interval of ``cfg.learner`` under ``cfg.protocol``."""
    name = schedule_name(cfg)
    if name not in cfg.protocol.schedules:
        raise ValueError(f"protocol.schedules.{name}: missing in protocol {cfg.protocol.name!r}, learner "
                         f"{cfg.learner.name!r} trains by it (allowed: {' | '.join(cfg.protocol.schedules)})")
    return cfg.protocol.schedules[name]


def sim_for(cfg: DictConfig) -> DictConfig:
    """The trial's sim config: ``cfg.sim`` with the protocol's game length, if it sets one."""
    sim = cfg.sim
    if cfg.protocol.t_end is not None:
        sim = OmegaConf.merge(sim, {"t_end": int(cfg.protocol.t_end)})
    return sim
