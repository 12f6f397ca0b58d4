"""Where numba keeps the project's compiled kernels on disk.

numba invalidates a cached function only when its own source file changes, not when a kernel
it calls in another module does (the learners' game loops inline the simulator's step), nor when
a module-level constant it reads from another module does (numba freezes globals into the
machine code: the factor kinds ``FAC_*`` of the filter cells, the records every kernel reads
its parameters by). So the project's kernels live in a folder named after a hash of the files
listed in :data:`KERNEL_SOURCES`: every module that compiles a kernel and every project module
such a kernel takes a constant or a function from. Edit any of them and everything is recompiled once; otherwise every process (and every
Ray worker of the same install) reuses the same cache, whatever else changes (a docstring, a
learner's Python wrapper).
tests/soccer/test_numba_cache.py checks that the list is complete: every module that imports
numba is in it, and so is every project module any of them imports.

The folder is ``<NUMBA_CACHE_DIR>/<hash>`` if that variable is set, else
``<checkout>/.numba_cache/<hash>`` for a source checkout (an editable install included), else
(an installed package, whose site-packages may not be writable, or a read-only checkout) the
user's cache folder ``$XDG_CACHE_HOME/soccer-farm/numba/<hash>`` (default ``~/.cache``).

Only the project's own functions go there: :func:`install` puts a cache locator first in numba's
list of locators that serves the files of ``soccer/`` and ``learners/`` and declines every other
file, so numba's settings (``numba.config.CACHE_DIR``) and every other package's cache stay as
they were. It runs on ``import soccer``, before any kernel module is imported.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("soccer", "learners")
#: The files whose sources decide the cache folder (paths below :data:`ROOT`): the modules that
#: compile kernels and every project module they import, in the order they are hashed.
KERNEL_SOURCES = (
    "soccer/_layout.py",  # the parameter vectors' layouts and the records kernels read them by
    "soccer/_kernels.py",  # the simulator's step, sensing and opponents; the kernels' options
    "learners/_cmac_cells.py",  # filter cells and the factor kinds FAC_*
    "learners/_cmac_action.py",  # Q(x, a) and the Max-random rule
    "learners/_world_model.py",  # the CMAC model's world model and its parameters' layout
    "learners/_lanes.py",  # the four actions' vector lanes of the sweep
    "learners/_sweep.py",  # the Q-update and the prioritized sweep
    "learners/_cmac_loop.py",  # the CMAC team's step and the CMAC model's game
    "learners/_cmac_q.py",  # CMAC-Q(lambda)
    "learners/_pipe.py",  # PIPE's programs and game
)


def kernel_modules(root: Path = ROOT) -> list[Path]:
    """The files of :data:`KERNEL_SOURCES` below ``root`` (their sources decide the cache folder)."""
    return [root / name for name in KERNEL_SOURCES]


def kernel_hash(root: Path = ROOT) -> str:
    """12 hex digits of a hash of numba's version and every :data:`KERNEL_SOURCES` file's name and
    source (below ``root``; a missing file is an error)."""
    import numba

    h = hashlib.sha256(numba.__version__.encode())
    for name, path in zip(KERNEL_SOURCES, kernel_modules(root)):
        h.update(name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


def user_cache_base(environ=os.environ) -> Path:
    """``$XDG_CACHE_HOME/soccer-farm/numba`` (default ``~/.cache/soccer-farm/numba``)."""
    return Path(environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "soccer-farm" / "numba"


def choose_cache_dir(root: Path, environ, digest: str) -> Path:
    """The cache folder of the kernels of digest ``digest`` for sources in ``root`` (see the
    module docstring): the first writable of ``$NUMBA_CACHE_DIR``, or of the checkout's
    ``.numba_cache`` (``root`` holds pyproject.toml) and the user's cache folder; created."""
    if environ.get("NUMBA_CACHE_DIR"):
        bases = [Path(environ["NUMBA_CACHE_DIR"])]
    else:
        checkout = [root / ".numba_cache"] if (root / "pyproject.toml").is_file() else []
        bases = [*checkout, user_cache_base(environ)]
    for base in bases:
        if _writable(base / digest):
            return base / digest
    return bases[-1] / digest  # not writable: numba's own locators take over (it caches elsewhere or not at all)


@functools.cache
def cache_dir() -> Path:
    """The folder of this install's compiled kernels."""
    return choose_cache_dir(ROOT, os.environ, kernel_hash())


def _is_ours(py_file: str) -> bool:
    path = Path(py_file).resolve()
    return path.suffix == ".py" and path.parent.parent == ROOT and path.parent.name in PACKAGES


def _locator_class():
    from numba.core import caching

    class ProjectCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """numba's cache locator for the project's kernels: :func:`cache_dir`."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(cache_dir() / self.get_suitable_cache_subpath(py_file))

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            if not _is_ours(py_file):
                return None  # another package's function: numba's usual locators
            return super().from_function(py_func, py_file)  # None if the folder is not writable

    return ProjectCacheLocator


def install() -> None:
    """Serve the project's kernels from :func:`cache_dir` (idempotent)."""
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # public name since numba 0.62
    if not any(getattr(c, "__name__", "") == "ProjectCacheLocator" for c in impl._locator_classes):
        impl._locator_classes.insert(0, _locator_class())


install()
