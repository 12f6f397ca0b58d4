"""The layout of a kernel's float64 parameter vector: which setting sits at which index.

A kernel module declares its vector once, one line per parameter, and the index constants its
compiled code reads come out of that declaration::

    LP = Layout()
    LP_GAMMA = LP.slot("gamma")  # the discount factor

:func:`soccer.schema.pack` builds the vector from the typed settings by the same declaration
(a choice becomes its option's index, a flag 0 / 1, a per-team-size value the team's). Plain
Python without imports: the kernel modules import it, so it is one of the kernel cache's
sources (:data:`soccer._numba_cache.KERNEL_SOURCES`).
"""


class Layout:
    """The slots of one parameter vector, in index order. ``base``: a layout whose slots come
    first (kernels that share a part of their parameters read it at the same indices)."""

    def __init__(self, base: "Layout | None" = None):
        self.slots: list[tuple[str, object]] = list(base.slots) if base is not None else []

    def slot(self, key: str, of=None) -> int:
        """The next index, for the setting at the dotted field path ``key``; ``of``: a function of
        the whole settings object giving the value instead (a derived parameter)."""
        self.slots.append((key, of))
        return len(self.slots) - 1

    def index(self, key: str) -> int:
        return [k for k, _ in self.slots].index(key)

    @property
    def size(self) -> int:
        return len(self.slots)
