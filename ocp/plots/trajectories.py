"""Figures of trajectories: altitude profile with glide path and microburst, and the time
histories of airspeed, alpha, theta, elevator, throttle and acceleration.

Uses Matplotlib's object API (``Figure`` + ``FigureCanvasAgg``): no global pyplot state,
safe in worker processes and without a display.  The file type follows the suffix
(``.png`` or ``.svg``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ocp.model.trajectory import Trajectory

__all__ = ["plot_trajectories", "new_figure", "save_figure"]


def new_figure(width: float = 11.0, height: float = 8.0):
    """A Matplotlib ``Figure`` attached to an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """Save by suffix (.png or .svg); creates the folder."""
    path = Path(path)
    if path.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"figure path {path}: suffix must be .png or .svg")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def plot_trajectories(
    trajectories: Sequence[Trajectory],
    path: str | Path,
    glide_path: tuple[float, float, float] | None = None,
    wind_region: tuple[float, float] | None = None,
    title: str = "",
) -> Path:
    """Overlay trajectories on a 4x2 grid of panels and save.

    Parameters
    ----------
    trajectories
        Trajectories to overlay (legend: their labels).
    path
        Output file (.png or .svg).
    glide_path
        ``(x0, h0, angle)``: reference line descending at ``angle`` rad through (x0, h0).
    wind_region
        ``(x_start, x_end)`` of the microburst, shaded on the altitude panel, m.
    title
        Figure title.
    """
    fig = new_figure(12.0, 10.0)
    axes = fig.subplots(4, 2)
    ax_h = axes[0, 0]
    for tr in trajectories:
        ax_h.plot(tr["x"], tr["h"], label=tr.label)
    if glide_path is not None:
        x0, h0, ang = glide_path
        xs = np.array(
            [min(t["x"].min() for t in trajectories), max(t["x"].max() for t in trajectories)]
        )
        ax_h.plot(xs, h0 - (xs - x0) * np.tan(ang), "k--", lw=1, label="reference path")
    if wind_region is not None:
        ax_h.axvspan(*wind_region, color="tab:red", alpha=0.08, label="microburst")
    ax_h.set_xlabel("distance x [m]")
    ax_h.set_ylabel("altitude h [m]")
    ax_h.legend(fontsize=8)
    panels = [
        (axes[0, 1], "V", 1.0, "airspeed V [m/s]"),
        (axes[1, 0], "alpha", np.degrees(1.0), "alpha [deg]"),
        (axes[1, 1], "theta", np.degrees(1.0), "theta [deg]"),
        (axes[2, 0], "delta_e", np.degrees(1.0), "elevator [deg]"),
        (axes[2, 1], "throttle", 1.0, "throttle [-]"),
        (axes[3, 0], "acc", 1.0, "|acceleration| [m/s^2]"),
        (axes[3, 1], "Wx", 1.0, "wind Wx (solid), Wh (dotted) [m/s]"),
    ]
    for ax, name, factor, label in panels:
        for i, tr in enumerate(trajectories):
            ax.plot(tr.t, tr[name] * factor, color=f"C{i}")
            if name == "Wx":
                ax.plot(tr.t, tr["Wh"], color=f"C{i}", ls=":")
            if name == "throttle":
                ax.plot(tr.t, tr["power"], color=f"C{i}", ls=":", lw=1)
        ax.set_ylabel(label)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)
