"""Compiled cells of CMAC filters (paper section 3, "Filter design", "Partitioning the input
space" and Fig. 2).

Filters are data (:mod:`learners.filters` builds and checks them): filter k is a conjunction of
factors, each quantizing one input component into cells, and its active cell is the mixed-radix
number of its factors' cells. The paper's design is one factor per filter: a Boolean returns its
value; a distance or speed in [0, 1] falls into n_c or n_c + 1 equal cells; an angle into n_c
circular cells, rotated or not by half a cell.

The factor kinds ``FAC_*`` are defined here, beside the one function that reads them
(:func:`factor_cell`): numba compiles them into the kernels as constants, so this module's
source is part of the kernel cache's key (:data:`soccer._numba_cache.KERNEL_SOURCES`).
"""

import math
from collections import namedtuple

from numba import njit

from soccer import _kernels as SK

# factor kinds of the compiled cell computation (:func:`factor_cell`); learners.filters builds them
FAC_BOOL = 0  # 1 if x >= 0.5 else 0
FAC_EQ = 1  # min(max(int(x * w + o), 0), n - 1): equal cells of width 1 / w, offset o cells
FAC_CIRC = 2  # int(floor(x / 2pi * w + o)) % n: equal circular cells, rotated by o cells
FAC_CUTS = 3  # number of cuts <= x
FAC_SCUTS = 4  # number of cuts <= s, s = x read in [-pi, pi)

TWO_PI = 2.0 * math.pi

#: The kernels' view of the filters (:class:`learners.filters.Filters`), the ``layout`` argument
#: of the kernels below: per filter k its factors ``fstart[k] .. fstart[k + 1] - 1``; per factor
#: its component, FAC_* kind, cells, width, offset and cut points ``cuts[fcut[f]:fcut[f + 1]]``
#: (int64 / float64 arrays). (Not :class:`soccer._layout.Layout`, a parameter vector's slots.)
FilterTable = namedtuple("FilterTable", ("fstart", "fcomp", "fkind", "fn", "fw", "fo", "fcut", "cuts"))


@njit(**SK.INLINE)
def factor_cell(x, layout, f):
    """The cell (int) of factor f of ``layout`` (FAC_*) for its input x (float64). Reads only
    what the factor's kind needs."""
    kind = layout.fkind[f]
    if kind == FAC_CIRC:
        return int(math.floor(x / TWO_PI * layout.fw[f] + layout.fo[f])) % layout.fn[f]
    if kind == FAC_EQ:
        c = int(x * layout.fw[f] + layout.fo[f])
        return min(max(c, 0), layout.fn[f] - 1)
    if kind == FAC_BOOL:
        return 1 if x >= 0.5 else 0
    if kind == FAC_SCUTS and x >= math.pi:
        x -= TWO_PI  # the signed angle in [-pi, pi)
    c = 0
    for m in range(layout.fcut[f], layout.fcut[f + 1]):
        if layout.cuts[m] <= x:
            c += 1
    return c


@njit(**SK.INLINE)  # inlined into the game loops: a call would copy the layout's 8 arrays
def active_cells(x, layout, cells):
    """cells int64 (z,) := the active cell f_k of every filter k for input x float64 (d,): the
    mixed-radix number of its factors' cells (:class:`learners.filters.Filters`)."""
    fstart, fcomp, fn = layout.fstart, layout.fcomp, layout.fn
    if fcomp.shape[0] == cells.shape[0]:  # one factor per filter (the paper's design): factor k
        for k in range(cells.shape[0]):
            cells[k] = factor_cell(x[fcomp[k]], layout, k)
        return
    for k in range(cells.shape[0]):
        f = fstart[k]  # the first factor alone (the paper's filters have no other)
        cell = factor_cell(x[fcomp[f]], layout, f)
        for f in range(f + 1, fstart[k + 1]):
            cell = cell * fn[f] + factor_cell(x[fcomp[f]], layout, f)
        cells[k] = cell
