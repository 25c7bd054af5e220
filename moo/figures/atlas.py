"""Contour maps of the survivability atlas: each metric over the first two gridded
parameters (the first, the continuation parameter such as KW, upwards), the others at
their middle grid value or the values chosen (``WindGrid.slice_index``); grid points
without a feasible approach crossed, the boundary (the largest feasible first-parameter
value) drawn as curves: from the grid (dashed) and from the boundary NLP (solid red).
Matplotlib
object API (no pyplot state), as the other figures."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ocp.plots.trajectories import new_figure, save_figure

__all__ = ["plot_atlas", "METRICS"]

#: What the panels show: (attribute of a point, label).
METRICS = (
    ("J", "log10 J (optimal)"),
    ("acc_max", "acc_max (m/s^2)"),
    ("h_min_m", "lowest height (m)"),
    ("V_margin_mps", "airspeed margin (m/s)"),
)


def _slice(grid: Any, points: Sequence[Any], mid: tuple[int, ...]) -> dict[tuple[int, int], Any]:
    """The points on the (axis 0, axis 1) plane through the other axes' indices ``mid``."""
    plane = {}
    for p in points:
        if tuple(p.index[2:]) == mid:
            plane[(p.index[0], p.index[1] if len(p.index) > 1 else 0)] = p
    return plane


def plot_atlas(
    grid: Any,
    points: Sequence[Any],
    path: str | Path,
    title: str = "",
    boundary: Mapping[tuple[int, ...], Mapping[str, Any] | None] | None = None,
    fixed: tuple[int, ...] | None = None,
):
    """Write the atlas figure of ``points`` (``moo.evaluations.atlas.AtlasPoint``) on ``grid``
    (``moo.studies.wind_grid.WindGrid``) to ``path`` (.png or .svg), with the boundary
    NLP's values ``boundary`` (by the other parameters' indices) where given, on the
    plane through the indices ``fixed`` of axes 3, 4, ... (default their middle);
    returns the Figure."""
    if not points:
        raise ValueError("plot_atlas needs at least one point")
    mid = grid.slice_index(None) if fixed is None else tuple(fixed)
    plane = _slice(grid, points, mid)
    y_ax = grid.axes[0]
    x_ax = grid.axes[1] if len(grid.axes) > 1 else np.array([0.0])
    fig = new_figure(11.0, 8.5)
    axes = fig.subplots(2, 2).ravel()
    feas = np.zeros((y_ax.size, x_ax.size), bool)
    for (i, j), p in plane.items():
        feas[i, j] = p.feasible
    for ax, (attr, label) in zip(axes, METRICS, strict=True):
        Z = np.full((y_ax.size, x_ax.size), np.nan)
        for (i, j), p in plane.items():
            if p.feasible:
                v = getattr(p, attr)
                Z[i, j] = np.log10(max(v, 1e-12)) if attr == "J" else v  # J spans decades
        if x_ax.size > 1 and y_ax.size > 1 and np.isfinite(Z).sum() >= 3:
            cs = ax.contourf(x_ax, y_ax, np.ma.masked_invalid(Z), levels=12, cmap="viridis")
            fig.colorbar(cs, ax=ax, label=label)
        else:
            for j in range(x_ax.size):
                ax.plot(
                    y_ax,
                    Z[:, j],
                    "o-",
                    label=f"{grid.names[1]} = {x_ax[j]:g}" if x_ax.size > 1 else None,
                )
            ax.set_ylabel(label)
        bad = [(x_ax[j], y_ax[i]) for (i, j) in plane if not feas[i, j]]
        if bad and x_ax.size > 1:
            bx, by = zip(*bad, strict=True)
            ax.plot(bx, by, "rx", ms=7, label="no feasible approach")
        if x_ax.size > 1:
            top = [y_ax[feas[:, j]].max() if feas[:, j].any() else np.nan for j in range(x_ax.size)]
            ax.plot(x_ax, top, "w--", lw=2, label="boundary (grid)")
            if boundary is not None:
                rest = (*mid,)
                nlp = [((boundary.get((j, *rest)) or {}).get("value")) for j in range(x_ax.size)]
                nlp = [np.nan if v is None else v for v in nlp]
                ax.plot(x_ax, nlp, "r-", lw=2, label="boundary (NLP)")
            ax.set_xlabel(f"{grid.names[1]} ({grid.units[1]})")
            ax.set_ylabel(f"{grid.names[0]} ({grid.units[0]})")
        ax.set_title(label, fontsize=9)
    if axes[0].get_legend_handles_labels()[0]:  # none on a grid of one line
        axes[0].legend(fontsize=7, loc="upper right")
    fixed = ", ".join(
        f"{n} = {a[k]:g} {u}"
        for n, a, u, k in zip(grid.names[2:], grid.axes[2:], grid.units[2:], mid, strict=True)
    )
    fig.suptitle(" ".join(s for s in (title, f"({fixed})" if fixed else "") if s), fontsize=10)
    save_figure(fig, path)
    return fig
