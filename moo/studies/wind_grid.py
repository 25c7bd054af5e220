"""A grid over a wind model's parameters: ``"KW=5:25:9,X1=0:3000:7,XL=1000:6000:6"``.

Each part is ``name=start:stop:count`` (``count`` values from ``start`` to ``stop``
inclusive, evenly spaced; ``count = 1`` is ``start`` alone), in the SI unit of the wind
model's key (m/s, m; ``docs/reference/scenario.md``).  Any tunable parameter of the scenario's wind
model may be gridded; values must lie inside the key's range.  The first parameter is
the continuation axis of the survivability atlas (solved in order, each point warm from
the previous one).  Bad input raises :class:`~ocp.config.ConfigError` with one line
naming the part, the problem and what is allowed.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ocp.config import ConfigError, schema_of
from ocp.model.wind_field import WindField

__all__ = ["WindGrid", "parse_grid"]


@dataclass(frozen=True)
class WindGrid:
    """Named axes (in the order given) of a grid over wind-model parameters."""

    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    units: tuple[str, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def index_points(self) -> list[tuple[int, ...]]:
        """Every grid index, the first axis varying fastest within each line."""
        rest = itertools.product(*(range(n) for n in self.shape[1:]))
        return [(i, *r) for r in rest for i in range(self.shape[0])]

    def values(self, index: tuple[int, ...]) -> dict[str, float]:
        """The parameter values at ``index``."""
        return {n: float(a[i]) for n, a, i in zip(self.names, self.axes, index, strict=True)}

    def lines(self) -> list[list[tuple[int, ...]]]:
        """The continuation lines: along the first axis, one per combination of the
        others."""
        rest = itertools.product(*(range(n) for n in self.shape[1:]))
        return [[(i, *r) for i in range(self.shape[0])] for r in rest]

    def to_json(self) -> dict[str, list[float]]:
        return {n: [float(v) for v in a] for n, a in zip(self.names, self.axes, strict=True)}

    def slice_index(self, text: str | None) -> tuple[int, ...]:
        """Indices on axes 3, 4, ... of the plane the atlas figure shows: ``None`` or
        ``""`` their middle values, else ``"NAME=VALUE,..."`` (SI units) with each VALUE
        one of that axis's grid values (the others stay at their middle)."""
        index = [n // 2 for n in self.shape[2:]]
        if not text:
            return tuple(index)
        fixed = self.names[2:]
        for part in (p.strip() for p in str(text).split(",")):
            name, eq, val = part.partition("=")
            name = name.strip()
            if not eq or name not in fixed:
                allowed = ", ".join(fixed) or "none (a grid of one or two parameters)"
                raise ConfigError(
                    f"--slice part {part!r}: write NAME=VALUE with NAME a gridded parameter "
                    f"after the first two ({allowed})"
                )
            k = fixed.index(name)
            axis = self.axes[2 + k]
            try:
                v = float(val)
            except ValueError:
                v = math.nan
            hit = np.flatnonzero(np.isclose(axis, v, rtol=1e-9, atol=1e-9))
            if not hit.size:
                on_grid = ", ".join(f"{a:g}" for a in axis)
                raise ConfigError(
                    f"--slice part {part!r}: {name} = {val.strip()} is not on the grid "
                    f"(its values: {on_grid} {self.units[2 + k]})"
                )
            index[k] = int(hit[0])
        return tuple(index)


def parse_grid(text: str, wind: WindField) -> WindGrid:
    """The grid of ``text`` over the parameters of ``wind`` (see the module docstring)."""
    keys = schema_of(type(wind))
    allowed = ", ".join(keys)
    parts = [p.strip() for p in str(text).split(",")]
    if not text or not any(parts):
        raise ConfigError(f"--grid {text!r}: empty; write name=start:stop:count,...")
    names, axes, units = [], [], []
    for part in parts:
        name, eq, spec = part.partition("=")
        name = name.strip()
        fields = spec.split(":")
        if not eq or len(fields) != 3:
            raise ConfigError(f"--grid part {part!r}: write name=start:stop:count")
        if name not in keys:
            raise ConfigError(
                f"--grid part {part!r}: {name!r} is not a parameter of the {wind.name!r} "
                f"wind model; allowed {allowed}"
            )
        if name in names:
            raise ConfigError(f"--grid part {part!r}: {name!r} given twice")
        try:
            start, stop = float(fields[0]), float(fields[1])
            count = int(fields[2])
        except ValueError:
            raise ConfigError(
                f"--grid part {part!r}: start and stop must be numbers and count an integer"
            ) from None
        if count < 1:
            raise ConfigError(f"--grid part {part!r}: count {count} must be at least 1")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ConfigError(f"--grid part {part!r}: start and stop must be finite")
        key = keys[name]
        lo, hi = key.si_bounds()
        for v in (start, stop):
            below = lo is not None and (v <= lo if key.lo_open else v < lo)
            if below or (hi is not None and v > hi):
                raise ConfigError(
                    f"--grid part {part!r}: {name} = {v:g} outside the model's range "
                    f"{key.range_text()}"
                )
        names.append(name)
        axes.append(np.linspace(start, stop, count) if count > 1 else np.array([start]))
        units.append(key.si_unit or "-")
    return WindGrid(tuple(names), tuple(axes), tuple(units))
