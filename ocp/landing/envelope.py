"""The flight envelope an approach actually flies, as database inputs.

A database is used along trajectories, not on a uniform grid: the error that moves a
flown approach is the error at the ``(alpha, mach, delta_e)`` the aircraft passes
through. :func:`trajectory_envelope` samples a flown trajectory on a uniform time grid;
:func:`default_envelope` is that of the default scenario's optimum (the built-in
scenario, solved once: a few seconds with the model's compiled code cached), the
envelope of ``landing-opt aero validate``'s ``trajectory_rmse_pct``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ocp.landing.recipe import build_landing_ocp
from ocp.model.trajectory import Trajectory
from ocp.scenario import load_scenario

__all__ = ["ENVELOPE_DT_S", "trajectory_envelope", "default_envelope", "envelope_from_csv"]

#: Time step of the envelope samples, s (the project's ruler).
ENVELOPE_DT_S = 0.05


def trajectory_envelope(traj: Trajectory, dt_s: float = ENVELOPE_DT_S) -> np.ndarray:
    """``(alpha rad, mach, delta_e rad)`` of ``traj`` every ``dt_s`` s, shape (n, 3)."""
    if not (np.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"dt_s = {dt_s!r}: must be > 0 (s)")
    t = np.asarray(traj.t, float)
    grid = np.arange(t[0], t[-1] + 0.5 * dt_s, dt_s)
    grid = grid[grid <= t[-1]]
    cols = [np.interp(grid, t, traj[name]) for name in ("alpha", "mach", "delta_e")]
    return np.column_stack(cols)


def envelope_from_csv(path: str | Path, dt_s: float = ENVELOPE_DT_S) -> np.ndarray:
    """The envelope of a trajectory CSV (``solution.csv`` of a run folder)."""
    try:
        traj = Trajectory.from_csv(path)
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"{path}: not a trajectory CSV ({exc})") from None
    return trajectory_envelope(traj, dt_s)


def default_envelope(dt_s: float = ENVELOPE_DT_S) -> np.ndarray:
    """The envelope of the default scenario's optimal approach.

    Raises
    ------
    ValueError
        If the default OCP does not solve (its status in the message).
    """
    sol = build_landing_ocp(load_scenario()).solve()
    if not sol.success:
        raise ValueError(f"default optimum for the envelope: solver status {sol.status}")
    return trajectory_envelope(sol.trajectory, dt_s)
