"""Typed settings: every setting of the project declared once, checked by one mechanism.

A section of the configuration (``sim``, a learner's ``learner.*``, ``protocol``, ``mlflow``,
``ray``, ``report``, ...) is a dataclass whose fields are made by the functions below: each
field carries its type, its default, its allowed values and its documentation, side by side::

    gamma: float = number(0.98, 0, 1, doc="paper: the discount factor")

Each field's rule holds its allowed values twice over: as text for the error line and as the
pydantic annotation that checks them (``Annotated[float, Field(strict=True, ge=0, le=1)]``, a
``Literal`` of a choice's names, ...). :func:`check` turns a mapping (a composed ``DictConfig``,
a dict) into the dataclass's object: pydantic v2 checks every key, type and value (a
``TypeAdapter`` over a dataclass of the rules' types, made once per schema), and its first error
becomes :class:`SettingError`, one line naming the key and the allowed values
(``learner.gamma: 1.5 is not allowed (allowed: a number in [0, 1])``).
Checks across fields are the dataclass's ``validate()`` method (raising SettingError with the
key relative to the section). :func:`node` is the section as Hydra composes it (stored in its
ConfigStore, so composition itself rejects a value of the wrong type; :func:`allowed` gives
that error its allowed values). :func:`pack` builds a kernel's float64 parameter vector from
the typed settings by the vector's declared :class:`~soccer._layout.Layout`.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import keyword
import math
import typing
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from omegaconf import MISSING, DictConfig, OmegaConf, open_dict
from pydantic import AfterValidator, ConfigDict, Field, Strict, TypeAdapter, ValidationError
from typing_extensions import TypedDict

from soccer._layout import Layout

TEAM_SIZES = (1, 3)


class SettingError(ValueError):
    """A bad setting: one line ``<key>: <value> is not allowed (allowed: <allowed>)``."""

    def __init__(self, key: str, value: Any = None, allowed: str = "", text: str | None = None):
        self.key, self.value, self.allowed = key, value, allowed
        self.text = text if text is not None else f"{value!r} is not allowed (allowed: {allowed})"
        super().__init__(f"{key}: {self.text}")

    def under(self, prefix: str) -> "SettingError":
        """The same error with ``prefix`` before its key."""
        return SettingError(f"{prefix}{self.key}", self.value, self.allowed, self.text)


class UnknownSetting(SettingError):
    """A key the section does not have; ``allowed`` the keys it has."""

    def __init__(self, key: str, allowed: Sequence[str], where: str = "no such key"):
        self.keys = list(allowed)
        self.where = where
        super().__init__(key, None, ", ".join(allowed), f"{where} (allowed: {', '.join(allowed)})")

    def under(self, prefix: str) -> "UnknownSetting":
        return UnknownSetting(f"{prefix}{self.key}", self.keys, self.where)


# ---- allowed values of a setting -------------------------------------------------------------
@dataclass(frozen=True)
class Rule:
    """The allowed values of one setting: ``text`` for the error line, ``type`` the pydantic
    annotation that checks a value (``Any``: checked elsewhere, e.g. by the section's
    ``validate()``), ``code`` the value as a kernel reads it (a float; ``team_size`` for
    per-team-size values)."""

    text: str
    type: Any = Any
    code: Callable[..., float] = lambda value, team_size=None: float(value)


def setting(default: Any, rule: Rule, doc: str = "") -> Any:
    """A schema field: its default (a mutable one is copied for every object), its rule and its
    documentation. ``MISSING``: no default (the value comes from a conf file)."""
    meta = {"rule": rule, "doc": doc}
    if isinstance(default, (dict, list)):
        return dataclasses.field(default_factory=lambda: copy.deepcopy(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def section(schema: type, doc: str = "") -> Any:
    """A nested section (a dataclass of settings) with its defaults."""
    return dataclasses.field(default_factory=schema, metadata={"doc": doc})


def is_number(value) -> bool:
    """A finite int or float (not a Boolean)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


# strict: a Boolean is no number, a string no integer; a float setting takes an int (as a float)
_STRICT = {"strict": True}


def number(default: Any, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False, doc: str = "") -> Any:
    """A finite number in [lo, hi] (either end open or absent)."""
    if lo is not None and hi is not None:
        text = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    elif lo is not None:
        text = f"a number {'>' if lo_open else '>='} {lo:g}"
    else:
        text = "a number"
    bounds = {}
    if lo is not None:
        bounds["gt" if lo_open else "ge"] = lo
    if hi is not None:
        bounds["lt" if hi_open else "le"] = hi
    return setting(default, Rule(text, Annotated[float, Field(allow_inf_nan=False, **_STRICT, **bounds)]), doc)


def integer(default: Any, lo: int | None = None, doc: str = "") -> Any:
    """An integer >= lo (any integer if lo is None)."""
    bounds = {} if lo is None else {"ge": lo}
    return setting(default, Rule("an integer" if lo is None else f"an integer >= {lo}",
                                 Annotated[int, Field(**_STRICT, **bounds)]), doc)


def choice(default: Any, options: Sequence | type[IntEnum], doc: str = "") -> Any:
    """One of ``options``: an ``IntEnum`` (its members' names are the values, a kernel reads the
    member's value: the choice is declared once, where the kernel reads it) or a sequence of
    values (read by Python only; a kernel would read the index)."""
    if isinstance(options, type) and issubclass(options, IntEnum):
        enum = options
        names = tuple(m.name for m in enum)
        return setting(default, Rule(" | ".join(names), Literal[names],
                                     lambda v, team_size=None: float(enum[v].value)), doc)
    options = tuple(options)
    # Literal compares by ==: True would pass for 1, so a value's type must be an option's too
    kind = Annotated[Union[tuple({type(o) for o in options})], Strict()] if not all(
        isinstance(o, str) for o in options) else str
    return setting(default, Rule(" | ".join(map(str, options)), Annotated[kind, AfterValidator(_one_of(options))],
                                 lambda v, team_size=None: float(options.index(v))), doc)


def _one_of(options: tuple) -> Callable:
    def ok(value):
        if value not in options:
            raise ValueError("not an option")
        return value
    return ok


def flag(default: Any, doc: str = "") -> Any:
    """A Boolean; a kernel reads 0 or 1."""
    return setting(default, Rule("true | false", Annotated[bool, Field(**_STRICT)],
                                 lambda v, team_size=None: float(bool(v))), doc)


def text(default: Any, doc: str = "", optional: bool = False) -> Any:
    """A string (or null, if ``optional``)."""
    kind = Annotated[str, Field(**_STRICT)]
    return setting(default, Rule("null | a string", Optional[kind]) if optional else Rule("a string", kind), doc)


def optional(default: Any, inner: dataclasses.Field, doc: str = "") -> Any:
    """null, or a value allowed by the setting ``inner`` (e.g. ``integer(MISSING, 1)``)."""
    rule: Rule = inner.metadata["rule"]
    return setting(default, Rule(f"null | {rule.text}", Optional[rule.type]), doc)


def per_team(value, team_size: int):
    """A value that depends on the team size: ``{team1: x, team3: y}`` -> x or y."""
    if isinstance(value, (dict, DictConfig)) and f"team{team_size}" in value:
        return value[f"team{team_size}"]
    return value


def by_team_size(default: Any, inner: dataclasses.Field, doc: str = "") -> Any:
    """A value allowed by the setting ``inner`` (e.g. ``flag(MISSING)``), or one per team size
    ``{team1: ..., team3: ...}`` (read with :func:`per_team`; a kernel reads the team's)."""
    rule: Rule = inner.metadata["rule"]
    keys = ", ".join(f"team{n}: ..." for n in TEAM_SIZES)
    per = TypedDict("PerTeamSize", {f"team{n}": rule.type for n in TEAM_SIZES})  # type: ignore[misc]
    per.__pydantic_config__ = ConfigDict(extra="forbid")  # type: ignore[attr-defined]
    return setting(default, Rule(f"{rule.text}, or one per team size {{{keys}}}", Union[rule.type, per],
                                 lambda v, team_size=None: rule.code(per_team(v, team_size))), doc)


# ---- YAML keys and field names ----------------------------------------------------------------
# a YAML key that is a Python keyword (the paper's ``lambda``) is a field with a trailing "_"
def field_name(key: str) -> str:
    return f"{key}_" if keyword.iskeyword(key) else key


def key_name(name: str) -> str:
    return name[:-1] if name.endswith("_") and keyword.iskeyword(name[:-1]) else name


def keys(schema: type) -> list[str]:
    """The YAML keys of ``schema``'s fields."""
    return [key_name(f.name) for f in dataclasses.fields(schema)]


def _fields(schema: type) -> dict[str, dataclasses.Field]:
    return {key_name(f.name): f for f in dataclasses.fields(schema)}


def _nested(f: dataclasses.Field) -> type | None:
    """The dataclass of a nested section (a ``default_factory`` dataclass), else None."""
    factory = f.default_factory
    return factory if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory) else None


def _mapping_of(owner: type, f: dataclasses.Field) -> type | None:
    """X of a ``Dict[str, X]`` field of ``owner`` whose X is a dataclass, else None."""
    args = getattr(typing.get_type_hints(owner).get(f.name), "__args__", None)
    if args and len(args) == 2 and dataclasses.is_dataclass(args[1]):
        return args[1]
    return None


def allowed(schema: type | None, key: str) -> str:
    """The allowed values of the field ``key`` (a YAML key) of ``schema`` (for errors found by
    OmegaConf while composing): its rule's text, or the keys of a section."""
    f = _fields(schema).get(str(key)) if schema is not None and dataclasses.is_dataclass(schema) else None
    if f is None:
        return "?"
    if "rule" in f.metadata:
        return f.metadata["rule"].text
    sub = _nested(f)
    return f"a mapping of {', '.join(keys(sub))}" if sub else "?"


def doc(schema: type, key: str) -> str:
    """The documentation of the field ``key`` (dotted YAML keys) of ``schema``."""
    owner, parts = schema, key.split(".")
    for part in parts[:-1]:
        owner = _nested(_fields(owner)[part])
    return _fields(owner)[parts[-1]].metadata.get("doc", "")


# ---- the check: pydantic's, over a dataclass of the rules' types -----------------------------------
def _plain(data) -> dict:
    if isinstance(data, DictConfig):
        return OmegaConf.to_container(data, resolve=True)
    if dataclasses.is_dataclass(data):
        return {key_name(k): v for k, v in dataclasses.asdict(data).items()}
    return dict(data)


def _drop(schema: type, data: dict, ignore) -> dict:
    """``data`` without the keys ``schema`` lacks that ``ignore`` names (dotted; True: all)."""
    if not ignore:
        return data
    fields = _fields(schema)
    out = {}
    for key, value in data.items():
        f = fields.get(str(key))
        if f is None and (ignore is True or str(key) in ignore):
            continue
        sub = _nested(f) if f is not None else None
        if sub is not None and isinstance(value, Mapping):
            inner = ignore if ignore is True else {k[len(key) + 1:] for k in ignore if k.startswith(f"{key}.")}
            value = _drop(sub, dict(value), inner)
        out[key] = value
    return out


class _Absent:
    """The default of a checked field the data leaves out: the schema's own default applies."""

    def __repr__(self) -> str:
        return "<absent>"


_ABSENT = _Absent()


@functools.cache
def _checked(schema: type) -> type:
    """``schema`` as a dataclass pydantic checks: each field typed by its rule's annotation (a
    section by its own checked dataclass, a ``Dict[str, X]`` by X's), keyed by its YAML key, a
    field without a default (``MISSING``) required, an unknown key forbidden."""
    out = []
    for f in dataclasses.fields(schema):
        sub, entry = _nested(f), _mapping_of(schema, f)
        if sub is not None:  # a section left out: checked as an empty mapping (its MISSING fields: missing)
            kind = Annotated[_checked(sub), Field(validate_default=True)]
            default = dataclasses.field(default_factory=dict)
        else:
            rule = f.metadata.get("rule")  # none: a field a subclass sets (a learner's name)
            kind = dict[str, _checked(entry)] if entry is not None else \
                rule.type if rule is not None else typing.get_type_hints(schema)[f.name]
            required = f.default == MISSING and f.default_factory is dataclasses.MISSING
            default = dataclasses.MISSING if required else dataclasses.field(default=_ABSENT)
        if key_name(f.name) != f.name:
            kind = Annotated[kind, Field(alias=key_name(f.name))]
        out.append((f.name, kind) if default is dataclasses.MISSING else (f.name, kind, default))
    checked = dataclasses.make_dataclass(f"Checked{schema.__name__}", out)
    checked.__pydantic_config__ = ConfigDict(extra="forbid")  # type: ignore[attr-defined]
    return checked


@functools.cache
def _adapter(schema: type) -> TypeAdapter:
    return TypeAdapter(_checked(schema))


def _build(schema: type, checked):
    """The ``schema`` object of a checked one (a field the data left out: its own default)."""
    values = {}
    for f in dataclasses.fields(schema):
        value = getattr(checked, f.name)
        if value is _ABSENT:
            continue
        sub, entry = _nested(f), _mapping_of(schema, f)
        if sub is not None:
            value = _build(sub, value)
        elif entry is not None:
            value = {k: _build(entry, v) for k, v in value.items()}
        values[f.name] = value
    return schema(**values)


def _error(schema: type, data: Mapping, exc: ValidationError, where: str) -> SettingError:
    """pydantic's first error (an unknown key before others) as one line: the setting's YAML key,
    its value, and its rule's text."""
    errors = exc.errors()
    err = next((e for e in errors if e["type"] == "unexpected_keyword_argument"), errors[0])
    owner: Any = schema  # a schema, ("entry", X) for the keys of a Dict[str, X], or None (a leaf)
    parts: list[str] = []
    value: Any = data
    rule: Rule | None = None
    for part in err["loc"]:
        if owner is None:
            break  # inside the setting's value (a union's member, a list's item): the setting is named
        value = value.get(part) if isinstance(value, Mapping) else None
        if isinstance(owner, tuple):
            parts.append(str(part))
            owner = owner[1]
            continue
        f = _fields(owner).get(str(part))
        if f is None:
            return UnknownSetting(".".join([*parts, str(part)]), keys(owner), where)
        parts.append(str(part))
        rule = f.metadata.get("rule")
        sub, entry = _nested(f), _mapping_of(owner, f)
        owner = sub if sub is not None else ("entry", entry) if entry is not None else None
    key = ".".join(parts)
    if dataclasses.is_dataclass(owner) and not isinstance(value, Mapping):
        text = f"a mapping of {', '.join(keys(owner))}"
    else:
        text = rule.text if rule is not None else "?"
    if err["type"] == "missing":
        return SettingError(key, text=f"missing (allowed: {text})")
    return SettingError(key, value if parts else err.get("input"), text)


def _validate(obj) -> None:
    """The checks across keys: every section's ``validate()``, the inner sections' first (an
    error's key gets the section's key before it)."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        entries = value.items() if _mapping_of(type(obj), f) is not None else ()
        try:
            if dataclasses.is_dataclass(value):
                _validate(value)
            for k, v in entries:
                try:
                    _validate(v)
                except SettingError as exc:
                    raise exc.under(f"{k}.") from None
        except SettingError as exc:
            raise exc.under(f"{key_name(f.name)}.") from None
    validate = getattr(obj, "validate", None)
    if validate is not None:
        validate()


def check(schema: type, data, prefix: str = "", ignore: Collection[str] | bool = (),
          where: str = "no such key"):
    """``data`` (a mapping: a ``DictConfig``, a dict, or a dataclass object) as an object of
    ``schema``, every key, type and value checked by pydantic against the fields' rules, then
    the sections' ``validate()``: SettingError (one line naming ``prefix`` + the key and the
    allowed values) for the first bad one. ``ignore``: dotted keys to drop although ``schema``
    lacks them (True: every such key). ``where``: the words of an unknown key's error."""
    if type(data) is schema:
        return data
    try:
        plain = _drop(schema, _plain(data), ignore)
        try:
            checked = _adapter(schema).validate_python(plain)
        except ValidationError as exc:
            raise _error(schema, plain, exc, where) from None
        obj = _build(schema, checked)
        _validate(obj)
    except SettingError as exc:
        raise exc.under(prefix) from None
    return obj


def _owner(schema: type, dotted) -> type | None:
    """The dataclass holding the field at ``dotted`` (field names) of ``schema``."""
    owner: type | None = schema
    for part in str(dotted).split(".")[:-1]:
        f = _fields(owner).get(key_name(part)) if owner else None
        owner = _nested(f) if f is not None else None
        if owner is None:
            return None
    return owner


def node(schema: type) -> DictConfig:
    """``schema`` with its defaults as Hydra composes it (for its ConfigStore): typed (a value of
    the wrong type fails composition), with YAML keys (a keyword field ``lambda_`` is ``lambda``,
    untyped there; :func:`check` types it)."""
    cfg = OmegaConf.structured(schema)
    renamed = [f.name for f in dataclasses.fields(schema) if key_name(f.name) != f.name]
    if renamed:
        with open_dict(cfg):
            for name in renamed:
                cfg[key_name(name)] = OmegaConf.to_container(cfg, resolve=False)[name]
                del cfg[name]
    return cfg


# ---- kernel parameters ----------------------------------------------------------------------------
def _at(obj, dotted: str):
    for part in dotted.split("."):
        obj = getattr(obj, field_name(part)) if not isinstance(obj, Mapping) else obj[part]
    return obj


def _rule(schema: type, dotted: str) -> Rule:
    owner = _owner(schema, ".".join(field_name(p) for p in dotted.split(".")))
    return _fields(owner)[dotted.split(".")[-1]].metadata["rule"]


def pack(layout: Layout, settings, team_size: int | None = None, **values) -> np.ndarray:
    """The float64 vector of ``layout``: each slot's setting of ``settings`` (a schema's object or
    a mapping of its values; ``values`` supply slots that are not settings) as its rule codes it
    (a number as itself, a flag 0 / 1, a choice its member's value, a per-team-size value the
    ``team_size`` team's), or the slot's own function of ``settings``."""
    schema = type(settings) if dataclasses.is_dataclass(settings) else None
    out = np.zeros(layout.size, np.float64)
    for i, (key, of) in enumerate(layout.slots):
        if key in values:
            out[i] = values[key]
        elif of is not None:
            out[i] = of(settings)
        elif schema is not None:
            out[i] = _rule(schema, key).code(_at(settings, key), team_size)
        else:
            out[i] = float(_at(settings, key))
    return out


__all__ = ["MISSING", "Layout", "Rule", "SettingError", "UnknownSetting", "allowed", "by_team_size", "check",
           "choice", "doc", "flag", "integer", "is_number", "node", "number", "optional", "pack", "per_team",
           "section", "setting", "text", "TEAM_SIZES"]
