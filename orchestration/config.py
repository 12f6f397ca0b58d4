"""Configuration: dataclass schemas registered in Hydra's ConfigStore, composition, and the
checks that turn bad input into one clear line (SPEC section 5, "Command line").

The values live in ``conf/``; the schemas here give them types.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from soccer.config import CONF_DIR, SimConf, check_pr, check_team_size, validate_sim

STAGES = ("run", "report", "replay", "fidelity", "export")
POLICY_KEEP = ("final", "every_phase", "none")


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
    learners: Dict[str, ScheduleConf] = field(default_factory=dict)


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


def compose(overrides: list[str] | None = None) -> DictConfig:
    """The resolved configuration for command-line style ``overrides`` (tests, tools)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    check_group_overrides(overrides or [])
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = hydra_compose(config_name="config", overrides=list(overrides or []))
    return cfg


def check_group_overrides(overrides: list[str]) -> None:
    """Reject an unknown choice of a config group before Hydra composes (one line)."""
    for ov in overrides:
        key, _, value = ov.partition("=")
        key = key.lstrip("+~")
        for group in ("learner", "protocol", "team", "opponent", "sim", "reading"):
            if key == group:
                options = group_options(group)
                for choice in value.split(","):
                    if choice and choice not in options:
                        raise ValueError(f"{group}: {choice!r} is not allowed (allowed: {' | '.join(options)})")


def validate(cfg: DictConfig) -> None:
    """Raise ValueError with one line naming the key and the allowed values."""
    from learners import LEARNERS, learner_class

    if cfg.stage not in STAGES:
        raise ValueError(f"stage: {cfg.stage!r} is not allowed (allowed: {' | '.join(STAGES)})")
    if cfg.learner.name not in LEARNERS:
        raise ValueError(f"learner: {cfg.learner.name!r} is not allowed (allowed: {' | '.join(LEARNERS)})")
    if cfg.mlflow.policies not in POLICY_KEEP:
        raise ValueError(f"mlflow.policies: {cfg.mlflow.policies!r} is not allowed (allowed: {' | '.join(POLICY_KEEP)})")
    for key, value in (("mlflow.flush_s", cfg.mlflow.flush_s), ("ray.poll_s", cfg.ray.poll_s)):
        if not value > 0:
            raise ValueError(f"{key}: {value!r} is not allowed (allowed: a number of seconds > 0)")
    check_team_size(cfg.team.size)
    check_pr(cfg.opponent.pr)
    learner_class(cfg.learner.name).check_config(cfg.learner)
    if not isinstance(cfg.seeds, int) or cfg.seeds < 1:
        raise ValueError(f"seeds: {cfg.seeds!r} is not allowed (allowed: an integer >= 1)")
    validate_sim(cfg.sim)
    sched = schedule(cfg)
    if sched.train_games < 1 or sched.test_every < 1:
        raise ValueError(f"protocol.learners.{cfg.learner.name}: train_games and test_every must be >= 1")
    if cfg.protocol.test_games < 1:
        raise ValueError(f"protocol.test_games: {cfg.protocol.test_games!r} is not allowed (allowed: an integer >= 1)")


def schedule(cfg: DictConfig) -> ScheduleConf:
    """Training games and test interval of ``cfg.learner`` under ``cfg.protocol``."""
    name = cfg.learner.name
    if name not in cfg.protocol.learners:
        raise ValueError(f"protocol.learners: no schedule for learner {name!r} in protocol {cfg.protocol.name!r}")
    return cfg.protocol.learners[name]


def sim_for(cfg: DictConfig) -> DictConfig:
    """The trial's sim config: ``cfg.sim`` with the protocol's game length, if it sets one."""
    sim = cfg.sim
    if cfg.protocol.t_end is not None:
        sim = OmegaConf.merge(sim, {"t_end": int(cfg.protocol.t_end)})
    return sim
