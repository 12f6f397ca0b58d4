"""Hydra launcher that hands a whole multirun to the farm (orchestration.farm).

Hydra expands the grid (:mod:`hydra_plugins.soccer_farm.sweeper`); instead of running the jobs one
by one, this launcher composes and validates every job's configuration first (a bad one: one
line naming the key, exit 2, nothing written), then submits all their trials to one Ray queue.
It must live in the ``hydra_plugins`` namespace for Hydra to instantiate it.
"""

from __future__ import annotations

from typing import Sequence

from hydra.core.utils import JobReturn, JobStatus
from hydra.plugins.launcher import Launcher
from omegaconf import DictConfig, OmegaConf, open_dict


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

        cfgs, overrides = [], []
        for ov in job_overrides:
            try:
                full = compose(list(ov))
            except Exception as exc:  # Hydra's multi-line composition errors
                fail(composition_error(exc, list(ov), compose))
            with open_dict(full):
                del full["hydra"]
            cfgs.append(OmegaConf.create(OmegaConf.to_container(full, resolve=True)))
            overrides.append(list(ov))
        summaries = run_configs(cfgs)
        return [JobReturn(overrides=ov, cfg=c, status=JobStatus.COMPLETED, _return_value=s)
                for ov, c, s in zip(overrides, cfgs, summaries)]
