"""The layout of a kernel's float64 parameter vector: which setting sits at which index, and the
name a kernel reads it by.

A kernel module declares its vector once, one line per parameter. A kernel reads it either by
the index constants that come out of that declaration::

    LP = Layout()
    LP_GAMMA = LP.slot("gamma")  # the discount factor: lp[LP_GAMMA]

or by name, through the vector's :attr:`Layout.record` view (every field float64, in slot
order, so the view is the vector's own memory)::

    PARAMS = Layout()
    PARAMS.slot("field.length")  # p.length, p = params.view(PARAMS.record)[0]

:func:`soccer.schema.pack` builds the vector from the typed settings by the same declaration
(a choice becomes its option's index, a flag 0 / 1, a per-team-size value the team's). It
imports nothing of the project: the kernel modules import it, so it is one of the kernel cache's
sources (:data:`soccer._numba_cache.KERNEL_SOURCES`).
"""

from collections import namedtuple

import numpy as np


class Layout:
    """The slots of one parameter vector, in index order. ``base``: a layout whose slots come
    first (kernels that share a part of their parameters read it at the same indices)."""

    def __init__(self, base: "Layout | None" = None):
        self.slots: list[tuple[str, object]] = list(base.slots) if base is not None else []
        self.names: list[str] = list(base.names) if base is not None else []
        self._known: dict = {}  # values(): the namedtuple of each vector's bytes

    def slot(self, key: str, of=None) -> int:
        """The next index, for the setting at the dotted field path ``key``; ``of``: a function of
        the whole settings object giving the value instead (a derived parameter, ``key`` its
        name). Its name in :attr:`record` is the key's last part."""
        name = key.rsplit(".", 1)[-1]
        if name in self.names:
            raise ValueError(f"{key}: a parameter named {name!r} is declared already")
        self.slots.append((key, of))
        self.names.append(name)
        self._known.clear()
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

    def values(self, vector):
        """The slots of ``vector`` float64 (size,) as a namedtuple of its numpy float64s, field
        by field as :attr:`record` names them: a reader of the same values at Python's speed
        (a ``numpy.record``'s attribute costs about 3 us). Kept by the vector's bytes, since a
        kernel run without the JIT asks for it several times a step."""
        key = vector.tobytes()
        known = self._known.get(key)
        if known is None:
            if len(self._known) >= 64:  # a sweep's few parameter sets; never grows without bound
                self._known.clear()
            known = self._known[key] = _named_tuple(tuple(self.names))._make(vector)
        return known


_TUPLES: dict = {}


def _named_tuple(names: tuple):
    if names not in _TUPLES:
        _TUPLES[names] = namedtuple("Params", names)
    return _TUPLES[names]
