"""Hydra's basic sweeper for the farm: the same jobs (the cross product of every sweep), without
its check that composes every job before the launcher does (the farm launcher composes and
validates each job itself, so a bad one is one line, exit 2, and each job is composed once)."""

from __future__ import annotations

from typing import Sequence

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper


class FarmSweeper(BasicSweeper):
    def validate_batch_is_legal(self, batch: Sequence[Sequence[str]]) -> None:
        """Nothing: :class:`~hydra_plugins.soccer_farm.launcher.FarmLauncher` composes each job."""
