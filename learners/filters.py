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
:mod:`learners._cmac_cells`; this module builds the flat layout arrays it reads
(:class:`Filters`). The grammar above is declared as pydantic models (a factor's model chosen
by its component's kind, :data:`FiltersSetting`); pydantic checks a specification, and its first
error is one line naming the key (``learner.filters[0].factors[1].cells``) and its allowed values.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from itertools import combinations
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

import numpy as np
from omegaconf import DictConfig, ListConfig, OmegaConf
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, TypeAdapter, ValidationError
from pydantic import ValidationInfo

from learners._cmac_cells import FAC_BOOL, FAC_CIRC, FAC_CUTS, FAC_EQ, FAC_SCUTS, FilterTable, active_cells
from soccer import observation
from soccer.schema import MISSING, TEAM_SIZES, Rule, integer, number, setting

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


# ---- the grammar of a list of filter specifications, checked by pydantic ------------------------
@dataclass(frozen=True)
class Allowed:
    """A grammar field's allowed values as an error line says them: a format string of the
    validation context (``{components}`` the team's component names, ``{dist_scale}``)."""

    text: str


def _increasing(low: float | str, high: float | str) -> AfterValidator:
    """A strictly increasing, non-empty list inside (low, high); a str bound names the context's
    value (``dist_scale``)."""
    def ok(values: list[float], info: ValidationInfo) -> list[float]:
        lo = info.context[low] if isinstance(low, str) else low
        hi = info.context[high] if isinstance(high, str) else high
        if not values or sorted(set(values)) != values or not all(lo < v < hi for v in values):
            raise ValueError("not a strictly increasing list inside the bounds")
        return values
    return AfterValidator(ok)


def _known(name: str, info: ValidationInfo) -> str:
    if name not in _components(info.context["team_size"]):
        raise ValueError("no such input component")
    return name


Cells = Annotated[Optional[Annotated[int, Field(ge=2)]], Allowed("an integer >= 2")]
Component = Annotated[str, AfterValidator(_known), Allowed("{components}")]
_STRICT = ConfigDict(extra="forbid", strict=True, frozen=True)


class _Factor(BaseModel):
    """One factor of a filter: ``{component: NAME, ...}`` (the module docstring)."""

    model_config = _STRICT
    what: ClassVar[str]
    component: Component

    def factor(self, comp: int, n_c: int, dist_scale: float) -> Factor:
        raise NotImplementedError


class BoolFactor(_Factor):
    what = "a bool component"

    def factor(self, comp, n_c, dist_scale):
        return Factor(comp, FAC_BOOL, 2)


class DistCells(_Factor):
    what = "a dist component"
    cells: Cells = None
    offset: Annotated[bool, Allowed("true | false")] = False

    def factor(self, comp, n_c, dist_scale):
        n = self.cells or n_c
        return Factor(comp, FAC_EQ, n + 1, float(n), 0.5) if self.offset else Factor(comp, FAC_EQ, n, float(n), 0.0)


class DistCuts(_Factor):
    what = "a dist component with cuts"
    cuts: Annotated[list[float], _increasing(0.0, 1.0),
                    Allowed("a strictly increasing list of numbers in (0, 1) (the component's units)")]

    def factor(self, comp, n_c, dist_scale):
        return Factor(comp, FAC_CUTS, len(self.cuts) + 1, cuts=tuple(self.cuts))


class DistCutsUnits(_Factor):
    what = "a dist component with cuts_units"
    cuts_units: Annotated[list[float], _increasing(0.0, "dist_scale"),
                          Allowed("a strictly increasing list of numbers in (0, {dist_scale:g}) field units")]

    def factor(self, comp, n_c, dist_scale):
        return Factor(comp, FAC_CUTS, len(self.cuts_units) + 1, cuts=tuple(v / dist_scale for v in self.cuts_units))


class AngleCells(_Factor):
    what = "an angle component"
    cells: Cells = None
    rotate: Annotated[bool, Allowed("true | false")] = False

    def factor(self, comp, n_c, dist_scale):
        n = self.cells or n_c
        return Factor(comp, FAC_CIRC, n, float(n), 0.5 if self.rotate else 0.0)


class AngleCuts(_Factor):
    what = "an angle component with cuts_deg"
    cuts_deg: Annotated[list[float], _increasing(-180.0, 180.0),
                        Allowed("a strictly increasing list of numbers in (-180, 180) degrees")]

    def factor(self, comp, n_c, dist_scale):
        return Factor(comp, FAC_SCUTS, len(self.cuts_deg) + 1, cuts=tuple(math.radians(v) for v in self.cuts_deg))


class UnknownFactor(_Factor):
    """A factor whose component is missing or unknown: its check names the component key."""

    what = "a factor"
    model_config = ConfigDict(extra="allow", strict=True, frozen=True)


def _factor_kind(value: Any) -> str | None:
    """The factor model of a mapping: its component's kind, and which keys choose the cells."""
    if not isinstance(value, dict):
        return None
    kind = _KIND.get(value.get("component"))
    if kind == "dist":
        return "dist-cuts" if "cuts" in value else "dist-units" if "cuts_units" in value else "dist"
    if kind == "angle":
        return "angle-cuts" if "cuts_deg" in value else "angle"
    return kind or "unknown"


FactorSpec = Annotated[Union[tuple(Annotated[m, Tag(t)] for t, m in {
    "bool": BoolFactor, "dist": DistCells, "dist-cuts": DistCuts, "dist-units": DistCutsUnits,
    "angle": AngleCells, "angle-cuts": AngleCuts, "unknown": UnknownFactor}.items())], Discriminator(_factor_kind)]
FactorList = Annotated[list[FactorSpec], Field(min_length=1)]
_FACTORS = Allowed("a non-empty list of factors {{component: NAME, ...}}")


class OneFilter(BaseModel):
    """``{factors: [FACTOR, ...]}``: one filter, the conjunction of the factors."""

    model_config = _STRICT
    what: ClassVar[str] = "{factors: [...]}"
    factors: Annotated[FactorList, _FACTORS]

    def groups(self, team_size: int, n_c: int, dist_scale: float) -> list[list[Factor]]:
        return [_factors(self.factors, team_size, n_c, dist_scale)]


class DesignFilters(BaseModel):
    """``{design: single | polar | pairs, n_c: N, with: [FACTOR, ...]}``: every filter of the
    design, each conjoined with the ``with`` factors."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, populate_by_name=True)
    what: ClassVar[str] = "{design: ..., n_c: N, with: [...]}"
    design: Annotated[Literal[LIST_DESIGNS], Allowed(" | ".join(LIST_DESIGNS))]
    n_c: Cells = None
    with_: Annotated[Optional[FactorList], Field(alias="with"), _FACTORS] = None

    def groups(self, team_size: int, n_c: int, dist_scale: float) -> list[list[Factor]]:
        extra = _factors(self.with_, team_size, n_c, dist_scale) if self.with_ else []
        return [fs + extra for fs in _design(team_size, self.n_c or n_c, self.design)]


def _entry_kind(value: Any) -> str | None:
    if not isinstance(value, dict):
        return None
    return "one" if "factors" in value else "designs" if "design" in value else None


_ENTRY = "{factors: [...]} | {design: single | polar | pairs, n_c: N, with: [...]}"
_WHOLE = f"{' | '.join(DESIGNS)} | a non-empty list of filter specifications"
FilterSpec = Annotated[Union[Annotated[OneFilter, Tag("one")], Annotated[DesignFilters, Tag("designs")]],
                       Discriminator(_entry_kind)]
FiltersSetting = Annotated[
    Union[Annotated[Literal[DESIGNS], Tag("name")], Annotated[list[FilterSpec], Field(min_length=1), Tag("list")]],
    Discriminator(lambda v: "name" if isinstance(v, str) else "list" if isinstance(v, list) else None)]
_GRAMMAR = TypeAdapter(FiltersSetting)
#: the models of the tags pydantic puts into an error's location (no tag is a key of the grammar)
_TAGS = {"bool": BoolFactor, "dist": DistCells, "dist-cuts": DistCuts, "dist-units": DistCutsUnits,
         "angle": AngleCells, "angle-cuts": AngleCuts, "unknown": UnknownFactor, "one": OneFilter,
         "designs": DesignFilters, "name": None, "list": None}


@functools.cache
def _components(team_size: int) -> dict[str, observation.Component]:
    return {c.name: c for c in observation.components(team_size)}


#: every component's kind by its name (the same at every team size)
_KIND = {c.name: c.kind for c in observation.components(max(TEAM_SIZES))}


def _factors(specs, team_size: int, n_c: int, dist_scale: float) -> list[Factor]:
    comps = _components(team_size)
    return [s.factor(comps[s.component].index, n_c, dist_scale) for s in specs]


def _error(key: str, value: Any, allowed: str) -> ValueError:
    # a ValueError, not a SettingError: its key is whole already (learner.filters...), and the
    # learner's check puts "learner." before a SettingError's
    return ValueError(f"{key}: {value!r} is not allowed (allowed: {allowed})")


def _one_line(exc: ValidationError, value: Any, context: dict) -> ValueError:
    """pydantic's first error in the grammar as one line: the key (``learner.filters[0].factors[1]
    .cells``), the value given there, and that key's allowed values."""
    err = exc.errors()[0]
    key, node, owner, allowed, item = "learner.filters", value, None, _WHOLE, _ENTRY
    for part in err["loc"]:
        if isinstance(part, str) and part in _TAGS:
            owner = _TAGS[part]
            continue
        if isinstance(part, int):
            key, node, allowed = f"{key}[{part}]", node[part], item
            continue
        key += f".{part}"
        node = node.get(part) if isinstance(node, dict) else None
        field = next((f for n, f in owner.model_fields.items() if (f.alias or n) == part), None)
        if field is None:  # a key the model lacks
            takes = " | ".join(f.alias or n for n, f in owner.model_fields.items())
            return _error(key, node, f"{owner.what} takes {takes}")
        text = next((m.text for m in field.metadata if isinstance(m, Allowed)), "?")
        allowed = text.format(components=" | ".join(_components(context["team_size"])), **context)
        owner, item = None, "a factor {component: NAME, ...}"
    if err["type"] == "missing":
        return ValueError(f"{key}: missing (allowed: {allowed})")
    return _error(key, node, allowed)


def _plain(value: Any) -> Any:
    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=True)
    return value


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
    context = {"team_size": team_size, "dist_scale": dist_scale}
    try:
        spec = _GRAMMAR.validate_python(design, context=context)
    except ValidationError as exc:
        raise _one_line(exc, design, context) from None
    if isinstance(spec, str):
        factor_lists = _design(team_size, n_c, spec)
    else:
        factor_lists = [fs for entry in spec for fs in entry.groups(team_size, n_c, dist_scale)]
    filters = _filters([(" x ".join(_name(team_size, f) for f in fs), fs) for fs in factor_lists])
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
    filters: Any = setting("single", Rule(_WHOLE),
                           "paper: two filters per input component (single) | polar: 2-D (distance, angle) "
                           "filters | a list of filter specifications (module docstring)")

    def validate(self) -> None:
        make_filters(3, self.n_c, self.filters)  # its one-line errors (3 players: every component name)
