"""The trajectories figure of the HTML reports: a few front designs flown, one line each."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ocp.model.trajectory import Trajectory
from ocp.plots.trajectories import new_figure, save_figure

__all__ = ["plot_front_trajectories"]


def plot_front_trajectories(
    trajs: Mapping[str, Trajectory], path: str | Path, a0: float, title: str = ""
) -> Path:
    """Altitude against distance (with the reference line descending at ``a0`` rad),
    angle of attack, elevator (degrees), throttle and acceleration against time."""
    fig = new_figure(10.0, 6.4)
    ax = fig.subplots(2, 3).ravel()
    for i, (label, tr) in enumerate(trajs.items()):
        c = "k" if label.startswith("exact") else f"C{i}"
        ax[0].plot(tr["x"], tr["h"], color=c, lw=1.2, label=label)
        ax[1].plot(tr.t, np.degrees(tr["alpha"]), color=c, lw=1.0)
        ax[2].plot(tr.t, np.degrees(tr["delta_e"]), color=c, lw=1.0)
        ax[3].plot(tr.t, tr["throttle"], color=c, lw=1.0)
        ax[4].plot(tr.t, tr["acc"], color=c, lw=1.0)
        ax[5].plot(tr.t, tr["V"], color=c, lw=1.0)
    if trajs:
        first = next(iter(trajs.values()))
        x = np.linspace(float(first["x"][0]), float(first["x"][-1]), 2)
        ax[0].plot(x, first["h"][0] - (x - x[0]) * np.tan(a0), "k:", lw=0.8, label="reference line")
    labels = [
        ("x (m)", "h (m)"),
        ("t (s)", "alpha (deg)"),
        ("t (s)", "delta_e (deg)"),
        ("t (s)", "throttle (-)"),
        ("t (s)", "acceleration (m/s$^2$)"),
        ("t (s)", "airspeed (m/s)"),
    ]
    for a, (xl, yl) in zip(ax, labels, strict=True):
        a.set_xlabel(xl, fontsize=8)
        a.set_ylabel(yl, fontsize=8)
        a.grid(True, alpha=0.3)
        a.tick_params(labelsize=7)
    ax[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    return save_figure(fig, path, dpi=90)
