"""File locks beside a local MLflow store (``<store>.lock``, ``<store>.sweeps``): MLflow does
not guard a new store's creation against a second process, nor tell a sweep whether another
one is writing. The operating system's ``flock``, so a process that dies releases its locks."""

from __future__ import annotations

import contextlib
import fcntl
from pathlib import Path
from urllib.parse import urlparse


def beside(uri: str, suffix: str) -> Path | None:
    """``<store><suffix>`` next to a local store (SQLite file or file-store folder); None for a
    tracking server, which creates its store when it starts."""
    parsed = urlparse(uri)
    if parsed.scheme == "sqlite":
        path = Path(uri[len("sqlite:///"):])
    elif parsed.scheme in ("", "file"):
        path = Path(parsed.path if parsed.scheme else uri)
    else:
        return None
    path = path.resolve()
    return path.with_name(path.name + suffix)


@contextlib.contextmanager
def store_lock(uri: str, create: bool = True):
    """Hold an exclusive lock on ``<store>.lock`` beside a local store.

    MLflow creates a new SQLite store (its tables, its migrations, the Default experiment)
    on first open without guarding against a second process doing the same: two sweeps
    started together on a new store would fail one of them. Every first open in this
    project (:class:`Tracker`, :func:`open_client`) and the experiment's get-or-create
    happen under this lock. The lock is the operating system's (``flock``), so a process
    that dies releases it. Not reentrant: do not nest.

    ``create=False`` (a reader of an existing store) writes nothing: a store made without
    the lock file has no creator to wait for, and a creator makes the lock file before the
    store."""
    path = beside(uri, ".lock")
    try:
        if path is None or not (create or path.exists()):
            handle = None
        else:
            handle = open(path, "a")  # "a": create, never truncate
    except OSError:  # a file store in a folder whose parent is read-only: no lock to take
        handle = None
    if handle is None:
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield


def take_lease(uri: str):
    """A shared lock on ``<store>.sweeps`` held while a sweep writes, and whether no other
    sweep held one (then runs left RUNNING belong to no live driver). Take it under
    :func:`store_lock` (the try-exclusive-then-share below is not atomic on its own). For a
    tracking server there is no file: (None, True), every sweep counts as alone."""
    path = beside(uri, ".sweeps")
    try:
        handle = open(path, "a") if path is not None else None
    except OSError:
        handle = None
    if handle is None:
        return None, True
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        alone = True
    except BlockingIOError:
        alone = False
    fcntl.flock(handle, fcntl.LOCK_SH)
    return handle, alone
