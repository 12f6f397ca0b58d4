"""The sweep benchmark's measuring stick: a C reference of the CMAC model's ``learn_transition``
(``psref.c``, outside the project), built at run time and fed the same recorded stream as the
project's kernel, side by side.

The reference is a folder holding ``psref.c`` and ``variants.py`` (its variants' names and ids,
and whether this machine has AVX-512VL), found at ``$PSLIMIT`` or else at ``../shared/pslimit``
beside the repository. It is not part of the project and nothing of it is installed: when the
folder and a C compiler (``$CC``, else ``gcc``, else ``cc``) are present, :func:`build` copies the
two files into a temporary folder, writes there the list of the variants to compile (the
reference's ``base``, its operations in the project's order and layout, and its best exact
variant for this machine: :data:`BEST_AVX512` or :data:`BEST_AVX2`), compiles them with
:data:`CFLAGS` and loads the library; the folder is removed once it is loaded. Without them
:class:`Unavailable` says why, and the benchmark prints a one-line notice and goes on.

The reference keeps its own copy of a model in its own layout: :class:`CRunner` gives it the
project's :class:`~learners._world_model.Model` in the reference's interface (the parameter
vector at the reference's indices, ``succ``, ``lst`` and ``wil`` by row (its interface's
order, ``_world_model.succ_rows`` and the like) without the fields the reference does not carry,
the clean-row flags not at all: its variants start with every row stale, which changes no
result), replays stream rows through it and writes its model back in that interface, so that
:func:`differing_arrays` compares the two bit for bit.

Compiler flags: ``-ffp-contract=off`` because GNU C otherwise fuses a*b+c into an FMA, which
rounds once and changes results (numba does not fuse); never ``-ffast-math``: a shared library
built with it sets flush-to-zero for the whole process when loaded, changing every runner's
results.
"""

from __future__ import annotations

import ctypes as ct
import functools
import importlib.util
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

#: the environment variable naming the reference's folder
ENV = "PSLIMIT"
#: where the reference is looked for without it: beside the repository
DEFAULT_DIR = Path(__file__).resolve().parent.parent.parent / "shared" / "pslimit"
BASE = "base"
#: the reference's best exact variants (the four actions of a cell in vector lanes, 64-bit clean
#: sets per filter and action, gamma V kept, cached adjusted probabilities), with AVX-512VL masks
#: or with AVX2 blends
BEST_AVX512 = "bset+tr+vec+k512+gv+padj"
BEST_AVX2 = "bset+tr+vec+sg+gv+padj"
CFLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-fno-math-errno", "-shared", "-fPIC")

#: the reference's parameter vector: its length, and the project's setting at each of its indices
REF_N_LP = 12
REF_LP = {0: "gamma", 1: "epsilon", 2: "u_max", 3: "non_pessimistic", 4: "z_alpha", 8: "v_untried", 11: "q_floor"}
#: the leading fields of ``lst`` and ``wil`` the reference carries (the project's caches follow)
REF_N_L = 4
REF_N_W = 3
#: the largest successor row and cell count its variants take, and the actions (it aborts otherwise)
REF_MAX_S = 64
REF_MAX_C = 64
REF_A = 4

#: the arrays compared bit for bit (``lst`` and ``wil`` on the reference's fields)
COMPARED = ("Q", "V", "Delta", "n_ia", "succ", "succ_n", "lst", "wil", "pred", "pred_n", "fill", "hsize", "heap",
            "hpos", "hpri")

_P = ct.c_void_p
#: the model arrays the reference reads and writes, in the order of its interface structure
_ARRAYS = ("Q", "V", "Delta", "n_ia", "succ", "succ_n", "lst", "wil", "pred", "pred_n", "fill", "heap", "hpos",
           "hpri", "hsize", "lp")


class _ModelView(ct.Structure):
    """The reference's view of a model: the sizes (z, C, A, S, P) and a pointer to each array."""
    _fields_ = [(n, ct.c_int64) for n in ("z", "C", "A", "S", "P")] + [(n, _P) for n in _ARRAYS]


class Unavailable(Exception):
    """The reference cannot be run here (no folder, no compiler, a failed build, a model it
    cannot take); the message says why, in one line."""


def reference_dir() -> Path:
    """The reference's folder (``$PSLIMIT``, else :data:`DEFAULT_DIR`), checked to hold it."""
    d = Path(os.environ.get(ENV) or DEFAULT_DIR)
    missing = [f for f in ("psref.c", "variants.py") if not (d / f).is_file()]
    if missing:
        raise Unavailable(f"no C reference at {d} (missing {', '.join(missing)}; set {ENV} to its folder)")
    return d


def compiler() -> str:
    """The C compiler: ``$CC``, else ``gcc``, else ``cc`` on the PATH."""
    for cc in (os.environ.get("CC"), "gcc", "cc"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    raise Unavailable("no C compiler found (set CC)")


class Library:
    """The loaded reference: ``base`` and ``best`` (variant names), ``ids`` (name -> the
    reference's id), ``avx512`` (whether ``best`` is the AVX-512VL one), ``lib`` (ctypes)."""

    def __init__(self, lib, base: str, best: str, ids: dict, avx512: bool):
        self.lib, self.base, self.best, self.ids, self.avx512 = lib, base, best, ids, avx512
        lib.ctx_new.restype = _P
        lib.ctx_new.argtypes = [ct.POINTER(_ModelView), ct.c_int]
        lib.ctx_export.restype = None
        lib.ctx_export.argtypes = [_P, ct.POINTER(_ModelView)]
        lib.ctx_free.restype = None
        lib.ctx_free.argtypes = [_P]
        lib.ctx_replay.restype = ct.c_int64
        lib.ctx_replay.argtypes = [_P, ct.c_int, _P, _P, _P, _P, _P, ct.c_int64, ct.POINTER(ct.c_double)]


def _load_variants(path: Path):
    spec = importlib.util.spec_from_file_location("_c_reference_variants", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def build() -> Library:
    """Compile the reference's ``base`` and best variant for this machine in a temporary folder
    and load them (:class:`Unavailable` if that cannot be done here); once per process for a
    folder and a compiler."""
    return _build(reference_dir(), compiler())


@functools.lru_cache(maxsize=None)
def _build(src: Path, cc: str) -> Library:
    with tempfile.TemporaryDirectory(prefix="c-reference-") as tmp:
        tmp = Path(tmp)
        for f in ("psref.c", "variants.py"):
            shutil.copyfile(src / f, tmp / f)
        try:
            variants = _load_variants(tmp / "variants.py")
            avx512 = bool(variants.has_avx512vl())
            best = BEST_AVX512 if avx512 else BEST_AVX2
            if best not in variants.NAMED:
                raise Unavailable(f"the C reference at {src} names no variant {best}")
            ids = {name: int(variants.vid(name)) for name in (BASE, best)}
        except (AttributeError, ImportError, SyntaxError, TypeError, KeyError) as exc:
            raise Unavailable(f"the C reference's variants.py at {src} is not the expected one ({exc})") from exc
        # only the two variants timed are compiled (the reference's generator would list them all)
        (tmp / "variants.h").write_text("".join(f"V({i})\n" for i in sorted(ids.values())))
        (tmp / "table.h").write_text(",\n".join(f"[{i}] = rp_{i}" for i in sorted(ids.values())) + "\n")
        so = tmp / "libpsref.so"
        proc = subprocess.run([cc, *CFLAGS, "psref.c", "-o", so.name, "-lm"], cwd=tmp, capture_output=True,
                              text=True)
        if proc.returncode != 0:
            first = next((ln for ln in proc.stderr.splitlines() if "error" in ln), proc.stderr.strip()[:200])
            raise Unavailable(f"the C reference did not build with {Path(cc).name}: {first}")
        lib = ct.CDLL(str(so))  # mapped: the file may go with the folder
    return Library(lib, BASE, best, ids, avx512)


def reference_lp(lp: np.ndarray) -> np.ndarray:
    """The project's parameter vector ``lp`` float64 (N_LP,) at the reference's indices:
    float64 (REF_N_LP,)."""
    from learners._world_model import LP

    out = np.zeros(REF_N_LP)
    for idx, name in REF_LP.items():
        out[idx] = lp[LP.index(name)]
    return out


def _interface(model) -> dict:
    """The project's ``model`` as the reference's interface takes it, name -> array (views where
    they can be): the :data:`_ARRAYS` with ``succ`` int64 (z, C, A, S), ``lst`` float64 (z, C, A,
    S, REF_N_L) and ``wil`` float64 (z, C, A, REF_N_W) by row (the project keeps the action
    last), ``lp`` at the reference's indices."""
    from learners import _world_model as WM

    out = {name: getattr(model, name) for name in _ARRAYS}
    out["succ"] = WM.succ_rows(model)
    out["lst"] = WM.lst_rows(model)[..., :REF_N_L]
    out["wil"] = WM.wil_rows(model)[..., :REF_N_W]
    out["lp"] = reference_lp(model.lp)
    return out


def _view(arrays: dict) -> _ModelView:
    z, C, A = arrays["Q"].shape
    view = _ModelView(z, C, A, arrays["succ"].shape[3], arrays["pred"].shape[2])  # succ by row: (z, C, A, S)
    for name in _ARRAYS:
        a = arrays[name]
        if not a.flags.c_contiguous:
            raise ValueError(f"{name} is not C-contiguous")
        setattr(view, name, a.ctypes.data)
    return view


class CRunner:
    """One reference variant's own model, started from ``model`` (a project
    :class:`~learners._world_model.Model`, left untouched) and fed stream rows by :meth:`replay`."""

    def __init__(self, library: Library, variant: str, model):
        self._ctx = None
        C, A = model.Q.shape[1:]
        S = model.succ.shape[2]
        if A != REF_A or C > REF_MAX_C or S > REF_MAX_S:
            raise Unavailable(f"the C reference takes at most {REF_MAX_C} cells and successor rows of "
                              f"{REF_MAX_S} with {REF_A} actions; this model has {C}, {S}, {A}")
        self.lib, self.variant, self.vid = library.lib, variant, library.ids[variant]
        arrays = {name: np.ascontiguousarray(a).copy() for name, a in _interface(model).items()}
        self._shapes = {name: (a.shape, a.dtype) for name, a in arrays.items()}
        self._lp = arrays["lp"]
        self._ctx = self.lib.ctx_new(ct.byref(_view(arrays)), self.vid)
        if not self._ctx:
            raise RuntimeError(f"the C reference's {variant} made no context")
        self._stream = None

    def bind(self, stream) -> None:
        """The stream (cells_t int64 (T, z), actions int64 (T,), rewards float64 (T,),
        cells_next int64 (T, z), terminal bool (T,)) as the reference reads it."""
        cells_t, actions, rewards, cells_next, terminal = stream
        self._stream = (np.ascontiguousarray(cells_t, np.int64), np.ascontiguousarray(cells_next, np.int64),
                        np.ascontiguousarray(actions, np.int64), np.ascontiguousarray(rewards, np.float64),
                        np.ascontiguousarray(terminal, np.int8))

    def replay(self, a: int, b: int) -> tuple[int, float]:
        """Rows a to b (excluded) of the bound stream: (predecessor updates, thread CPU seconds)."""
        cells_t, cells_next, actions, rewards, terminal = self._stream
        z = cells_t.shape[1]
        ns = ct.c_double()
        t0 = time.thread_time()
        n = self.lib.ctx_replay(self._ctx, self.vid, cells_t.ctypes.data + 8 * z * a,
                                cells_next.ctypes.data + 8 * z * a, actions.ctypes.data + 8 * a,
                                rewards.ctypes.data + 8 * a, terminal.ctypes.data + a, b - a, ct.byref(ns))
        seconds = time.thread_time() - t0
        if n < 0:
            raise RuntimeError(f"the C reference's {self.variant} is not compiled")
        return int(n), seconds

    def export(self) -> dict:
        """The runner's model in the reference's interface (:func:`_interface`): name -> array."""
        out = {name: np.zeros(shape, dtype) for name, (shape, dtype) in self._shapes.items()}
        out["lp"] = self._lp.copy()
        self.lib.ctx_export(self._ctx, ct.byref(_view(out)))
        return out

    def close(self) -> None:
        if self._ctx:
            self.lib.ctx_free(self._ctx)
            self._ctx = None

    def __del__(self):
        self.close()


def differing_arrays(got: dict, model) -> list[str]:
    """The :data:`COMPARED` arrays in which ``got`` (:meth:`CRunner.export`) and the project's
    ``model`` differ in a bit (shape, dtype or bytes)."""
    bad = []
    mine = _interface(model)
    for name in COMPARED:
        a, b = np.ascontiguousarray(got[name]), np.ascontiguousarray(mine[name])
        if a.shape != b.shape or a.dtype != b.dtype or a.tobytes() != b.tobytes():
            bad.append(name)
    return bad
