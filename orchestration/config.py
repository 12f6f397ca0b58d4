"""Configuration: every section's schema (a dataclass whose fields carry their defaults,
allowed values and meaning: :mod:`soccer.schema`), stored in Hydra's ConfigStore, composition,
and the one check that turns bad input into one clear line (docs/reading.md §5.3).

Hydra composes ``conf/config.yaml``'s defaults list: this module's :class:`Config` (the
top-level keys, ``mlflow.*``, ``ray.*``, ``report.*``, ...), ``sim=default`` (the simulator's
:class:`~soccer.config.SimConf`), ``learner=<name>`` (each registered learner's schema with its
defaults, :data:`learners.LEARNERS`), and the value files of ``conf/`` (``protocol``, ``team``,
``opponent``, ``reading``). Composition rejects a value of the wrong type and an unknown key;
:func:`validate` checks every value by the same schemas (:func:`soccer.schema.check`). Every bad
value, type or key, from the command line or a sweep (Hydra's ``a,b``, ``choice``, ``range``,
``glob``), raises ValueError with one line naming the key and the allowed values, before any
work starts.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Dict, Optional, Union

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf
from pydantic import Field, conlist

import learners
from orchestration.identity import identity
from orchestration.spec import TrialSpec
from soccer.config import OpponentConf, SimConf, TeamConf
from soccer.schema import (Rule, SettingError, allowed, check, choice, flag, integer, keys, node, number, optional,
                           section, setting, text)

#: the folder of the package ``orchestration.conf`` (the repository's conf/: the value files)
CONF_DIR = Path(str(importlib.resources.files("orchestration.conf")))

STAGES = ("run", "report", "replay", "fidelity", "export")
POLICY_KEEP = ("final", "every_phase", "none")
#: a reading's name (conf/reading/<name>.yaml, or one whose trials a store holds)
READING = Annotated[str, Field(strict=True, min_length=1)]
#: the config groups a command line chooses from
GROUPS = ("learner", "protocol", "team", "opponent", "sim", "reading")


@dataclass
class ScheduleConf:
    train_games: int = integer(MISSING, 1, "training games of a trial")
    test_every: int = integer(MISSING, 1, "a test phase after every this many training games")


@dataclass
class ProtocolConf:
    """``protocol.*``: the values are conf/protocol/<name>.yaml (docs/reading.md §3)."""

    name: str = text(MISSING, "the protocol's name")
    seeds: int = integer(MISSING, 1, "trials per configuration")
    test_games: int = integer(MISSING, 1, "test games per test phase")
    t_end: Optional[int] = optional(None, integer(MISSING, 1), "null: the simulator's t_end")
    test_at_start: bool = flag(False, "also test the untrained team at 0 training games")
    #: schedule name -> training games and test interval; a learner's schedule is named by its
    #: registry entry (learners.LEARNERS)
    schedules: Dict[str, ScheduleConf] = setting({}, Rule("a mapping of schedules {train_games, test_every}"),
                                                 "per schedule: training games and test interval")


@dataclass
class MlflowConf:
    tracking_uri: str = text("sqlite:///mlflow.db", "the MLflow store")
    experiment: str = text("soccer", "the MLflow experiment")
    policies: str = choice("final", POLICY_KEEP, "policy artifacts of each child run")
    flush_s: float = number(5.0, 0, lo_open=True, doc="streamed test phases reach MLflow in batches at most this "
                                                      "many seconds apart")


@dataclass
class ReplayConf:
    """``replay.*``: stage=replay, watch a trial's learned team."""

    run_id: Optional[str] = text(None, "the trial's child run id (MLflow UI, or the report's best trial)", True)
    phase: Optional[int] = optional(None, integer(MISSING, 0), "null: the final policy; N: the policy after N "
                                    "training games (needs mlflow.policies=every_phase)")
    games: int = integer(1, 1, "test games to play and animate")
    seed: int = integer(0, doc="seed of the replayed games")
    frame_every: int = integer(10, 1, "animate every 10th step (a 5000-step game -> 500 frames)")
    fps: int = integer(25, 1, "frames per second of the animation")
    dir: str = text("replays", "output folder")


@dataclass
class ReportConf:
    """``report.*``: stage=report."""

    dir: str = text("report", "output folder (replaced as a whole when the report is rebuilt)")
    seed: int = integer(0, doc="seed of the bootstrap confidence bands")
    bootstrap: int = integer(10000, 1, "bootstrap resamples per interval of goals (points use closed-form "
                             "Wilson intervals)")
    replay: bool = flag(True, "replay the best trial into the report (replay.* settings)")
    reading: Any = setting("default", Rule("a reading name, or a list of them",
                                           Union[READING, conlist(READING, min_length=1)]),
                           "the reading (conf/reading/) whose trials the figures and tables show, or a list of "
                           "them side by side")
    results: Optional[str] = text(None, "a results CSV (stage=export's, e.g. docs/paper/results.csv): build "
                                  "from it, not MLflow", True)


@dataclass
class ExportConf:
    """``export.*``: stage=export, the results as one CSV, a row per (trial, test phase)."""

    path: str = text("results.csv", "the file written (relative to the working folder)")


@dataclass
class RayConf:
    address: Optional[str] = text(None, "null: a local Ray on all cores; auto or ray://host:port: a cluster", True)
    num_cpus: Optional[int] = optional(None, integer(MISSING, 1), "local Ray only: cores to use (null: all)")
    object_store_mb: int = integer(256, 1, "local Ray only: trials pass small records, not arrays")
    max_retries: int = integer(3, 0, "a trial whose worker or node dies is retried this often")
    poll_s: float = number(1.0, 0, lo_open=True, doc="the driver collects streamed test phases at least this "
                                                     "often (one actor call each)")


@dataclass
class Config:
    """The whole configuration (docs/reading.md §4, §5)."""

    sim: SimConf = section(SimConf, "the simulator (sim=default)")
    learner: Any = setting(None, Rule("a learner's settings"), "the learner's settings (learner=<name>)")
    opponent: OpponentConf = section(OpponentConf)
    team: TeamConf = section(TeamConf)
    protocol: ProtocolConf = section(ProtocolConf)
    stage: str = choice("run", STAGES, "what the app does")
    reading: str = text("default", "a named set of overrides (conf/reading/): the fidelity study's axis")
    seeds: int = integer("${protocol.seeds}", 1, "trials per configuration (paper: 20)")
    seed_base: int = integer(0, doc="trial i of a configuration uses seed seed_base + i")
    mlflow: MlflowConf = section(MlflowConf)
    report: ReportConf = section(ReportConf)
    replay: ReplayConf = section(ReplayConf)
    export: ExportConf = section(ExportConf)
    ray: RayConf = section(RayConf)


def register() -> None:
    """Store the schemas in Hydra's ConfigStore: the top level, ``sim=default`` and every
    registered learner's ``learner=<name>`` (a scripted team: its name only, untyped, so that it
    can ignore a reading's learner keys)."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    cs.store(group="sim", name="default", node=node(SimConf))
    for name in learners.LEARNERS:
        schema = learners.learner_class(name).Conf
        cs.store(group="learner", name=name,
                 node={"name": name} if learners.entry(name).scripted else node(schema))


register()


def group_options(group: str) -> list[str]:
    """The options of a config group: the schemas stored in Hydra's ConfigStore and the YAML
    files under conf/<group>/."""
    stored = {n.removesuffix(".yaml") for n in ConfigStore.instance().list(group)} \
        if ConfigStore.instance().repo.get(group) else set()
    return sorted(stored | {p.stem for p in (CONF_DIR / group).glob("*.yaml")})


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
        raise SettingError(key, text, "a value, or a sweep a,b | choice(...) | range(...) | glob(...)")
    glob = ov.value_type is not None and ov.value_type.name == "GLOB_CHOICE_SWEEP"
    if glob and key not in GROUPS:
        raise SettingError(key, text, f"glob(...) over a config group: {' | '.join(GROUPS)}")
    values = list(ov.sweep_string_iterator())
    if not values:
        allowed = " | ".join(group_options(key)) if glob else "a sweep of at least one value"
        raise ValueError(f"{key}: {text!r} gives no value (allowed: {allowed})")
    return values


def check_group_overrides(overrides: list[str], multirun: bool = True) -> list:
    """Reject, before Hydra composes, an unparsable override, an unknown choice of a config group
    (every value of a sweep checked) and, without ``multirun``, a sweep (one line each); returns
    the parsed overrides (:func:`parse_overrides`). The
    farm's sweeper enumerates its sweeps, so an interval is an error with it; another sweeper
    (``hydra/sweeper=optuna``) samples intervals itself, and each job it launches is validated
    by the farm's launcher."""
    parsed = parse_overrides(list(overrides))
    own_sweeper = all(ov.key_or_group != "hydra/sweeper" or ov.value() == "farm" for ov in parsed)
    for ov in parsed:
        if ov.is_sweep_override() and not multirun:
            raise ValueError(f"{ov.key_or_group}: {ov.get_value_string()!r} is a sweep "
                             f"(allowed: one value; add -m to run a sweep)")
        if own_sweeper or ov.is_discrete_sweep() or not ov.is_sweep_override():
            override_values(ov)  # an interval, an empty sweep
        if ov.key_or_group in GROUPS and not ov.is_delete():
            check_group_values(ov)
    return parsed


def check_group_values(ov) -> None:
    """Every value of a config group override (one, or each of a sweep) must be an option, and a
    string: Hydra reads ``team=3`` as the number 3, which it cannot look up."""
    from hydra.core.override_parser.types import QuotedString

    key = ov.key_or_group
    options = group_options(key)
    for item in (ov.sweep_iterator() if ov.is_sweep_override() else [ov.value()]):
        value = item.text if isinstance(item, QuotedString) else item
        if str(value) not in options:
            raise SettingError(key, value, " | ".join(options))
        if not isinstance(value, str):
            hint = f"; or {key}.size={value}" if key == "team" else ""
            raise ValueError(f"{key}: {value!r} is a number, not an option name (allowed: "
                             f"{key}='\"{value}\"'{hint})")


def compose(overrides: list[str] | None = None, checked: bool = False) -> DictConfig:
    """The resolved configuration for command-line style ``overrides`` (no sweeps), as Hydra
    composes it for a run. ValueError: one line naming the key (a bad type or key).
    ``checked``: the overrides already passed :func:`check_group_overrides` (not parsed again)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    overrides = list(overrides or [])
    if not checked:
        check_group_overrides(overrides, multirun=False)
    try:
        with initialize_config_module(config_module="orchestration.conf", version_base="1.3"):
            return hydra_compose(config_name="config", overrides=overrides)
    except Exception as exc:  # Hydra's and OmegaConf's multi-line errors
        raise ValueError(composition_error(exc, overrides)) from None


def composition_error(exc: BaseException, overrides: list[str]) -> str:
    """One line for an error Hydra raised composing ``overrides``: the key, the value and the
    allowed values its schema declares (a wrong type), or the keys beside it (an unknown key;
    a reading's key that the learner lacks names the reading)."""
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException, ValidationError

    cause: BaseException | None = exc
    while cause is not None and not (isinstance(cause, OmegaConfBaseException) and cause.full_key):
        cause = cause.__cause__ or cause.__context__  # Hydra raises its errors from (or during) OmegaConf's
    if cause is None:
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        return lines[0] if lines else type(exc).__name__
    key = str(cause.full_key)
    if isinstance(cause, (ConfigAttributeError, ConfigKeyError)):
        parent = cause.parent_node
        beside = keys(cause.object_type) if cause.object_type not in (None, dict) else \
            [str(k) for k in parent] if isinstance(parent, DictConfig) else []
        if not key.startswith("learner."):
            return f"{key}: no such key (allowed: {', '.join(beside)})"
        reading = next((ov.partition("=")[2] for ov in overrides if ov.partition("=")[0] == "reading"), "default")
        origin = f" (set by reading {reading!r})" if key.removeprefix("learner.") in reading_learner_keys(reading) else ""
        name = _learner_name(parent, overrides)
        return f"{key}: learner {name!r} has no such setting{origin} (allowed: {', '.join(beside)})"
    if isinstance(cause, ValidationError):
        return str(SettingError(key, cause.value, allowed(cause.object_type, cause.key)))
    return f"{key}: {str(getattr(cause, 'msg', cause)).splitlines()[0]}"


def _learner_name(node, overrides: list[str]) -> str:
    """The learner a composition error is about: its node's ``name``, else the override's."""
    while node is not None and node._get_parent() is not None and "name" not in node:
        node = node._get_parent()
    if isinstance(node, DictConfig) and "name" in node and node._get_parent() is not None:
        return str(node.name)
    return next((ov.partition("=")[2] for ov in overrides if ov.partition("=")[0] == "learner"), "cmac_model")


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


def validate(cfg: DictConfig) -> TrialSpec:
    """Every section of ``cfg`` checked by its schema (:func:`soccer.schema.check`), the learner's
    by its own (a reading's learner keys that a scripted team lacks are dropped), and the
    learner's schedule present: the configuration's :class:`~orchestration.spec.TrialSpec`, or
    ValueError with one line naming the key and the allowed values."""
    learners.entry(cfg.learner.name)
    data = OmegaConf.to_container(cfg, resolve=True)
    data.pop("hydra", None)
    config = check(Config, data)
    learner = learners.settings(cfg.learner, str(cfg.reading), reading_learner_keys(str(cfg.reading)))
    schedule(cfg)
    protocol = config.protocol
    sim = config.sim if protocol.t_end is None else dataclasses.replace(config.sim, t_end=protocol.t_end)
    return TrialSpec(sim=sim, learner=learner, team_size=config.team.size, opponent_pr=config.opponent.pr,
                     schedule=protocol.schedules[schedule_name(cfg)], test_games=protocol.test_games,
                     test_at_start=protocol.test_at_start, protocol=protocol.name, reading=config.reading,
                     identity=identity(cfg))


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
