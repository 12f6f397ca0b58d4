"""CMAC filters over the soccer input vector (paper section 3, "Filter design" and Fig. 2).

Two filters per input component (32 filters for 1-player teams, 48 for 3): the compiled cell
computation is :func:`learners._cmac.filter_cell`; this module builds the layout arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learners import _cmac as CK
from soccer import observation


def component_kinds(team_size: int) -> list[str]:
    """Kinds of the 16 (1 player) or 24 (3 players) input components, in observation order:
    "bool", "dist" (a distance or the ball speed), "angle" (:mod:`soccer.observation`)."""
    return observation.kinds(team_size)


@dataclass(frozen=True)
class Filters:
    """Layout of the z filters: ``comp`` int64 (z,) input component, ``kind`` int64 (z,)
    FK_* kind, ``ncells`` int64 (z,) cells per filter; ``n_c`` cells of the base partition."""

    comp: np.ndarray
    kind: np.ndarray
    ncells: np.ndarray
    n_c: int

    @property
    def z(self) -> int:
        return int(self.comp.shape[0])

    @property
    def max_cells(self) -> int:
        return int(self.ncells.max())

    def cells(self, x: np.ndarray) -> np.ndarray:
        """Active cells int64 (z,) for one input vector x float64 (d,)."""
        out = np.zeros(self.z, np.int64)
        CK.active_cells(np.asarray(x, np.float64), self.comp, self.kind, self.n_c, out)
        return out


#: filter designs (``learner.filters``): "single" = two filters per input component (paper
#: section 3, the default); "polar" = each (distance, angle) pair of components shares two 2-D
#: filters instead of four 1-D ones (the paper's Discussion: "filters combining distance and
#: angle input components ... similar levels of performance"; a reading of issue 9)
DESIGNS = ("single", "polar")


def make_filters(team_size: int, n_c: int, design: str = "single") -> Filters:
    """Two filters per component: bool/bool, n_c / n_c + 1 (offset) cells, circular n_c cells
    with a boundary at 0 / rotated by half a cell. With ``design="polar"`` a distance followed
    by its angle (own goal, opponent goal, ball, both goals from the ball, every other player)
    gets two grid filters instead: n_c x n_c cells, and (n_c + 1) x n_c offset and rotated by
    half a cell; the Booleans and the ball speed keep their single filters.
    32 / 48 filters ("single"), 20 / 28 ("polar") for 1 / 3 players."""
    if n_c < 2:
        raise ValueError(f"learner.n_c: {n_c!r} is not allowed (allowed: an integer >= 2)")
    if design not in DESIGNS:
        raise ValueError(f"learner.filters: {design!r} is not allowed (allowed: {' | '.join(DESIGNS)})")
    pairs = {
        "bool": ((CK.FK_BOOL, 2), (CK.FK_BOOL, 2)),
        "dist": ((CK.FK_DIST, n_c), (CK.FK_DIST_OFF, n_c + 1)),
        "angle": ((CK.FK_ANGLE, n_c), (CK.FK_ANGLE_ROT, n_c)),
        "polar": ((CK.FK_POLAR, n_c * n_c), (CK.FK_POLAR_OFF, (n_c + 1) * n_c)),
    }
    kinds = component_kinds(team_size)
    comp, kind, ncells = [], [], []
    c = 0
    while c < len(kinds):
        name = kinds[c]
        if design == "polar" and name == "dist" and c + 1 < len(kinds) and kinds[c + 1] == "angle":
            name = "polar"
        for k, nc in pairs[name]:
            comp.append(c)
            kind.append(k)
            ncells.append(nc)
        c += 2 if name == "polar" else 1
    return Filters(np.array(comp, np.int64), np.array(kind, np.int64), np.array(ncells, np.int64), int(n_c))
