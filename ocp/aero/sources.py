"""Exact aerodynamic sources other than JSBSim: DATCOM output, user callables, CSV tables.

Every class here satisfies :class:`ocp.aero.base.AeroSource`: inputs ``X`` (n, 3) =
(alpha [rad], mach [-], delta_e [rad]); :meth:`evaluate` returns ``{"CL", "CD", "Cm"}``
arrays of shape (n,) and raises ``ValueError`` naming the first point outside the box
(with its angles in degrees).

* :class:`DatcomSource` -- one Mach/altitude case of a Digital DATCOM output::

      CL = CL_basic(alpha) + D(CL)(delta_e)
      CD = CD_basic(alpha) + D(CD MIN)(delta_e) + D(CDI)(alpha, delta_e)
      Cm = CM_basic(alpha) + D(CM)(delta_e)

  interpolated with shape-preserving cubic Hermite (PCHIP, C1, exact at the table
  points, no overshoot: every value lies between its two neighbours in each direction).
* :class:`CallableSource` -- wraps ``fn(alpha, mach, delta_e) -> (CL, CD, Cm)``, with its
  exact derivatives when given (defined in :mod:`ocp.aero.callable_source`).
* :class:`TableSource` -- interpolates a gridded or scattered table, e.g. from CSV.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import ModuleType
from typing import Literal

import numpy as np

from ocp.aero.base import DYNAMIC_KEYS, check_points, dynamic_dict, refuse_points
from ocp.aero.callable_source import CallableSource
from ocp.aero.datcom import DatcomOutput, SymmetricFlap, read_datcom
from ocp.model.aero_box import COEFFICIENTS, AeroBox

__all__ = ["DatcomSource", "CallableSource", "TableSource", "check_points", "DYNAMIC_KEYS"]

_DATCOM_DYNAMIC = {"CLq": "CLQ", "Cmq": "CMQ", "CLadot": "CLAD", "Cmadot": "CMAD"}


def _interpolate() -> ModuleType:
    """:mod:`scipy.interpolate`, imported on first use: it takes about 0.4 s to import,
    and only DATCOM and table sources need it (not a process that evaluates a built
    database)."""
    import scipy.interpolate

    return scipy.interpolate


def _interp1(x: np.ndarray, y: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """PCHIP through (x, y) (constant for one point); x strictly increasing."""
    PchipInterpolator = _interpolate().PchipInterpolator  # noqa: N806 - scipy's name
    if x.size == 1:
        c = float(y[0])
        return lambda q: np.full(np.shape(q), c)
    return PchipInterpolator(x, y, extrapolate=True)


def _derivative(f: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """d f / d x of an :func:`_interp1` interpolant (exact: the PCHIP's own derivative)."""
    if isinstance(f, _interpolate().PchipInterpolator):
        return f.derivative()
    return lambda q: np.zeros(np.shape(q))


#: Step (rad) of the central difference of D(CDI) in alpha (the other terms are exact).
CDI_ALPHA_STEP = 1e-6


def _finite_run(x: np.ndarray, *ys: np.ndarray) -> np.ndarray:
    """Index of the longest contiguous run of rows where all ``ys`` are finite."""
    ok = np.all([np.isfinite(y) for y in ys], axis=0) & np.isfinite(x)
    best, start = (0, 0), None
    for i, flag in enumerate([*ok, False]):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    return np.arange(best[0], best[1])


class DatcomSource:
    """Exact source from one Mach/altitude case of a Digital DATCOM output.

    Parameters
    ----------
    output : DatcomOutput
        Parsed file (:func:`ocp.aero.datcom.read_datcom`).
    mach : float, optional
        Mach number of the case; may be omitted when the file has exactly one.
    altitude : float, optional
        Altitude of the case (m); needed only when several cases share the Mach number.
    name : str, optional
        Defaults to ``"datcom:<file name>@M<mach>"``.
    alpha_range_deg : (float, float), optional
        Restrict the alpha box (deg) to this sub-range of the table, e.g. to drop
        post-stall rows.  Default: the whole table.
    dynamic_alpha : float, default 0.0
        Angle of attack (rad) at which alpha-dependent dynamic derivatives (CLAD, CMAD)
        are taken (PCHIP between the printed alphas, clipped to their range).

    Notes
    -----
    Basic coefficients are interpolated in alpha over the longest run of rows where CL,
    CD and CM are all printed.  Without a symmetric-flap page the delta_e box is fixed at
    0; without dynamic derivatives they are 0.  Per-degree derivatives are converted to
    per radian (x 180/pi).  ``Cm`` is about the moment reference centre of the deck
    (XCG), coefficients refer to ``sref_m2`` and ``cbar_m``.
    """

    def __init__(
        self,
        output: DatcomOutput,
        mach: float | None = None,
        altitude: float | None = None,
        *,
        name: str | None = None,
        alpha_range_deg: tuple[float, float] | None = None,
        dynamic_alpha: float = 0.0,
    ) -> None:
        cases = [
            s
            for s in output.static
            if (mach is None or abs(s.condition.mach - mach) <= 1e-9)
            and (altitude is None or abs(s.condition.altitude_m - altitude) <= 0.01)
        ]
        if len(cases) != 1:
            avail = ", ".join(
                f"(mach={c.mach:g}, altitude={c.altitude_m:.2f} m)" for c in output.conditions
            )
            raise ValueError(
                f"{output.path}: {len(cases)} DATCOM cases match mach={mach}, "
                f"altitude={altitude} m; available: {avail}"
            )
        self.case = cases[0]
        cond = self.case.condition
        self.condition = cond
        self.mach = cond.mach
        self.sref_m2 = cond.sref_m2
        self.cbar_m = cond.cbar_m
        self.x_mrc_m = cond.x_mrc * cond.length_to_m
        self.name = name or f"datcom:{Path(output.path).name}@M{cond.mach:g}"
        self.flap = output.flap_case(cond)
        self.dynamic_page = output.dynamic_case(cond)

        a_deg = self.case.alpha_deg
        cl, cd, cm = self.case["CL"], self.case["CD"], self.case["CM"]
        keep = _finite_run(a_deg, cl, cd, cm)
        if alpha_range_deg is not None:
            lo, hi = alpha_range_deg
            if not (a_deg[keep[0]] - 1e-9 <= lo < hi <= a_deg[keep[-1]] + 1e-9):
                raise ValueError(
                    f"{self.name}: alpha_range_deg={alpha_range_deg} must lie in "
                    f"[{a_deg[keep[0]]:g}, {a_deg[keep[-1]]:g}] with lower < upper"
                )
        else:
            lo, hi = a_deg[keep[0]], a_deg[keep[-1]]
        a = np.radians(a_deg[keep])
        self._cl, self._cd, self._cm = (_interp1(a, y[keep]) for y in (cl, cd, cm))
        alpha_box = (math.radians(lo), math.radians(hi))

        zero = _interp1(np.zeros(1), np.zeros(1))
        self._dcl = self._dcm = self._dcd0 = zero
        self._cdi: Callable[[np.ndarray, np.ndarray], np.ndarray] = lambda a, d: np.zeros_like(a)
        delta_box = (0.0, 0.0)
        if self.flap is not None:
            d_deg = self.flap.delta_deg
            dcl, dcm, dcd = self.flap["D(CL)"], self.flap["D(CM)"], self.flap["D(CD MIN)"]
            k = _finite_run(d_deg, dcl, dcm, dcd)
            d = np.radians(d_deg[k])
            self._dcl, self._dcm, self._dcd0 = (_interp1(d, y[k]) for y in (dcl, dcm, dcd))
            delta_box = (float(d[0]), float(d[-1]))
            if self.flap.cdi is not None:
                self._cdi = self._cdi_interpolant(self.flap)
                ca = np.radians(self.flap.cdi_alpha_deg)
                alpha_box = (max(alpha_box[0], ca[0]), min(alpha_box[1], ca[-1]))
        self.box = AeroBox(alpha=alpha_box, mach=(cond.mach, cond.mach), delta_e=delta_box)
        self._dynamic = self._dynamic_values(dynamic_alpha)

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        mach: float | None = None,
        altitude: float | None = None,
        *,
        name: str | None = None,
        alpha_range_deg: tuple[float, float] | None = None,
        dynamic_alpha: float = 0.0,
    ) -> DatcomSource:
        """Read ``path`` with :func:`read_datcom` and build the source (same arguments)."""
        return cls(
            read_datcom(path),
            mach,
            altitude,
            name=name,
            alpha_range_deg=alpha_range_deg,
            dynamic_alpha=dynamic_alpha,
        )

    def _cdi_interpolant(self, f: SymmetricFlap) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        a, d, z = np.radians(f.cdi_alpha_deg), np.radians(f.cdi_delta_deg), f.cdi
        if not np.all(np.isfinite(z)):
            i, j = np.argwhere(~np.isfinite(z))[0]
            raise ValueError(
                f"{self.name}: D(CDI) missing at alpha={f.cdi_alpha_deg[i]:g} deg, "
                f"delta={f.cdi_delta_deg[j]:g} deg (line {f.cdi_line})"
            )
        if a.size == 1 or d.size == 1:
            g = _interp1(d, z[0]) if a.size == 1 else _interp1(a, z[:, 0])
            return (lambda aa, dd: g(dd)) if a.size == 1 else (lambda aa, dd: g(aa))
        PchipInterpolator = _interpolate().PchipInterpolator  # noqa: N806 - scipy's name
        along_alpha = PchipInterpolator(a, z, axis=0)

        def cdi(aa: np.ndarray, dd: np.ndarray) -> np.ndarray:
            # PCHIP in alpha (all delta columns at once), then, for each point, PCHIP in
            # delta through its own column values, evaluated from the PPoly coefficients.
            rows = along_alpha(aa)  # (n, n_delta)
            coef = PchipInterpolator(d, rows.T, axis=0).c  # (4, n_delta - 1, n)
            k = np.clip(np.searchsorted(d, dd, side="right") - 1, 0, d.size - 2)
            c = coef[:, k, np.arange(aa.size)]
            t = dd - d[k]
            return ((c[0] * t + c[1]) * t + c[2]) * t + c[3]

        return cdi

    def _dynamic_values(self, alpha: float) -> dict[str, float]:
        out = dict.fromkeys(DYNAMIC_KEYS, 0.0)
        page = self.dynamic_page
        if page is None:
            return out
        scale = 180.0 / math.pi if page.unit == "DEGREE" else 1.0
        for key, col in _DATCOM_DYNAMIC.items():
            if col not in page.table:
                continue
            k = _finite_run(page.alpha_deg, page[col])
            if k.size == 0:
                continue
            x = np.radians(page.alpha_deg[k])
            val = _interp1(x, page[col][k])(np.clip(alpha, x[0], x[-1]))
            out[key] = float(val) * scale
        return out

    def evaluate(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """CL, CD, Cm at rows of ``X`` (n, 3) = (alpha rad, mach, delta_e rad); each (n,)."""
        X = check_points(X, self.box, self.name)
        a, d = X[:, 0], X[:, 2]
        return {
            "CL": np.asarray(self._cl(a) + self._dcl(d), dtype=float),
            "CD": np.asarray(self._cd(a) + self._dcd0(d) + self._cdi(a, d), dtype=float),
            "Cm": np.asarray(self._cm(a) + self._dcm(d), dtype=float),
        }

    def gradient(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """d(CL, CD, Cm) / d(alpha, mach, delta_e) at rows of ``X`` (n, 3); each (n, 3).

        Exact derivatives of the PCHIP interpolants (``PchipInterpolator.derivative``);
        the alpha derivative of the 2-D ``D(CDI)`` term (PCHIP in alpha, then in delta
        through the interpolated column) by a central difference of ``CDI_ALPHA_STEP``
        (truncation ~1e-12 of its range), its delta derivative from the PCHIP pieces.
        The Mach column is 0 (one DATCOM case)."""
        X = check_points(X, self.box, self.name)
        a, d = X[:, 0], X[:, 2]
        h = CDI_ALPHA_STEP
        cdi_a = (self._cdi(a + h, d) - self._cdi(a - h, d)) / (2.0 * h)
        hd = 1e-6 * max(self.box.delta_e[1] - self.box.delta_e[0], 1e-3)
        cdi_d = (self._cdi(a, d + hd) - self._cdi(a, d - hd)) / (2.0 * hd)
        zero = np.zeros_like(a)
        return {
            "CL": np.column_stack([_derivative(self._cl)(a), zero, _derivative(self._dcl)(d)]),
            "CD": np.column_stack(
                [_derivative(self._cd)(a) + cdi_a, zero, _derivative(self._dcd0)(d) + cdi_d]
            ),
            "Cm": np.column_stack([_derivative(self._cm)(a), zero, _derivative(self._dcm)(d)]),
        }

    def dynamic_derivatives(self) -> dict[str, float]:
        """CLq, Cmq, CLadot, Cmadot per radian of q c/(2V) and alpha_dot c/(2V)."""
        return dict(self._dynamic)


_CSV_ALIASES = {
    "alpha": ("alpha_deg", "alpha_rad"),
    "mach": ("mach",),
    "delta_e": ("delta_e_deg", "delta_e_rad"),
    "CL": ("CL",),
    "CD": ("CD",),
    "Cm": ("Cm",),
}


class TableSource:
    """Interpolated table of (alpha, mach, delta_e) -> (CL, CD, Cm), gridded or scattered.

    Coordinates with a single value are fixed in the box.  If the points form a full
    tensor grid over the varying coordinates, :class:`~scipy.interpolate.RegularGridInterpolator`
    is used with ``method``; otherwise ``LinearNDInterpolator`` (piecewise linear on a
    Delaunay triangulation, ``method`` must be ``"linear"``), where points inside the box
    but outside the convex hull of the data raise ``ValueError``.

    Parameters
    ----------
    name : str
    points : array_like, shape (n, 3)
        (alpha rad, mach, delta_e rad).
    values : mapping
        ``"CL"``, ``"CD"``, ``"Cm"`` -> arrays of shape (n,).
    method : {"linear", "pchip", "cubic"}, default "linear"
        Grid interpolation (pchip/cubic need >= 4 points per varying axis).
    dynamic : mapping, optional
        Constant dynamic derivatives (per radian); missing keys are 0.
    row_lines : sequence of int, optional
        File line of each row, used in messages.
    """

    def __init__(
        self,
        name: str,
        points: np.ndarray,
        values: Mapping[str, np.ndarray],
        *,
        method: Literal["linear", "pchip", "cubic"] = "linear",
        dynamic: Mapping[str, float] | None = None,
        row_lines: Sequence[int] | None = None,
    ) -> None:
        P = np.asarray(points, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] == 0:
            raise ValueError(f"{name}: points must have shape (n>0, 3), got {P.shape}")
        Y = np.column_stack([np.asarray(values[k], dtype=float).reshape(-1) for k in COEFFICIENTS])
        if Y.shape[0] != P.shape[0]:
            raise ValueError(f"{name}: {Y.shape[0]} values for {P.shape[0]} points")
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(Y))):
            raise ValueError(f"{name}: points and values must be finite")
        if method not in ("linear", "pchip", "cubic"):
            raise ValueError(f"{name}: method={method!r} not in ('linear', 'pchip', 'cubic')")
        self.name = name
        self.box = AeroBox(*(tuple(map(float, (P[:, i].min(), P[:, i].max()))) for i in range(3)))
        self._free = np.flatnonzero(self.box.free)
        self._dynamic = dynamic_dict(dynamic, name)
        Q = P[:, self._free]
        label = (
            (lambda i: f"line {row_lines[i]}") if row_lines is not None else (lambda i: f"row {i}")
        )
        _, first, inverse = np.unique(Q, axis=0, return_index=True, return_inverse=True)
        if first.size < P.shape[0]:
            dup = int(np.flatnonzero(np.arange(P.shape[0]) != first[inverse.ravel()])[0])
            raise ValueError(
                f"{name}: duplicate point at {label(dup)} "
                f"(same as {label(int(first[inverse.ravel()[dup]]))})"
            )
        axes = [np.unique(Q[:, j]) for j in range(Q.shape[1])]
        self.gridded = int(np.prod([ax.size for ax in axes])) == P.shape[0]
        if self._free.size == 0:
            c = Y[0]
            self._interp = lambda q: np.tile(c, (q.shape[0], 1))
        elif self.gridded:
            if method != "linear" and min(ax.size for ax in axes) < 4:
                raise ValueError(f"{name}: method={method!r} needs >= 4 points per axis")
            idx = tuple(np.searchsorted(ax, Q[:, j]) for j, ax in enumerate(axes))
            grid = np.empty([ax.size for ax in axes] + [3])
            grid[idx] = Y
            self._interp = _interpolate().RegularGridInterpolator(tuple(axes), grid, method=method)
        else:
            if method != "linear":
                raise ValueError(f"{name}: scattered data support method='linear' only")
            self._interp = _interpolate().LinearNDInterpolator(Q, Y, rescale=True)

    @classmethod
    def from_csv(
        cls,
        path: str | Path,
        *,
        name: str | None = None,
        method: Literal["linear", "pchip", "cubic"] = "linear",
        mach: float | None = None,
        delta_e: float | None = None,
        dynamic: Mapping[str, float] | None = None,
    ) -> TableSource:
        """Read a CSV table (see docs/guides/datcom.md, "CSV format").

        Header (case-insensitive, any order, extra columns ignored): ``alpha_deg`` or
        ``alpha_rad``, ``mach``, ``delta_e_deg`` or ``delta_e_rad``, ``CL``, ``CD``, ``Cm``.
        Blank lines and lines starting with ``#`` are skipped.  A missing ``mach`` or
        ``delta_e_*`` column may be replaced by the constant ``mach`` / ``delta_e`` (rad).

        Raises
        ------
        ValueError
            Missing/duplicate columns, or a bad row (wrong field count, non-numeric or
            non-finite value), naming the file and line.
        """
        path = Path(path)
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header: list[str] | None = None
            rows: list[list[float]] = []
            lines: list[int] = []
            cols: dict[str, tuple[int, float]] = {}
            for fields in reader:
                ln = reader.line_num
                if not fields or not "".join(fields).strip() or fields[0].lstrip().startswith("#"):
                    continue
                if header is None:
                    header = [f.strip() for f in fields]
                    cols = cls._columns(path, ln, header, mach, delta_e)
                    continue
                if len(fields) != len(header):
                    raise ValueError(
                        f"{path}:{ln}: expected {len(header)} fields "
                        f"({','.join(header)}), got {len(fields)}"
                    )
                row = []
                for key in ("alpha", "mach", "delta_e", *COEFFICIENTS):
                    j, scale = cols[key]
                    if j < 0:
                        row.append(scale)
                        continue
                    try:
                        v = float(fields[j])
                    except ValueError:
                        raise ValueError(
                            f"{path}:{ln}: column {header[j]!r}: cannot parse "
                            f"{fields[j].strip()!r} as a number"
                        ) from None
                    if not math.isfinite(v):
                        raise ValueError(
                            f"{path}:{ln}: column {header[j]!r}: value {v} is not finite"
                        )
                    row.append(v * scale)
                rows.append(row)
                lines.append(ln)
        if header is None or not rows:
            raise ValueError(f"{path}: no {'header' if header is None else 'data rows'} found")
        A = np.array(rows)
        return cls(
            name or f"csv:{path.name}",
            A[:, :3],
            {k: A[:, 3 + i] for i, k in enumerate(COEFFICIENTS)},
            method=method,
            dynamic=dynamic,
            row_lines=lines,
        )

    @staticmethod
    def _columns(
        path: Path, ln: int, header: list[str], mach: float | None, delta_e: float | None
    ) -> dict[str, tuple[int, float]]:
        """Map each quantity to (column index or -1 for a constant, scale or constant)."""
        low = [h.lower() for h in header]
        out: dict[str, tuple[int, float]] = {}
        missing = []
        defaults = {"mach": mach, "delta_e": delta_e}
        for key, names in _CSV_ALIASES.items():
            hits = [n for n in names if n.lower() in low]
            if len(hits) > 1 or any(low.count(n.lower()) > 1 for n in hits):
                raise ValueError(f"{path}:{ln}: give exactly one of {names} columns, found {hits}")
            if hits:
                out[key] = (
                    low.index(hits[0].lower()),
                    math.pi / 180 if hits[0].endswith("_deg") else 1.0,
                )
            elif defaults.get(key) is not None:
                out[key] = (-1, float(defaults[key]))  # type: ignore[arg-type]
            else:
                missing.append(" or ".join(names))
        if missing:
            raise ValueError(
                f"{path}:{ln}: missing column(s) {', '.join(missing)}; header "
                f"has {header} (need alpha_deg|alpha_rad, mach, "
                f"delta_e_deg|delta_e_rad, CL, CD, Cm)"
            )
        return out

    def evaluate(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """CL, CD, Cm at rows of ``X`` (n, 3); each (n,)."""
        X = check_points(X, self.box, self.name)
        Y = np.asarray(self._interp(X[:, self._free]), dtype=float).reshape(X.shape[0], 3)
        nan = ~np.all(np.isfinite(Y), axis=1)
        refuse_points(
            X, nan, self.name, "inside the box but outside the convex hull of the scattered data"
        )
        return {k: Y[:, i].copy() for i, k in enumerate(COEFFICIENTS)}

    def dynamic_derivatives(self) -> dict[str, float]:
        """CLq, Cmq, CLadot, Cmadot (per radian)."""
        return dict(self._dynamic)
