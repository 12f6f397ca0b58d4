"""The layout of a kernel's float64 parameter vector: which setting sits at which index, and the
name a kernel reads it by.

A kernel module declares its vector once, one line per parameter, and reads it by name through
the vector's :attr:`Layout.record` (every field float64, in slot order, so the record is the
vector's own memory; :meth:`Layout.reader` gives it to a kernel)::

    PARAMS = Layout()
    PARAMS.slot("field.length")  # p.length, where p = named(params)
    named = PARAMS.reader()

:func:`soccer.schema.pack` builds the vector from the typed settings by the same declaration
(a choice becomes its option's index, a flag 0 / 1, a per-team-size value the team's). It
imports nothing of the project: the kernel modules import it, so it is one of the kernel cache's
sources (:data:`soccer._numba_cache.KERNEL_SOURCES`).
"""

import keyword
from collections import namedtuple

import numba
import numpy as np
from numba.extending import intrinsic
from numba.np.arrayobj import make_array


class Layout:
    """The slots of one parameter vector, in index order. ``base``: a layout whose slots come
    first (kernels that share a part of their parameters read it at the same indices)."""

    def __init__(self, base: "Layout | None" = None):
        self.slots: list[tuple[str, object]] = list(base.slots) if base is not None else []
        self.names: list[str] = list(base.names) if base is not None else []
        self._tuple = None  # values(): the namedtuple class of the names

    def slot(self, key: str, of=None) -> int:
        """The next index, for the setting at the dotted field path ``key``; ``of``: a function of
        the whole settings object giving the value instead (a derived parameter, ``key`` its
        name). Its name in :attr:`record` is the key's last part (a Python keyword with a
        trailing underscore: ``lambda_``)."""
        name = key.rsplit(".", 1)[-1]
        if keyword.iskeyword(name):
            name += "_"
        if name in self.names:
            raise ValueError(f"{key}: a parameter named {name!r} is declared already")
        self.slots.append((key, of))
        self.names.append(name)
        self._tuple = None
        return len(self.slots) - 1

    def index(self, key: str) -> int:
        return [k for k, _ in self.slots].index(key)

    @property
    def size(self) -> int:
        return len(self.slots)

    @property
    def record(self) -> np.dtype:
        """The vector as one record: a structured dtype of one float64 field per slot, named
        by :attr:`names`, in slot order (``vector.view(record)[0]``; a ``numpy.record``, so
        a field is an attribute in Python too). Aligned: numba reads an aligned record's fields
        as fast as a vector's entries, an unaligned one's slower (PIPE's games by about 8 %)."""
        return np.dtype((np.record, np.dtype([(name, np.float64) for name in self.names], align=True)))

    def reader(self):
        """A compiled function (a numba intrinsic) of a vector float64 (size,) C-contiguous: the
        vector as one :attr:`record`, the vector's own memory (what ``vector.view(record)[0]``
        gives), so that a field is one load, as an index is. The vector's data pointer, cast: no
        check of the sizes (:func:`soccer.schema.pack` builds every vector of this size), where
        numba's ``view`` checks them at each call with a branch raising ValueError; in a game
        loop's step that cost PIPE's training games 10-15 % and CMAC-Q's about 5 %.

        Without the JIT (``NUMBA_DISABLE_JIT=1``) it is :meth:`values`: the readable reference
        reads the same values from a namedtuple (a ``numpy.record``'s attribute costs about 3 us
        in Python, 15 times an index)."""
        if numba.config.DISABLE_JIT:
            return self.values
        record = numba.from_dtype(self.record)

        @intrinsic
        def as_record(typingctx, vector):
            if not (isinstance(vector, numba.types.Array) and vector.dtype == numba.float64
                    and vector.ndim == 1 and vector.layout == "C"):
                return None

            def codegen(context, builder, sig, args):
                data = make_array(sig.args[0])(context, builder, args[0]).data
                return builder.bitcast(data, context.get_value_type(record))

            return record(vector), codegen

        return as_record

    def fields(self, vector):
        """``vector`` float64 (size,) as a ``numpy.record`` of its :attr:`record`: the Python side's
        reader and writer by name (``fields(lp).gamma = 0.98`` writes the vector)."""
        return vector.view(self.record)[0]

    def values(self, vector):
        """The slots of ``vector`` float64 (size,) as a namedtuple of floats, field by field as
        :attr:`record` names them: what a kernel run without the JIT reads (a ``numpy.record``'s
        attribute costs about 3 us in Python, a namedtuple's a few dozen ns; made at each call,
        as a list's floats, a 1v1 no-JIT game runs within about 2 % of index reads)."""
        if self._tuple is None:
            self._tuple = namedtuple("Params", self.names)
        return self._tuple._make(vector.tolist())
