"""The sweep's progress on the terminal: trials done / running / queued / failed, a bar and an
ETA (rich); in a log file a plain line every :attr:`Progress.LOG_EVERY_S` seconds."""

from __future__ import annotations

import time


class Progress:
    """Trials done / running / queued / failed, with a bar and an ETA (rich)."""

    LOG_EVERY_S = 30.0

    def __init__(self, total: int, skipped: int, enabled: bool):
        self.enabled = enabled
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        console = Console(stderr=True)
        self.live = console.is_terminal  # in a log file: a plain line every LOG_EVERY_S instead
        self.console = console
        self.t0 = time.monotonic()
        self.last_line = 0.0
        self.total = total
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=console, transient=False)
        self.task = self.progress.add_task("trials", total=total, completed=skipped)
        if self.live:
            self.progress.start()

    def update(self, trials) -> None:
        """``trials``: the sweep's :class:`orchestration.farm.Trial` objects (their ``state``)."""
        if not self.enabled:
            return
        count = {s: 0 for s in ("done", "running", "queued", "failed", "skipped")}
        for t in trials:
            count[t.state] += 1
        desc = (f"done {count['done'] + count['skipped']} (resumed {count['skipped']}) · running {count['running']}"
                f" · queued {count['queued']} · failed {count['failed']}")
        self.progress.update(self.task, description=desc, completed=count["done"] + count["skipped"] + count["failed"])
        now = time.monotonic()
        if not self.live and now - self.last_line >= self.LOG_EVERY_S:
            self.last_line = now
            ran = count["done"] + count["failed"]
            left = count["queued"] + count["running"]
            eta = f", ETA {(now - self.t0) / ran * left / 60:.1f} min" if ran else ""
            self.console.print(f"[{(now - self.t0) / 60:.1f} min] {desc}{eta}", highlight=False)

    def close(self) -> None:
        if self.enabled and self.live:
            self.progress.stop()
        elif self.enabled:
            desc = self.progress.tasks[0].description
            self.console.print(f"[{(time.monotonic() - self.t0) / 60:.1f} min] {desc}", highlight=False)
