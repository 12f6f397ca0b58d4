"""The sweep's stop on Ctrl-C and SIGTERM: a signal sets a flag that the driver takes between
MLflow calls (:mod:`orchestration.farm`), so no run is left created but unknown."""

from __future__ import annotations

import contextlib
import signal
import threading


class Stop:
    """A stop request from a signal (:func:`deferred_stop`)."""

    def __init__(self):
        self.requested = False
        self.shielded = False  # cleaning up after a stop: further signals are ignored

    def set(self) -> None:
        self.requested = True

    def is_set(self) -> bool:
        return self.requested

    def shield(self) -> None:
        self.shielded = True


@contextlib.contextmanager
def deferred_stop():
    """Ctrl-C (SIGINT) and SIGTERM (``kill``, a scheduler's stop) set the yielded stop
    instead of raising wherever the driver happens to be: an exception inside an MLflow call
    could leave a run created but unknown to the sweep, so RUNNING for good. The sweep takes
    the stop between calls (within ``ray.poll_s`` while trials run). A second signal raises
    KeyboardInterrupt at once (a driver stuck on a lost cluster can still be stopped; the
    next run marks what it left RUNNING as FAILED), except during the clean-up after a stop.
    Only the main thread can install handlers; elsewhere no stop is ever set and signals keep
    their old meaning."""
    stop = Stop()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.shielded:
            return
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
