"""Hydra launcher that hands a whole multirun to the farm (orchestration.farm).

Hydra expands the grid (:mod:`hydra_plugins.soccer_farm.sweeper`); instead of running the jobs one
by one, this launcher composes and validates every job's configuration first (a bad one: one
line naming the key, exit 2, nothing written), then submits all their trials to one Ray queue.
It must live in the ``hydra_plugins`` namespace for Hydra to instantiate it.

Each job's :class:`~hydra.core.utils.JobReturn` carries its value, the configuration's mean
final-phase points, so any Hydra sweeper drives the farm: ``-m hydra/sweeper=optuna
hydra.sweeper.direction=maximize 'learner.gamma=interval(0.9,0.99)'`` (the ``optuna`` extra)
samples configurations, each batch of them one Ray queue into MLflow. The launcher's stored
config (``hydra/launcher=farm``) has no settings of its own: the farm's Ray settings are
``ray.*``, shared with runs without ``-m``, which no launcher starts.
"""


from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.utils import JobReturn, JobStatus
from hydra.plugins.launcher import Launcher
from omegaconf import DictConfig, OmegaConf, open_dict


@dataclass
class FarmLauncherConf:
    _target_: str = "hydra_plugins.soccer_farm.launcher.FarmLauncher"


ConfigStore.instance().store(group="hydra/launcher", name="farm", node=FarmLauncherConf, provider="soccer_farm")


class FarmLauncher(Launcher):
    def __init__(self, **kwargs) -> None:
        self.config = None
        self.hydra_context = None

    def setup(self, *, hydra_context, task_function, config: DictConfig) -> None:
        self.hydra_context = hydra_context
        self.config = config

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from orchestration.cli import fail, run_configs
        from orchestration.config import composition_error

        def compose(ov: list[str]) -> DictConfig:
            return self.hydra_context.config_loader.load_sweep_config(self.config, ov)

        # a sweeper keeps its own files there (Optuna's optimization_results.yaml); results go to MLflow
        Path(self.config.hydra.sweep.dir).mkdir(parents=True, exist_ok=True)
        cfgs, overrides = [], []
        for ov in job_overrides:
            try:
                full = compose(list(ov))
            except Exception as exc:  # Hydra's multi-line composition errors
                fail(composition_error(exc, list(ov)))
            with open_dict(full):
                del full["hydra"]
            cfgs.append(OmegaConf.create(OmegaConf.to_container(full, resolve=True)))
            overrides.append(list(ov))
        returns = []
        for ov, c, value in zip(overrides, cfgs, run_configs(cfgs)):
            ret = JobReturn(overrides=ov, cfg=c, hydra_cfg=self.config, working_dir=".", task_name="soccer-farm",
                            status=JobStatus.COMPLETED)
            ret.return_value = value
            returns.append(ret)
        return returns
