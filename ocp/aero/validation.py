"""Validation of a Kriging aerodynamic database against its exact source.

The Kriging means of an :class:`~ocp.aero.database.AeroDatabase` are compared with the
exact source on alpha x delta_e grids (:func:`error_map`), and summarised with the
database's own leave-one-out figures (:func:`validate_database`, the ``aero validate``
command).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ocp.aero.database import AeroDatabase
from ocp.model.aero_box import COEFFICIENTS

__all__ = ["ErrorMap", "error_map", "envelope_errors", "validate_database"]


@dataclass(frozen=True)
class ErrorMap:
    """Kriging vs exact source on an alpha x delta_e grid at one Mach.

    Attributes
    ----------
    alpha, delta_e : ndarray of shape (n_a,), (n_d,)
        Grid axes, rad.
    mach : float
    exact, predicted, std : ndarray of shape (n_a, n_d, 3)
        Exact coefficients, Kriging means and standard deviations (CL, CD, Cm).
    """

    alpha: np.ndarray
    delta_e: np.ndarray
    mach: float
    exact: np.ndarray
    predicted: np.ndarray
    std: np.ndarray

    @property
    def error(self) -> np.ndarray:
        """``predicted - exact``, shape (n_a, n_d, 3)."""
        return self.predicted - self.exact

    @property
    def exact_range(self) -> np.ndarray:
        """Range of each exact coefficient over the grid, shape (3,) (1 where flat)."""
        r = np.ptp(self.exact.reshape(-1, 3), axis=0)
        return np.where(r > 0.0, r, 1.0)


def _axis(lo: float, hi: float, n: int) -> np.ndarray:
    return np.array([lo]) if hi <= lo else np.linspace(lo, hi, n)


def error_map(
    db: AeroDatabase, source: Any, n_grid: int = 50, mach: float | None = None
) -> ErrorMap:
    """Kriging means vs ``source`` on an ``n_grid`` x ``n_grid`` alpha x delta_e grid.

    ``mach`` defaults to the middle of the database's Mach range.
    """
    if int(n_grid) != n_grid or n_grid < 2:
        raise ValueError(f"n_grid={n_grid!r}: must be an integer >= 2")
    lo, hi = db.box.mach
    m = 0.5 * (lo + hi) if mach is None else float(mach)
    if not lo - 1e-12 <= m <= hi + 1e-12:
        raise ValueError(f"mach={m!r} outside the database's Mach range [{lo:g}, {hi:g}]")
    a = _axis(*db.box.alpha, int(n_grid))
    d = _axis(*db.box.delta_e, int(n_grid))
    A, D = np.meshgrid(a, d, indexing="ij")
    X = np.column_stack([A.ravel(), np.full(A.size, m), D.ravel()])
    ex = source.evaluate(X)
    exact = np.column_stack([ex[c] for c in COEFFICIENTS]).reshape(a.size, d.size, 3)
    mean, std = db.predict(X, return_std=True)
    return ErrorMap(a, d, m, exact, mean.reshape(exact.shape), std.reshape(exact.shape))


def envelope_errors(db: AeroDatabase, source: Any, envelope: np.ndarray) -> tuple[np.ndarray, int]:
    """Kriging minus exact at the rows of ``envelope`` (n, 3), clipped to the database's
    box; and how many rows lay outside it in a free coordinate (alpha, Mach, delta_e)."""
    pts = np.atleast_2d(np.asarray(envelope, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] == 0:
        raise ValueError(f"envelope must have shape (n >= 1, 3); got {pts.shape}")
    box = db.box
    clipped = np.clip(pts, box.lower, box.upper)
    moved = np.any(np.abs(clipped - pts)[:, box.free] > 1e-12, axis=1)
    exact = source.evaluate(clipped)
    exact_y = np.column_stack([np.asarray(exact[c], float) for c in COEFFICIENTS])
    return db.predict(clipped) - exact_y, int(moved.sum())


def validate_database(
    db: AeroDatabase,
    source: Any,
    n_grid: int = 50,
    machs: Sequence[float] | None = None,
    envelope: np.ndarray | None = None,
) -> dict:
    """Accuracy of a database against its exact source.

    Parameters
    ----------
    db : AeroDatabase
    source : AeroSource
        The exact source (the truth).
    n_grid : int
        Grid points per axis over alpha x delta_e.
    machs : sequence of float or None
        Mach numbers of the grids (default: the middle of the box's Mach range).
    envelope : ndarray of shape (n, 3) or None
        Points ``(alpha rad, mach, delta_e rad)`` along a flown trajectory
        (:mod:`ocp.landing.envelope`); adds ``trajectory_rmse_pct`` and
        ``trajectory_max_err_pct`` per coefficient (percent of the same exact grid range
        as the grid errors) and ``envelope_points``, ``envelope_outside_box``.

    Returns
    -------
    dict
        ``source``, ``n_samples``, ``n_grid``, ``machs`` and ``outputs`` -> per coefficient
        ``loo_rmse_pct``, ``loo_max_pct`` (percent of the sample range),
        ``grid_rmse_pct``, ``grid_max_err_pct`` (percent of the exact range over all
        grids), ``cond``, ``nugget``.
    """
    maps = [error_map(db, source, n_grid, m) for m in (machs or [None])]
    err = np.concatenate([e.error.reshape(-1, 3) for e in maps])
    exact = np.concatenate([e.exact.reshape(-1, 3) for e in maps])
    rng = np.ptp(exact, axis=0)
    rng = np.where(rng > 0.0, rng, 1.0)
    rmse = 100.0 * np.sqrt(np.mean(err**2, axis=0)) / rng
    mx = 100.0 * np.max(np.abs(err), axis=0) / rng
    outputs = {
        c: {
            "loo_rmse_pct": float(db.loo_rmse_pct[i]),
            "loo_max_pct": float(db.loo_max_pct[i]),
            "grid_rmse_pct": float(rmse[i]),
            "grid_max_err_pct": float(mx[i]),
            "cond": float(db.condition_number[i]),
            "nugget": float(db.nugget[i]),
        }
        for i, c in enumerate(COEFFICIENTS)
    }
    out = {
        "source": db.source_name,
        "n_samples": db.n_samples,
        "n_grid": int(n_grid),
        "machs": [e.mach for e in maps],
        "outputs": outputs,
    }
    if envelope is not None:
        e_err, outside = envelope_errors(db, source, envelope)
        t_rmse = 100.0 * np.sqrt(np.mean(e_err**2, axis=0)) / rng
        t_max = 100.0 * np.max(np.abs(e_err), axis=0) / rng
        for i, c in enumerate(COEFFICIENTS):
            outputs[c]["trajectory_rmse_pct"] = float(t_rmse[i])
            outputs[c]["trajectory_max_err_pct"] = float(t_max[i])
        out["envelope_points"] = int(e_err.shape[0])
        out["envelope_outside_box"] = outside
    return out
