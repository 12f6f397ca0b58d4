"""The Hydra application: ``soccer-farm [overrides]`` (the console script) and ``python launch.py
[overrides]`` (a checkout) are the same (docs/reading.md §4, §5.3).

``soccer-farm`` runs one configuration x ``seeds`` trials; ``soccer-farm -m learner=a,b
opponent.pr=x,y`` the grid (any of Hydra's sweeps: ``a,b``, ``choice``, ``range``, ``glob``);
``stage=report | replay | fidelity`` the later stages. The configuration is the package ``orchestration.conf``
(``pkg://orchestration.conf``), so an installed app works from any folder.
"""

from __future__ import annotations

import os
import sys

import hydra
from omegaconf import DictConfig

import orchestration.config  # noqa: F401  (registers the schemas in Hydra's ConfigStore)
from orchestration.cli import main_task, precheck


@hydra.main(config_path="pkg://orchestration.conf", config_name="config", version_base="1.3")
def _app(cfg: DictConfig) -> None:
    main_task(cfg)


def main() -> None:
    """The command line (``sys.argv``): checked first (bad input: one line, exit 2), then handed
    to Hydra, which runs a plain run through :func:`_app` and a sweep through the farm's sweeper
    and launcher (``hydra_plugins.soccer_farm``); both end in :func:`~orchestration.cli.run_configs`."""
    # MLflow draws a progress bar on stderr for every artifact it downloads where tqdm is installed
    # (the optuna extra brings it): the stages' errors stay one line
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    precheck(sys.argv[1:])
    _app()


if __name__ == "__main__":
    main()
