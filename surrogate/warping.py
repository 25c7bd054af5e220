"""Input warping by smoothed hinge features at known breakpoints.

A stationary kernel cannot represent a kink: a source built from piecewise-linear tables
(a JSBSim aircraft: ``CD0(alpha)`` with a corner at alpha = 0, ``|delta_e|`` drag) is
smooth only between its breakpoints. :class:`HingeWarp` appends, for every known
breakpoint ``b`` of input column ``j``, the feature

    h(x_j) = w softplus((x_j - b) / w) = max(x_j - b, 0) + w log(1 + exp(-|x_j - b| / w)),

a ramp rounded over the width ``w`` (raw units of column ``j``). A function with kinks
at the breakpoints is smooth (often linear) in the warped inputs ``z = (x, h_1, ...)``,
so the Kriging model fits ``z`` with one length scale per feature. The kink is rounded
by at most ``w ln 2`` times the slope change; derivatives stay exact (CasADi AD of the
same expression) and continuous.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["HingeWarp"]


@dataclass(frozen=True)
class HingeWarp:
    """Smoothed hinge features appended to the raw inputs.

    Attributes
    ----------
    columns : tuple of int
        Input column of each hinge (0-based).
    breakpoints : tuple of float
        Breakpoint of each hinge, raw units of its column.
    widths : tuple of float
        Rounding width of each hinge, raw units of its column, > 0.
    """

    columns: tuple[int, ...]
    breakpoints: tuple[float, ...]
    widths: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.columns)
        if len(self.breakpoints) != n or len(self.widths) != n:
            raise ValueError(
                f"HingeWarp: {n} columns, {len(self.breakpoints)} breakpoints and "
                f"{len(self.widths)} widths; they must have the same length"
            )
        for j, b, w in zip(self.columns, self.breakpoints, self.widths, strict=True):
            if int(j) != j or j < 0:
                raise ValueError(f"HingeWarp: column {j!r} must be an integer >= 0")
            if not (np.isfinite(b) and np.isfinite(w) and w > 0.0):
                raise ValueError(f"HingeWarp: breakpoint {b!r} / width {w!r} (need finite, w > 0)")

    @classmethod
    def from_breakpoints(
        cls, breakpoints: dict[int, Sequence[float]], widths: dict[int, float] | float
    ) -> HingeWarp:
        """From ``{column: [breakpoints]}`` and one width per column (or for all)."""
        cols, bps, ws = [], [], []
        for j in sorted(breakpoints):
            for b in sorted(float(v) for v in breakpoints[j]):
                cols.append(int(j))
                bps.append(b)
                ws.append(float(widths if np.isscalar(widths) else widths[j]))
        return cls(tuple(cols), tuple(bps), tuple(ws))

    @property
    def n_hinges(self) -> int:
        """Number of appended features."""
        return len(self.columns)

    def check_inputs(self, d: int) -> None:
        """Raise ``ValueError`` when a hinge refers to a column >= ``d``."""
        bad = [j for j in self.columns if j >= d]
        if bad:
            raise ValueError(f"HingeWarp: column(s) {bad} do not exist in inputs with {d} columns")

    def apply(self, X: ArrayLike) -> NDArray[np.float64]:
        """Warped inputs ``(N, d + n_hinges)`` of raw inputs ``X (N, d)``."""
        x = np.asarray(X, dtype=float)
        if not self.n_hinges:
            return x
        cols = [x]
        for j, b, w in zip(self.columns, self.breakpoints, self.widths, strict=True):
            cols.append((w * np.logaddexp(0.0, (x[:, j] - b) / w))[:, None])
        return np.hstack(cols)

    def apply_casadi(self, x: Any) -> Any:
        """Warped inputs of a CasADi column ``x (d, 1)``: ``(d + n_hinges, 1)``."""
        parts = [x]
        for j, b, w in zip(self.columns, self.breakpoints, self.widths, strict=True):
            t = x[j] - b
            parts.append(ca.fmax(t, 0.0) + w * ca.log1p(ca.exp(-ca.fabs(t) / w)))
        return ca.vertcat(*parts)

    def jacobian(self, X: ArrayLike) -> NDArray[np.float64]:
        """``dz/dx`` of shape ``(N, d + n_hinges, d)``."""
        x = np.asarray(X, dtype=float)
        n, d = x.shape
        jac = np.zeros((n, d + self.n_hinges, d))
        jac[:, np.arange(d), np.arange(d)] = 1.0
        for i, (j, b, w) in enumerate(
            zip(self.columns, self.breakpoints, self.widths, strict=True)
        ):
            jac[:, d + i, j] = 0.5 * (1.0 + np.tanh(0.5 * (x[:, j] - b) / w))  # sigmoid
        return jac

    def to_dict(self) -> dict[str, list]:
        """JSON-ready form (:meth:`from_dict` reads it)."""
        return {
            "columns": list(self.columns),
            "breakpoints": list(self.breakpoints),
            "widths": list(self.widths),
        }

    @classmethod
    def from_dict(cls, data: dict[str, list]) -> HingeWarp:
        """Inverse of :meth:`to_dict`."""
        return cls(
            tuple(int(j) for j in data["columns"]),
            tuple(float(b) for b in data["breakpoints"]),
            tuple(float(w) for w in data["widths"]),
        )

    def describe(self, names: Sequence[str] | None = None) -> str:
        """One line, e.g. ``"alpha at 0, 0.23 (w 0.002); delta_e at 0 (w 0.001)"``."""
        by: dict[int, list[tuple[float, float]]] = {}
        for j, b, w in zip(self.columns, self.breakpoints, self.widths, strict=True):
            by.setdefault(j, []).append((b, w))
        parts = []
        for j, items in by.items():
            name = names[j] if names is not None and j < len(names) else f"x{j}"
            bs = ", ".join(f"{b:g}" for b, _ in items)
            parts.append(f"{name} at {bs} (w {items[0][1]:g})")
        return "; ".join(parts) if parts else "none"
