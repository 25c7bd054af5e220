"""The typed, immutable results of a DATCOM report (what :mod:`ocp.aero.datcom` reads):
tables, flight conditions and the static, dynamic and symmetric-flap pages.

Angles in degrees and lengths in the deck's ``DIM`` unit, as printed; NaN where DATCOM
prints a blank, ``NA``, ``NDM`` or an overflow field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Metres per unit of a deck's ``DIM`` length unit.
LENGTH_TO_M = {"FT": 0.3048, "IN": 0.0254, "M": 1.0, "CM": 0.01}

__all__ = [
    "DatcomParseError",
    "DatcomTable",
    "FlightCondition",
    "StaticLongitudinal",
    "DynamicDerivatives",
    "SymmetricFlap",
    "DatcomOutput",
]


class DatcomParseError(ValueError):
    """A DATCOM output file is truncated, corrupted or not in the expected format.

    The message reads ``"<file>:<line>: <what>"``; :attr:`path` and :attr:`line`
    (1-based) are kept as attributes.
    """

    def __init__(self, message: str, path: str, line: int) -> None:
        super().__init__(f"{path}:{line}: {message}")
        self.path = path
        self.line = line


@dataclass(frozen=True)
class DatcomTable:
    """A printed table: named columns of floats (NaN where blank, NA or NDM).

    Attributes
    ----------
    columns : tuple of str
        Column labels as printed (e.g. ``"ALPHA"``, ``"CL"``, ``"D(CL MAX)"``).
    data : numpy.ndarray, shape (n_rows, n_columns)
    line : int
        1-based line of the column header in the file.
    """

    columns: tuple[str, ...]
    data: np.ndarray
    line: int

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name``, shape (n_rows,)."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns are {self.columns}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    @property
    def n_rows(self) -> int:
        """Number of rows."""
        return int(self.data.shape[0])


@dataclass(frozen=True)
class FlightCondition:
    """Flight condition and reference dimensions printed on every result page.

    Lengths are in :attr:`length_unit` (the deck's ``DIM``), areas in its square,
    velocity in length unit per second, altitude in the length unit; NaN when blank.
    """

    mach: float
    altitude: float
    velocity: float
    pressure: float
    temperature: float
    reynolds: float
    sref: float
    cbar: float
    bref: float
    x_mrc: float
    z_mrc: float
    length_unit: str

    @property
    def length_to_m(self) -> float:
        """Metres per unit of :attr:`length_unit`."""
        return LENGTH_TO_M.get(self.length_unit, math.nan)

    @property
    def sref_m2(self) -> float:
        """Reference area (m^2)."""
        return self.sref * self.length_to_m**2

    @property
    def cbar_m(self) -> float:
        """Longitudinal reference length, the mean aerodynamic chord (m)."""
        return self.cbar * self.length_to_m

    @property
    def altitude_m(self) -> float:
        """Altitude (m)."""
        return self.altitude * self.length_to_m

    def same_as(self, other: FlightCondition) -> bool:
        """Same Mach and altitude (NaN altitudes compare equal)."""
        same_alt = (math.isnan(self.altitude) and math.isnan(other.altitude)) or math.isclose(
            self.altitude, other.altitude, rel_tol=1e-9, abs_tol=1e-9
        )
        return math.isclose(self.mach, other.mach, rel_tol=0, abs_tol=1e-9) and same_alt


@dataclass(frozen=True)
class _Page:
    condition: FlightCondition
    title: tuple[str, ...]
    line: int

    @property
    def configuration(self) -> str:
        """The title line naming the configuration (e.g. ``WING-BODY-...``), or ``""``."""
        return next((t for t in self.title if "CONFIGURATION" in t), "")

    @property
    def case_id(self) -> str:
        """The last title line, the deck's CASEID."""
        return self.title[-1] if self.title else ""


@dataclass(frozen=True)
class StaticLongitudinal(_Page):
    """Static coefficients versus alpha for one flight condition.

    Attributes
    ----------
    table : DatcomTable
        Columns as printed: ALPHA (deg), CD, CL, CM, CN, CA, XCP, CLA, CMA, CYB, CNB, CLB.
    derivative_unit : str
        ``"RADIAN"`` or ``"DEGREE"``: unit of CLA, CMA, ... (``DERIV RAD`` card).
    downwash : DatcomTable or None
        ALPHA, Q/QINF, EPSLON (deg), D(EPSLON)/D(ALPHA) when printed.
    """

    table: DatcomTable
    derivative_unit: str
    downwash: DatcomTable | None = None

    @property
    def alpha_deg(self) -> np.ndarray:
        """Angles of attack (deg), shape (n_alpha,)."""
        return self.table["ALPHA"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.table[name]


@dataclass(frozen=True)
class DynamicDerivatives(_Page):
    """Dynamic derivatives versus alpha (CLQ, CMQ, CLAD, CMAD, CLP, CYP, CNP, CNR, CLR).

    ``unit`` is ``"RADIAN"`` or ``"DEGREE"``; rates are non-dimensional, q c / (2 V).
    CLQ and CMQ are usually printed at the first alpha only (NaN elsewhere).
    """

    table: DatcomTable
    unit: str

    @property
    def alpha_deg(self) -> np.ndarray:
        """Angles of attack (deg), shape (n_alpha,)."""
        return self.table["ALPHA"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.table[name]


@dataclass(frozen=True)
class SymmetricFlap(_Page):
    """Increments of a symmetric flap (``$SYMFLP``) for one flight condition.

    Attributes
    ----------
    increments : DatcomTable
        DELTA (deg), D(CL), D(CM), D(CL MAX), D(CD MIN), (CLA)D, (CH)A, (CH)D as printed.
    derivative_unit : str
        Unit of (CLA)D, (CH)A, (CH)D (DATCOM prints ``PER DEGREE`` here).
    cdi_alpha_deg : numpy.ndarray or None, shape (n_alpha,)
    cdi_delta_deg : numpy.ndarray or None, shape (n_delta,)
    cdi : numpy.ndarray or None, shape (n_alpha, n_delta)
        Induced drag increment D(CDI) due to deflection.
    """

    increments: DatcomTable
    derivative_unit: str
    cdi_alpha_deg: np.ndarray | None = None
    cdi_delta_deg: np.ndarray | None = None
    cdi: np.ndarray | None = None
    cdi_line: int = 0

    @property
    def delta_deg(self) -> np.ndarray:
        """Deflections (deg), shape (n_delta,)."""
        return self.increments["DELTA"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.increments[name]


@dataclass(frozen=True)
class DatcomOutput:
    """All pages read from one DATCOM output file, in file order."""

    path: str
    static: tuple[StaticLongitudinal, ...]
    dynamic: tuple[DynamicDerivatives, ...]
    flaps: tuple[SymmetricFlap, ...]

    @property
    def conditions(self) -> list[FlightCondition]:
        """Flight conditions that have a static table, in file order."""
        return [s.condition for s in self.static]

    def _pick(
        self, pages: Sequence[_Page], what: str, mach: float | None, altitude: float | None
    ) -> list[_Page]:
        found = [
            p
            for p in pages
            if (mach is None or math.isclose(p.condition.mach, mach, rel_tol=0, abs_tol=1e-9))
            and (
                altitude is None
                or math.isclose(p.condition.altitude, altitude, rel_tol=1e-9, abs_tol=1e-9)
            )
        ]
        return found

    def static_case(
        self, mach: float | None = None, altitude: float | None = None
    ) -> StaticLongitudinal:
        """The unique static case at ``mach`` (and ``altitude``, in the file's unit).

        Raises ``ValueError`` when none or several match (listing the available cases).
        """
        found = self._pick(self.static, "static", mach, altitude)
        if len(found) != 1:
            cases = ", ".join(
                f"(mach={c.mach:g}, altitude={c.altitude:g} {c.length_unit})"
                for c in self.conditions
            )
            raise ValueError(
                f"{self.path}: {len(found)} static cases match mach={mach}, "
                f"altitude={altitude}; available: {cases or 'none'}"
            )
        return found[0]  # type: ignore[return-value]

    def dynamic_case(self, condition: FlightCondition) -> DynamicDerivatives | None:
        """Dynamic derivatives at the same Mach and altitude, or None."""
        return next((d for d in self.dynamic if d.condition.same_as(condition)), None)

    def flap_case(self, condition: FlightCondition) -> SymmetricFlap | None:
        """Symmetric-flap increments at the same Mach and altitude, or None."""
        return next((f for f in self.flaps if f.condition.same_as(condition)), None)


# --------------------------------------------------------------------------- parsing
