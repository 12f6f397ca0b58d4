"""CMAC filters over the soccer input vector (paper section 3, "Filter design" and Fig. 2), as data.

A filter maps a player's input vector to one active cell. Every filter here is a *conjunction of
factors*: each factor quantizes one input component (named as in :mod:`soccer.observation`)
into a few cells, and the filter's cell is the mixed-radix number of its
factors' cells, in the listed order (``cell = (c_1 * n_2 + c_2) * n_3 + c_3 ...``). The paper's own
design is the case of one factor per filter:

* ``single`` (the default, the paper's): two filters per input component, 32 (1 player) or 48
  (3 players): a Boolean twice (cells 0/1); a distance or the ball speed into n_c equal cells
  and into n_c + 1 cells offset by half a cell; an angle into n_c circular cells with a
  boundary at 0 and rotated by half a cell (so 359.9 deg and 0 deg share a cell).
* ``polar`` (a reading, after the paper's Discussion: "filters combining distance and angle
  input components"): each distance with its angle in two 2-D grids (n_c x n_c, and the
  offset (n_c + 1) x rotated n_c); the Booleans and the ball speed keep their single filters.

``learner.filters`` may also be a list of filter specifications (departures from the paper's
"input components are treated in a mutually independent way"), each one of:

* ``{factors: [FACTOR, ...]}``: one filter, the conjunction of the factors;
* ``{design: single | polar, n_c: N, with: [FACTOR, ...]}``: every filter of that design
  (``n_c`` defaults to ``learner.n_c``), each conjoined with the ``with`` factors (e.g.
  ``with: [{component: has_ball}]``: the paper's filters, each split by ball possession);
* ``{design: pairs, n_c: N}``: a generic family chosen without looking at the task: every pair
  of input components (i < j) as two 2-D tilings, the base one (each component's first filter
  of ``single``) and the offset one (each component's second filter).

A FACTOR is ``{component: NAME}`` plus, by the component's kind:

* bool: nothing (cells 0/1);
* dist (distances, ball speed; values in [0, 1]): ``cells: N`` equal cells (default n_c),
  ``offset: true`` for N + 1 cells offset by half a cell; or ``cuts: [..]`` (in the component's
  [0, 1] units) or ``cuts_units: [..]`` (in field units, divided by ``sim.dist_scale``'s
  distance): a value x is in cell "number of cuts <= x";
* angle (in [0, 2 pi) relative to the player's orientation): ``cells: N`` equal circular cells
  (default n_c), ``rotate: true`` to rotate them by half a cell; or ``cuts_deg: [..]``, signed
  degrees in (-180, 180): the angle is read as s in [-180, 180) (left positive) and its cell is
  "number of cuts <= s", so 8 cuts make 9 sectors, the back one split at 180 deg.

The compiled cell computation, and the factor kinds ``FAC_*`` it reads, are in
:mod:`learners._cmac_cells`; this module builds and checks the flat layout arrays it reads
(:class:`Filters`). Every error is one line naming the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from omegaconf import DictConfig, ListConfig, OmegaConf

from learners._cmac_cells import FAC_BOOL, FAC_CIRC, FAC_CUTS, FAC_EQ, FAC_SCUTS, FilterTable, active_cells
from soccer import observation
from soccer.schema import MISSING, Rule, integer, number, setting

#: the named designs ``learner.filters`` accepts as a string
DESIGNS = ("single", "polar")
#: the designs a list entry's ``design`` accepts
LIST_DESIGNS = ("single", "polar", "pairs")


def component_kinds(team_size: int) -> list[str]:
    """Kinds of the 16 (1 player) or 24 (3 players) input components, in observation order:
    "bool", "dist" (a distance or the ball speed), "angle" (:mod:`soccer.observation`)."""
    return observation.kinds(team_size)


@dataclass(frozen=True)
class Factor:
    """One factor: component index ``comp``, FAC_* ``kind``, ``n`` cells, width ``w`` and offset
    ``o`` (FAC_EQ / FAC_CIRC), ``cuts`` (FAC_CUTS / FAC_SCUTS, radians for the latter)."""

    comp: int
    kind: int
    n: int
    w: float = 0.0
    o: float = 0.0
    cuts: tuple[float, ...] = ()


@dataclass(frozen=True)
class Filters:
    """The flat layout of z filters, as :func:`learners._cmac_cells.active_cells` reads it.

    Filter k has the factors ``fstart[k] .. fstart[k + 1] - 1``. Per factor f (int64 / float64
    (F,)): ``fcomp`` input component, ``fkind`` FAC_* kind, ``fn`` cells, ``fw`` width, ``fo``
    offset, ``fcut`` (F + 1,) int64 start of its cut points in ``cuts`` float64 (M,).
    ``ncells`` int64 (z,): cells per filter (the product of its factors' cells).
    ``labels``: one readable name per filter (e.g. ``has_ball x ball_angle/9``)."""

    fstart: np.ndarray
    fcomp: np.ndarray
    fkind: np.ndarray
    fn: np.ndarray
    fw: np.ndarray
    fo: np.ndarray
    fcut: np.ndarray
    cuts: np.ndarray
    ncells: np.ndarray
    labels: tuple[str, ...]

    @property
    def z(self) -> int:
        return int(self.ncells.shape[0])

    @property
    def max_cells(self) -> int:
        return int(self.ncells.max())

    def arrays(self) -> tuple:
        """(fstart, fcomp, fkind, fn, fw, fo, fcut, cuts): what the kernels take."""
        return self.fstart, self.fcomp, self.fkind, self.fn, self.fw, self.fo, self.fcut, self.cuts

    def cells(self, x: np.ndarray) -> np.ndarray:
        """Active cells int64 (z,) for one input vector x float64 (d,)."""
        out = np.zeros(self.z, np.int64)
        active_cells(np.asarray(x, np.float64), self.table(), out)
        return out

    def table(self) -> FilterTable:
        """The compiled kernels' :data:`~learners._cmac_cells.FilterTable` of these arrays."""
        return FilterTable(*self.arrays())


def _filters(groups: list[tuple[str, list[Factor]]]) -> Filters:
    fstart, fcomp, fkind, fn, fw, fo, fcut, cuts, ncells, labels = [0], [], [], [], [], [], [0], [], [], []
    for label, factors in groups:
        cells = 1
        for f in factors:
            fcomp.append(f.comp)
            fkind.append(f.kind)
            fn.append(f.n)
            fw.append(f.w)
            fo.append(f.o)
            cuts.extend(f.cuts)
            fcut.append(len(cuts))
            cells *= f.n
        fstart.append(len(fcomp))
        ncells.append(cells)
        labels.append(label)
    i8 = lambda v: np.array(v, np.int64)  # noqa: E731
    f8 = lambda v: np.array(v, np.float64)  # noqa: E731
    return Filters(i8(fstart), i8(fcomp), i8(fkind), i8(fn), f8(fw), f8(fo), i8(fcut), f8(cuts), i8(ncells),
                   tuple(labels))


def _base(comp: int, kind: str, n_c: int, second: bool) -> Factor:
    """The paper's first (``second`` False) or second filter of a component, as one factor."""
    if kind == "bool":
        return Factor(comp, FAC_BOOL, 2)
    if kind == "dist":
        return Factor(comp, FAC_EQ, n_c + 1, float(n_c), 0.5) if second else Factor(comp, FAC_EQ, n_c, float(n_c), 0.0)
    return Factor(comp, FAC_CIRC, n_c, float(n_c), 0.5 if second else 0.0)


def _name(team_size: int, f: Factor) -> str:
    comp = observation.components(team_size)[f.comp].name
    tag = {FAC_BOOL: "", FAC_EQ: f"/{f.n}" + ("+" if f.o else ""), FAC_CIRC: f"/{f.n}" + ("r" if f.o else ""),
           FAC_CUTS: f"/{f.n}cut", FAC_SCUTS: f"/{f.n}sec"}[f.kind]
    return comp + tag


def _design(team_size: int, n_c: int, design: str) -> list[list[Factor]]:
    """The factor lists of the filters of a named design (module docstring)."""
    kinds = component_kinds(team_size)
    out: list[list[Factor]] = []
    if design == "pairs":
        for i, j in combinations(range(len(kinds)), 2):
            for second in (False, True):
                out.append([_base(i, kinds[i], n_c, second), _base(j, kinds[j], n_c, second)])
        return out
    c = 0
    while c < len(kinds):
        if design == "polar" and kinds[c] == "dist" and c + 1 < len(kinds) and kinds[c + 1] == "angle":
            for second in (False, True):
                out.append([_base(c, "dist", n_c, second), _base(c + 1, "angle", n_c, second)])
            c += 2
            continue
        for second in (False, True):
            out.append([_base(c, kinds[c], n_c, second)])
        c += 1
    return out


def _error(key: str, value: Any, allowed: str) -> ValueError:
    # a ValueError, not a SettingError: its key is whole already (learner.filters...), and the
    # learner's check puts "learner." before a SettingError's
    return ValueError(f"{key}: {value!r} is not allowed (allowed: {allowed})")


def _plain(value: Any) -> Any:
    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=True)
    return value


def _number_list(key: str, value: Any, low: float, high: float, unit: str) -> list[float]:
    ok = isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok or sorted(set(value)) != list(value) or not all(low < v < high for v in value):
        raise _error(key, value, f"a strictly increasing list of numbers in ({low:g}, {high:g}) {unit}")
    return [float(v) for v in value]


def _cells(key: str, value: Any) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 2:
        raise _error(key, value, "an integer >= 2")
    return int(value)


def _factor(team_size: int, n_c: int, dist_scale: float, spec: Any, key: str) -> Factor:
    spec = _plain(spec)
    comps = {c.name: c for c in observation.components(team_size)}
    if not isinstance(spec, dict) or "component" not in spec:
        raise _error(key, spec, "a mapping with a 'component' key")
    name = spec["component"]
    if name not in comps:
        raise _error(f"{key}.component", name, " | ".join(comps))
    comp = comps[name]
    allowed = {"bool": {"component"}, "dist": {"component", "cells", "offset", "cuts", "cuts_units"},
               "angle": {"component", "cells", "rotate", "cuts_deg"}}[comp.kind]
    for extra in spec:
        if extra not in allowed:
            raise _error(f"{key}.{extra}", spec[extra], f"a {comp.kind} component takes {' | '.join(sorted(allowed))}")
    if comp.kind == "bool":
        return Factor(comp.index, FAC_BOOL, 2)
    if comp.kind == "dist":
        if "cuts" in spec and "cuts_units" in spec:
            raise _error(f"{key}.cuts_units", spec["cuts_units"], "one of cuts | cuts_units")
        if "cuts" in spec or "cuts_units" in spec:
            if "cells" in spec or "offset" in spec:
                raise _error(key, spec, "cuts (or cuts_units) without cells / offset")
            if "cuts" in spec:
                cuts = _number_list(f"{key}.cuts", spec["cuts"], 0.0, 1.0, "(the component's units)")
            else:
                cuts = [v / dist_scale for v in _number_list(f"{key}.cuts_units", spec["cuts_units"], 0.0,
                                                             dist_scale, "field units")]
            return Factor(comp.index, FAC_CUTS, len(cuts) + 1, cuts=tuple(cuts))
        n = _cells(f"{key}.cells", spec.get("cells", n_c))
        offset = spec.get("offset", False)
        if not isinstance(offset, bool):
            raise _error(f"{key}.offset", offset, "true | false")
        return Factor(comp.index, FAC_EQ, n + 1, float(n), 0.5) if offset else Factor(comp.index, FAC_EQ, n, float(n), 0.0)
    if "cuts_deg" in spec:
        if "cells" in spec or "rotate" in spec:
            raise _error(key, spec, "cuts_deg without cells / rotate")
        cuts = _number_list(f"{key}.cuts_deg", spec["cuts_deg"], -180.0, 180.0, "degrees")
        return Factor(comp.index, FAC_SCUTS, len(cuts) + 1, cuts=tuple(math.radians(v) for v in cuts))
    n = _cells(f"{key}.cells", spec.get("cells", n_c))
    rotate = spec.get("rotate", False)
    if not isinstance(rotate, bool):
        raise _error(f"{key}.rotate", rotate, "true | false")
    return Factor(comp.index, FAC_CIRC, n, float(n), 0.5 if rotate else 0.0)


def _factor_list(team_size, n_c, dist_scale, value, key) -> list[Factor]:
    value = _plain(value)
    if not isinstance(value, list) or not value:
        raise _error(key, value, "a non-empty list of factors {component: NAME, ...}")
    return [_factor(team_size, n_c, dist_scale, v, f"{key}[{i}]") for i, v in enumerate(value)]


def make_filters(team_size: int, n_c: int, design: Any = "single", dist_scale: float | None = None,
                 max_cells: int = 1 << 22) -> Filters:
    """The filters of ``learner.filters`` = ``design`` (a DESIGNS name or a list of filter
    specifications: module docstring) for ``team_size`` players with ``n_c`` base cells.
    ``dist_scale``: what a distance is divided by (the field diagonal by default), for factors
    given in field units (``cuts_units``). ValueError (one line naming the key) on bad input."""
    if not isinstance(n_c, int) or isinstance(n_c, bool) or n_c < 2:
        raise _error("learner.n_c", n_c, "an integer >= 2")
    if dist_scale is None:
        dist_scale = math.hypot(4.0, 2.0)  # the default field's diagonal (sim.field, sim.dist_scale)
    design = _plain(design)
    groups: list[tuple[str, list[Factor]]] = []
    if isinstance(design, str):
        if design not in DESIGNS:
            raise _error("learner.filters", design, f"{' | '.join(DESIGNS)} | a list of filter specifications")
        groups = [("", fs) for fs in _design(team_size, n_c, design)]
    elif isinstance(design, list) and design:
        for i, spec in enumerate(design):
            key = f"learner.filters[{i}]"
            if not isinstance(spec, dict) or len({"factors", "design"} & set(spec)) != 1:
                raise _error(key, spec, "{factors: [...]} | {design: single | polar | pairs, n_c: N, with: [...]}")
            if "factors" in spec:
                if set(spec) != {"factors"}:
                    raise _error(key, spec, "{factors: [...]} alone")
                groups.append(("", _factor_list(team_size, n_c, dist_scale, spec["factors"], f"{key}.factors")))
                continue
            for extra in spec:
                if extra not in ("design", "n_c", "with"):
                    raise _error(f"{key}.{extra}", spec[extra], "design | n_c | with")
            if spec["design"] not in LIST_DESIGNS:
                raise _error(f"{key}.design", spec["design"], " | ".join(LIST_DESIGNS))
            nc = _cells(f"{key}.n_c", spec.get("n_c", n_c))
            extra_factors = (_factor_list(team_size, n_c, dist_scale, spec["with"], f"{key}.with")
                             if "with" in spec else [])
            groups += [("", fs + extra_factors) for fs in _design(team_size, nc, spec["design"])]
    else:
        raise _error("learner.filters", design, f"{' | '.join(DESIGNS)} | a non-empty list of filter specifications")
    groups = [(" x ".join(_name(team_size, f) for f in fs), fs) for _, fs in groups]
    filters = _filters(groups)
    if filters.max_cells > max_cells:
        raise _error("learner.filters", f"a filter of {filters.max_cells} cells", f"at most {max_cells} cells a filter")
    return filters


def reference_cell(filters: Filters, k: int, x: np.ndarray) -> int:
    """Filter k's cell for input x, in plain Python (the readable reference the compiled
    :func:`learners._cmac_cells.active_cells` is tested against)."""
    cell = 0
    for f in range(filters.fstart[k], filters.fstart[k + 1]):
        v = float(x[filters.fcomp[f]])
        kind, n, w, o = int(filters.fkind[f]), int(filters.fn[f]), float(filters.fw[f]), float(filters.fo[f])
        cuts = filters.cuts[filters.fcut[f]:filters.fcut[f + 1]]
        if kind == FAC_BOOL:
            c = 1 if v >= 0.5 else 0
        elif kind == FAC_EQ:
            c = min(max(int(v * w + o), 0), n - 1)
        elif kind == FAC_CIRC:
            c = int(math.floor(v / (2.0 * math.pi) * w + o)) % n
        else:
            s = v - 2.0 * math.pi if (kind == FAC_SCUTS and v >= math.pi) else v
            c = int(np.sum(cuts <= s))
        cell = cell * n + c
    return cell


# ---- the settings both CMAC learners share ------------------------------------------------------
from learners.base import LearnerConf  # noqa: E402


@dataclass
class CMACConf(LearnerConf):
    """The settings every CMAC learner has (the CMAC model, CMAC-Q): its filters and cells, the
    discount and the initial Q-values. A learner's schema subclasses it with its own defaults."""

    gamma: float = number(0.98, 0, 1, doc="paper: the discount factor")
    n_c: int = integer(MISSING, 2, doc="cells per filter (+1 for the offset distance/speed filters)")
    q_init: float = number(0.0, doc="paper: Q-values are initially zero")
    filters: Any = setting("single", Rule(" | ".join(DESIGNS) + " | a list of filter specifications"),
                           "paper: two filters per input component (single) | polar: 2-D (distance, angle) "
                           "filters | a list of filter specifications (module docstring)")

    def validate(self) -> None:
        make_filters(3, self.n_c, self.filters)  # its one-line errors (3 players: every component name)
