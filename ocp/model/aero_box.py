"""The valid input box of an aerodynamic model: the ``(alpha, mach, delta_e)`` ranges that
bound the aerodynamic database, the aircraft's OCP and the exact sources.

Conventions (SI, radians): inputs ``alpha`` (rad), ``mach`` (-), ``delta_e`` (rad, trailing
edge down positive); outputs ``CL``, ``CD`` (wind axes) and ``Cm``.  The model room owns the
type because the aircraft carries the box of its aerodynamics; the sources that answer in
it are :mod:`ocp.aero`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["AeroBox", "COEFFICIENTS", "INPUTS"]

INPUTS = ("alpha", "mach", "delta_e")
COEFFICIENTS = ("CL", "CD", "Cm")


@dataclass(frozen=True)
class AeroBox:
    """Valid input box of a source: ``lower[i] <= input_i <= upper[i]`` (rad, -, rad).

    A coordinate with ``lower == upper`` is fixed (e.g. a DATCOM case with one Mach).
    """

    alpha: tuple[float, float]
    mach: tuple[float, float]
    delta_e: tuple[float, float]

    def __post_init__(self) -> None:
        for name in INPUTS:
            lo, hi = getattr(self, name)
            if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
                raise ValueError(f"AeroBox.{name}: need finite lower <= upper, got ({lo}, {hi})")

    @property
    def lower(self) -> np.ndarray:
        """Lower corner, shape (3,)."""
        return np.array([self.alpha[0], self.mach[0], self.delta_e[0]], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper corner, shape (3,)."""
        return np.array([self.alpha[1], self.mach[1], self.delta_e[1]], dtype=float)

    @property
    def free(self) -> np.ndarray:
        """Mask of the coordinates that vary, shape (3,)."""
        return self.upper > self.lower

    def contains(self, X: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Which rows of ``X`` (n, 3) lie inside the box."""
        X = np.atleast_2d(X)
        return np.all((X >= self.lower - tol) & (X <= self.upper + tol), axis=1)
