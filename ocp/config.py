"""Typed, range-checked configuration tables read from TOML.

Every configurable key is declared once as a :class:`Key` with a default, a unit and an
allowed range.  :func:`parse_table` turns a TOML table (a ``dict``) into plain Python
values, converting units at the edge (degrees -> radians, knots -> m/s, ...), and raises
:class:`ConfigError` with a one-line message naming the key, the offending value and the
allowed range.  Unknown keys are errors, never silently ignored.

A tunable is declared on the dataclass that uses it, with :func:`tunable` (one key) or
:func:`tunable_tuple` (a tuple field fed by several keys)::

    @dataclass(frozen=True)
    class ApproachSpec:
        glide_slope: float = tunable(3.0, "deg", 0.0, 10.0, doc="glide-path angle")

The field's default is the SI value of the declared default (here 3 deg in rad) and its
metadata carries the :class:`Key`; :func:`schema_of` collects the keys of a dataclass,
:func:`parse_dataclass` parses a table straight into it.

Units are given per key by ``unit``; a TOML value may also carry an explicit unit as a
``{value = 3.0, unit = "deg"}`` table or as a string ``"3 deg"``.  The library always
works in SI units and radians.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

__all__ = [
    "ConfigError",
    "Key",
    "UNIT_TO_SI",
    "parse_table",
    "load_toml",
    "to_si",
    "tunable",
    "tunable_tuple",
    "key_of",
    "schema_of",
    "field_values",
    "parse_dataclass",
    "show_value",
    "key_text",
    "path_text",
]

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration value is missing, unknown, of the wrong unit or out of range."""


# Conversion factors to SI for every unit accepted in a config file.  Grouped by the SI
# unit they convert to, so a value can only be given in a unit of the right dimension.
UNIT_TO_SI: dict[str, tuple[str, float]] = {
    # angle
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    # angular rate
    "rad/s": ("rad/s", 1.0),
    "deg/s": ("rad/s", math.pi / 180.0),
    # length
    "m": ("m", 1.0),
    "ft": ("m", 0.3048),
    "km": ("m", 1000.0),
    "nmi": ("m", 1852.0),
    "in": ("m", 0.0254),
    # speed
    "m/s": ("m/s", 1.0),
    "kt": ("m/s", 1852.0 / 3600.0),
    "ft/s": ("m/s", 0.3048),
    "km/h": ("m/s", 1.0 / 3.6),
    # acceleration
    "m/s^2": ("m/s^2", 1.0),
    "ft/s^2": ("m/s^2", 0.3048),
    # time
    "s": ("s", 1.0),
    "min": ("s", 60.0),
    # mass
    "kg": ("kg", 1.0),
    "lb": ("kg", 0.45359237),
    # force
    "N": ("N", 1.0),
    "kN": ("N", 1000.0),
    "lbf": ("N", 4.4482216152605),
    # area
    "m2": ("m2", 1.0),
    "ft2": ("m2", 0.09290304),
    # inertia
    "kg*m2": ("kg*m2", 1.0),
    "slug*ft2": ("kg*m2", 1.3558179483314),
    # dimensionless
    "-": ("-", 1.0),
    "1/s": ("1/s", 1.0),
}


def to_si(value: float, unit: str, si_unit: str, key: str) -> float:
    """Convert ``value`` given in ``unit`` to ``si_unit``; raise naming ``key`` on mismatch."""
    if unit not in UNIT_TO_SI:
        raise ConfigError(
            f"{key}: unknown unit {unit!r} (allowed for this key: {_units_for(si_unit)})"
        )
    target, factor = UNIT_TO_SI[unit]
    if target != si_unit:
        raise ConfigError(
            f"{key}: wrong unit {unit!r} for a value in {si_unit} (allowed: {_units_for(si_unit)})"
        )
    return float(value) * factor


def _units_for(si_unit: str) -> str:
    return ", ".join(u for u, (t, _) in UNIT_TO_SI.items() if t == si_unit)


@dataclass(frozen=True)
class Key:
    """Declaration of one configuration key.

    Parameters
    ----------
    default
        Default value, in ``unit`` (the unit users write), or ``None`` when required.
    unit
        Unit the value is written in by default (e.g. ``"deg"``); the parsed value is in the
        matching SI unit.  ``None`` for non-numeric keys (strings, booleans, lists).
    lo, hi
        Allowed range, in ``unit``, closed unless ``lo_open``.  ``None`` means unbounded on
        that side.
    choices
        Allowed values for string keys.
    kind
        ``"float"``, ``"int"``, ``"bool"``, ``"str"`` or ``"list"`` (list of floats).
    doc
        One-line description for documentation and ``--help`` text.
    lo_open
        The lower bound is excluded: the range is ``(lo, hi]``.
    values
        What each of ``choices`` parses to (same order), e.g. ``(None, True, False)`` for
        ``("auto", "on", "off")``; ``None``: a choice parses to itself.
    """

    default: Any
    unit: str | None = None
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] | None = None
    kind: str = "float"
    doc: str = ""
    lo_open: bool = False
    values: tuple[Any, ...] | None = None

    @property
    def si_unit(self) -> str | None:
        return None if self.unit is None else UNIT_TO_SI[self.unit][0]

    def si_bounds(self) -> tuple[float | None, float | None]:
        """``(lo, hi)`` converted to the SI unit (``None`` stays unbounded)."""
        factor = UNIT_TO_SI[self.unit or "-"][1]
        return (
            None if self.lo is None else self.lo * factor,
            None if self.hi is None else self.hi * factor,
        )

    def range_text(self) -> str:
        """The allowed values as messages show them: ``[0, 10] deg``, ``one of 'a', 'b'``
        (integer keys' bounds written out in full)."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)

        def bound(v: float) -> str:
            return str(int(v)) if self.kind == "int" and float(v).is_integer() else f"{v:g}"

        lo = "-inf" if self.lo is None else bound(self.lo)
        hi = "inf" if self.hi is None else bound(self.hi)
        unit = f" {self.unit}" if self.unit and self.unit != "-" else ""
        left = "(" if self.lo_open else "["
        return f"{left}{lo}, {hi}]{unit}"

    def parse(self, raw: Any, key: str) -> Any:
        """Parse one TOML value of this key (named ``key`` in messages) to SI."""
        return _parse_value(key, self, raw)


def show_value(raw: Any, limit: int = 60) -> str:
    """``repr(raw)`` on one line, cut to about ``limit`` characters (for messages)."""
    text = repr(raw)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def key_text(name: Any) -> str:
    """A TOML key as written in messages: plain keys as they are, others quoted."""
    if isinstance(name, str) and re.fullmatch(r"[A-Za-z0-9_.\-]+", name):
        return name
    return show_value(name)


def _split_unit(raw: Any, key: str, default_unit: str, allowed: str) -> tuple[Any, str]:
    """Accept ``3.0``, ``"3 deg"`` or ``{value = 3, unit = "deg"}``."""
    if isinstance(raw, Mapping):
        extra = set(raw) - {"value", "unit"}
        if extra or "value" not in raw:
            raise ConfigError(
                f"{key}: a unit table needs exactly 'value' and 'unit', got "
                f"{show_value(dict(raw))}; {allowed}"
            )
        return raw["value"], str(raw.get("unit", default_unit))
    if isinstance(raw, str):
        parts = raw.split()
        if len(parts) == 2:
            try:
                return float(parts[0]), parts[1]
            except ValueError:
                pass
        raise ConfigError(
            f"{key}: expected a number (optionally '<number> <unit>'), got {show_value(raw)}; "
            f"{allowed}"
        )
    return raw, default_unit


def _parse_value(key: str, spec: Key, raw: Any) -> Any:
    if spec.kind == "bool":
        if not isinstance(raw, bool):
            raise ConfigError(f"{key}: expected true or false, got {show_value(raw)}")
        return raw
    if spec.kind == "str":
        if not isinstance(raw, str):
            allowed = "" if spec.choices is None else f"; allowed: {spec.range_text()}"
            raise ConfigError(f"{key}: expected a string, got {show_value(raw)}{allowed}")
        if spec.choices is not None and raw not in spec.choices:
            raise ConfigError(
                f"{key}: value {show_value(raw)} not allowed; allowed: {spec.range_text()}"
            )
        if spec.choices is not None and spec.values is not None:
            return spec.values[spec.choices.index(raw)]
        return raw
    if spec.kind == "list":
        if not isinstance(raw, Sequence) or isinstance(raw, str):
            raise ConfigError(f"{key}: expected a list of numbers, got {show_value(raw)}")
        return [_parse_number(f"{key}[{i}]", spec, v) for i, v in enumerate(raw)]
    return _parse_number(key, spec, raw)


def _as_float(value: int | float) -> float:
    """``float(value)``; integers too large for a float become infinite."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _parse_number(key: str, spec: Key, raw: Any) -> float | int:
    declared = spec.unit or "-"
    allowed = f"allowed {spec.range_text()}"
    value, unit = _split_unit(raw, key, declared, allowed)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{key}: expected a number, got {show_value(raw)}; {allowed}")
    number = _as_float(value)
    if spec.kind == "int":
        if not number.is_integer() and math.isfinite(number):
            raise ConfigError(f"{key}: expected an integer, got {show_value(raw)}; {allowed}")
        if math.isfinite(number):
            value = int(value)
    if not math.isfinite(number):
        raise ConfigError(
            f"{key}: value {show_value(value)} is not finite; allowed range {spec.range_text()}"
        )
    # Range check in the key's declared unit, so the message speaks the user's unit.
    if unit != declared:
        try:
            si = to_si(number, unit, UNIT_TO_SI[declared][0], key)
        except ConfigError as exc:
            raise ConfigError(f"{exc}; got {show_value(raw)}, {allowed}") from None
        in_declared = si / UNIT_TO_SI[declared][1]
    else:
        in_declared = number
    below = spec.lo is not None and (
        in_declared <= spec.lo if spec.lo_open else in_declared < spec.lo
    )
    if below or (spec.hi is not None and in_declared > spec.hi):
        shown = f"{show_value(value)} {unit}" if unit != "-" else f"{show_value(value)}"
        raise ConfigError(f"{key}: value {shown} out of range; {allowed}")
    if spec.kind == "int":
        return int(value)
    return to_si(value, unit, UNIT_TO_SI[declared][0], key)


def parse_table(
    table: Mapping[str, Any] | None, schema: Mapping[str, Key], prefix: str
) -> dict[str, Any]:
    """Validate ``table`` against ``schema`` and return SI values for every key.

    Parameters
    ----------
    table
        The TOML table (may be ``None`` or empty: then all defaults apply).
    schema
        Declared keys.
    prefix
        Dotted name of the table, used in messages (``"wind.microburst"``).

    Raises
    ------
    ConfigError
        Unknown key, missing required key, wrong type or unit, value out of range.
    """
    if table is None:
        table = {}
    if not isinstance(table, Mapping):
        raise ConfigError(
            f"{prefix}: expected a table ([{prefix}] with keys {', '.join(sorted(schema))}), "
            f"got {show_value(table)}"
        )
    table = dict(table)
    unknown = sorted(set(table) - set(schema), key=str)
    if unknown:
        name = key_text(unknown[0])
        raise ConfigError(
            f"{prefix}.{name}: unknown key (allowed keys: {', '.join(sorted(schema))})"
        )
    out: dict[str, Any] = {}
    for name, spec in schema.items():
        key = f"{prefix}.{name}" if prefix else name
        if name in table:
            out[name] = _parse_value(key, spec, table[name])
        elif spec.default is None:
            raise ConfigError(f"{key}: required key is missing (allowed {spec.range_text()})")
        else:
            out[name] = _parse_value(key, spec, spec.default)
    return out


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file, turning every reading problem into a one-line :class:`ConfigError`
    naming the file (and, for syntax errors, the line)."""
    path = Path(path)
    name = path_text(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError as exc:
        raise ConfigError(f"{name}: file not found") from exc
    except IsADirectoryError as exc:
        raise ConfigError(f"{name}: is a folder, not a TOML file") from exc
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read the file ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{name}: not a TOML text file (byte {exc.object[exc.start]:#04x} at offset "
            f"{exc.start} is not UTF-8)"
        ) from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{name}: invalid TOML: {exc}") from exc
    except RecursionError as exc:
        raise ConfigError(f"{name}: invalid TOML: nested too deeply") from exc
    except ValueError as exc:  # e.g. a NUL character in the path
        raise ConfigError(f"{name}: not a valid path ({exc})") from exc


def path_text(path: str | Path) -> str:
    """A path as written in messages: as is, or quoted when it holds unprintable
    characters (a newline would break the one-line message)."""
    text = str(path)
    return text if text.isprintable() else show_value(text, limit=200)


# ----------------------------------------------------------------------------------------
# Tunables: keys declared on the dataclass fields that use them
# ----------------------------------------------------------------------------------------

#: Field-metadata entry holding the :class:`Key` of a :func:`tunable` field.
KEY_METADATA = "ocp.config.key"
#: Field-metadata entry holding the ``{toml name: Key}`` of a :func:`tunable_tuple` field.
KEYS_METADATA = "ocp.config.keys"


class _FromKey:
    """Sentinel: the field default is the SI value of the key's default."""

    def __repr__(self) -> str:
        return "FROM_KEY"


FROM_KEY: Any = _FromKey()


def _infer_kind(default: Any, choices: Any) -> str:
    if choices is not None or isinstance(default, str):
        return "str"
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    return "float"


def tunable(
    default: Any,
    unit: str | None = None,
    lo: float | None = None,
    hi: float | None = None,
    *,
    doc: str = "",
    choices: Sequence[str] | Mapping[str, Any] | None = None,
    kind: str | None = None,
    lo_open: bool = False,
    field_default: Any = FROM_KEY,
) -> Any:
    """A dataclass field declared as a configuration key (a ``dataclasses.Field``).

    Parameters
    ----------
    default, unit, lo, hi, doc, lo_open
        As in :class:`Key`: default, unit and range in the unit users write.
    choices
        Allowed strings; a mapping ``{choice: value}`` also says what each parses to
        (``{"auto": None, "on": True, "off": False}``).
    kind
        ``"float"``, ``"int"``, ``"bool"`` or ``"str"``; by default from ``default``
        (``str`` when ``choices`` are given).
    field_default
        The dataclass default.  By default the parsed (SI) value of ``default``, so
        ``tunable(3.0, "deg")`` defaults to 0.0524 rad; ``dataclasses.MISSING`` makes the
        field required; any other value is taken as is (for a key the owner converts).

    Returns
    -------
    dataclasses.Field
        Its metadata holds the :class:`Key` (:func:`key_of`) and the SI ``"unit"``.
    """
    values = None
    names = None
    if choices is not None:
        names = tuple(choices)
        if isinstance(choices, Mapping):
            values = tuple(choices.values())
    spec = Key(
        default,
        unit,
        lo,
        hi,
        names,
        kind or _infer_kind(default, choices),
        doc,
        lo_open,
        values,
    )
    if field_default is FROM_KEY:
        field_default = dataclasses.MISSING if default is None else spec.parse(default, "default")
    metadata = {KEY_METADATA: spec, "unit": spec.si_unit or ""}
    return dataclasses.field(default=field_default, metadata=metadata)


def tunable_tuple(**keys: Key) -> Any:
    """A tuple dataclass field fed by several keys, one per component, in order.

    ``w_bounds: tuple[float, float] = tunable_tuple(w_min=Key(0.0, ...), w_max=Key(...))``
    reads the TOML keys ``w_min`` and ``w_max``; the default is the tuple of their SI
    defaults.
    """
    if any(k.default is None for k in keys.values()):
        raise ValueError("tunable_tuple: every component needs a default")
    default = tuple(spec.parse(spec.default, name) for name, spec in keys.items())
    return dataclasses.field(default=default, metadata={KEYS_METADATA: dict(keys)})


def key_of(f: dataclasses.Field) -> Key | None:
    """The :class:`Key` a :func:`tunable` field carries, else ``None``."""
    return f.metadata.get(KEY_METADATA)


def _fields(cls: Any) -> tuple[dataclasses.Field, ...]:
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    return dataclasses.fields(cls)


def schema_of(
    cls: Any,
    *,
    only: Collection[str] | None = None,
    exclude: Collection[str] = (),
    rename: Mapping[str, str] | None = None,
) -> dict[str, Key]:
    """The keys declared on the fields of dataclass ``cls``, by TOML name, in field order.

    Parameters
    ----------
    only, exclude
        Field names to keep / to leave out.
    rename
        TOML name of a :func:`tunable` field when it differs from the field name
        (``{"aircraft_model": "model"}``); :func:`tunable_tuple` keys carry their own.
    """
    rename = rename or {}
    out: dict[str, Key] = {}
    for f in _fields(cls):
        if (only is not None and f.name not in only) or f.name in exclude:
            continue
        spec = key_of(f)
        if spec is not None:
            out[rename.get(f.name, f.name)] = spec
        elif KEYS_METADATA in f.metadata:
            out.update(f.metadata[KEYS_METADATA])
    return out


def field_values(
    cls: Any, values: Mapping[str, Any], *, rename: Mapping[str, str] | None = None
) -> dict[str, Any]:
    """Constructor keywords of ``cls`` from parsed TOML ``values`` (tuples assembled).

    Fields whose keys are absent from ``values`` are left out (their defaults apply).
    """
    rename = rename or {}
    out: dict[str, Any] = {}
    for f in _fields(cls):
        if key_of(f) is not None:
            name = rename.get(f.name, f.name)
            if name in values:
                out[f.name] = values[name]
        elif KEYS_METADATA in f.metadata:
            names = list(f.metadata[KEYS_METADATA])
            if all(n in values for n in names):
                out[f.name] = tuple(values[n] for n in names)
    return out


def parse_dataclass(cls: type[T], table: Mapping[str, Any] | None, prefix: str, **fixed: Any) -> T:
    """Parse the TOML ``table`` against the keys declared on ``cls`` and build it.

    ``fixed`` are further constructor keywords (fields not read from the table); a field
    named there is excluded from the table's schema.

    Raises
    ------
    ConfigError
        As :func:`parse_table`.
    """
    values = parse_table(table, schema_of(cls, exclude=fixed), prefix)
    return cls(**field_values(cls, values), **fixed)
