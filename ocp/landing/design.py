"""The paper's design space: bounds of the initial condition (alpha(0), Ma(0), theta(0),
delta_e(0)), shared by the robustness benchmark of the OCP, the OCP-in-the-loop NSGA-II
and the paper's GA baseline.

The default box brackets the 737's trimmed 3-degree approach at 140 kt (alpha 4.4 deg,
Mach 0.21, theta 1.4 deg, elevator -0.13 rad): +-2.5 deg of angle of attack and attitude,
+-0.02 Mach (about +-13 kt) and +-0.07 rad of elevator.  Every corner is a flyable start
of an approach (inside the alpha and elevator limits, above 1.2 stall speeds).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ocp.config import (
    UNIT_TO_SI,
    ConfigError,
    Key,
    field_values,
    parse_table,
    schema_of,
    tunable_tuple,
)

__all__ = ["DesignBox", "DESIGN_NAMES", "design_box_from_config", "DEFAULT_DESIGN_BOX"]

DESIGN_NAMES = ("alpha0", "mach0", "theta0", "delta_e0")


@dataclass(frozen=True)
class DesignBox:
    """Lower and upper bounds of (alpha0 rad, mach0 -, theta0 rad, delta_e0 rad).

    The defaults (the ``[design]`` keys ``<name>_min`` and ``<name>_max``) are the
    paper's box around the 737's trimmed approach (:data:`DEFAULT_DESIGN_BOX`).
    """

    lower: tuple[float, float, float, float] = tunable_tuple(
        alpha0_min=Key(2.0, "deg", -5.0, 15.0, doc="lower bound of alpha(0)"),
        mach0_min=Key(0.19, "-", 0.05, 0.9, doc="lower bound of Ma(0)"),
        theta0_min=Key(-1.0, "deg", -15.0, 20.0, doc="lower bound of theta(0)"),
        delta_e0_min=Key(-0.2, "rad", -0.5, 0.5, doc="lower bound of delta_e(0)"),
    )
    upper: tuple[float, float, float, float] = tunable_tuple(
        alpha0_max=Key(7.0, "deg", -5.0, 15.0, doc="upper bound of alpha(0)"),
        mach0_max=Key(0.23, "-", 0.05, 0.9, doc="upper bound of Ma(0)"),
        theta0_max=Key(4.0, "deg", -15.0, 20.0, doc="upper bound of theta(0)"),
        delta_e0_max=Key(-0.06, "rad", -0.5, 0.5, doc="upper bound of delta_e(0)"),
    )

    def __post_init__(self) -> None:
        for name, lo, hi in zip(DESIGN_NAMES, self.lower, self.upper, strict=True):
            if not lo < hi:
                raise ValueError(f"design box {name}: lower {lo} must be below upper {hi}")

    @property
    def lower_array(self) -> np.ndarray:
        return np.asarray(self.lower, dtype=float)

    @property
    def upper_array(self) -> np.ndarray:
        return np.asarray(self.upper, dtype=float)

    def sample(self, n: int, seed: int) -> np.ndarray:
        """``n`` uniform random designs, shape (n, 4), reproducible for a seed."""
        rng = np.random.default_rng(seed)
        return self.lower_array + rng.random((n, 4)) * (self.upper_array - self.lower_array)


DEFAULT_DESIGN_BOX = DesignBox()


def design_box_from_config(table: Mapping[str, Any] | None, prefix: str = "design") -> DesignBox:
    """Parse a ``[design]`` table (bounds with units) into a :class:`DesignBox`."""
    schema = schema_of(DesignBox)
    b = field_values(DesignBox, parse_table(table, schema, prefix))
    for n, lo, hi in zip(DESIGN_NAMES, b["lower"], b["upper"], strict=True):
        if not lo < hi:
            unit = schema[f"{n}_min"].unit or "-"
            factor = UNIT_TO_SI[unit][1]
            shown = "" if unit == "-" else f" {unit}"
            raise ConfigError(
                f"{prefix}.{n}_min: must be below {prefix}.{n}_max ({n}_min = "
                f"{lo / factor:g}{shown}, {n}_max = {hi / factor:g}{shown})"
            )
    return DesignBox(**b)
