"""Figures of a Kriging aerodynamic database (matplotlib object API, no pyplot state).

Leave-one-out plot, error map over alpha x delta_e and coefficient curves with the
Kriging 95 % band, each optionally saved as ``.png`` or ``.svg``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ocp.aero.database import AeroDatabase
from ocp.aero.validation import error_map
from ocp.model.aero_box import COEFFICIENTS
from surrogate import plot_loo

__all__ = ["plot_database_loo", "plot_error_map", "plot_coefficient_curves"]


def _save(fig: Figure, path: str | Path | None) -> Figure:
    if path is not None:
        p = Path(path)
        if p.suffix.lower() not in (".png", ".svg"):
            raise ValueError(f"figure path {str(p)!r} must end in .png or .svg")
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, dpi=150)
    return fig


def plot_database_loo(db: AeroDatabase, path: str | Path | None = None) -> Figure:
    """Leave-one-out predicted vs exact CL, CD, Cm (:func:`surrogate.plot_loo`) of the
    ordinary Kriging model; the title names the outputs a gradient-enhanced model predicts
    instead (their LOO figures: ``db.summary()``)."""
    fig = plot_loo(db.model, output_names=list(COEFFICIENTS))
    gek = [c for c, m in zip(COEFFICIENTS, db.output_models, strict=True) if m == "gek"]
    note = f"; ordinary Kriging shown, gradient-enhanced for {', '.join(gek)}" if gek else ""
    fig.suptitle(f"{db.source_name}: {db.n_samples} samples{note}", fontsize=9)
    return _save(fig, path)


def plot_error_map(
    db: AeroDatabase,
    source: Any,
    path: str | Path | None = None,
    n_grid: int = 50,
    mach: float | None = None,
) -> Figure:
    """Kriging error (percent of the exact range) over alpha x delta_e, per coefficient.

    Samples are drawn as dots (all Machs projected on the plane).
    """
    em = error_map(db, source, n_grid, mach)
    pct = 100.0 * em.error / em.exact_range
    fig = Figure(figsize=(12.0, 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 3)
    a_deg, d_deg = np.degrees(em.alpha), np.degrees(em.delta_e)
    for i, ax in enumerate(axes):
        lim = max(float(np.max(np.abs(pct[..., i]))), 1e-12)
        if a_deg.size > 1 and d_deg.size > 1:
            im = ax.pcolormesh(
                a_deg, d_deg, pct[..., i].T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto"
            )
            fig.colorbar(im, ax=ax, label="error, % of range")
            ax.set_ylabel("elevator delta_e (deg)")
        else:
            ax.plot(a_deg if a_deg.size > 1 else d_deg, pct[..., i].ravel())
            ax.set_ylabel("error, % of range")
        ax.plot(np.degrees(db.X[:, 0]), np.degrees(db.X[:, 2]), "k.", ms=3)
        ax.set_xlabel("alpha (deg)")
        ax.set_title(
            f"{COEFFICIENTS[i]}: RMSE {np.sqrt(np.mean(pct[..., i] ** 2)):.2g} %, "
            f"max {np.max(np.abs(pct[..., i])):.2g} %",
            fontsize=9,
        )
    fig.suptitle(f"Kriging - exact, {db.source_name}, Mach {em.mach:.3g}", fontsize=9)
    return _save(fig, path)


def plot_coefficient_curves(
    db: AeroDatabase,
    source: Any,
    path: str | Path | None = None,
    delta_e: Sequence[float] | None = None,
    mach: float | None = None,
    n: int = 121,
) -> Figure:
    """CL, CD, Cm vs alpha: exact (lines) and Kriging mean with 95 % band (mean +- 1.96 std).

    ``delta_e`` (rad) defaults to the box's lower end, 0 (if inside) and upper end.
    """
    lo, hi = db.box.delta_e
    if delta_e is None:
        delta_e = sorted({lo, hi} | ({0.0} if lo <= 0.0 <= hi else set()))
    m = 0.5 * sum(db.box.mach) if mach is None else float(mach)
    a = np.linspace(*db.box.alpha, n)
    fig = Figure(figsize=(12.0, 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 3)
    for j, de in enumerate(delta_e):
        X = np.column_stack([a, np.full(n, m), np.full(n, de)])
        ex = source.evaluate(X)
        mean, std = db.predict(X, return_std=True)
        colour = f"C{j}"
        for i, ax in enumerate(axes):
            ax.plot(
                np.degrees(a),
                ex[COEFFICIENTS[i]],
                "-",
                color=colour,
                lw=1.2,
                label=f"exact, delta_e {np.degrees(de):.0f} deg",
            )
            ax.plot(
                np.degrees(a),
                mean[:, i],
                "--",
                color=colour,
                lw=1.0,
                label="Kriging mean, 95 % band" if j == 0 else None,
            )
            ax.fill_between(
                np.degrees(a),
                mean[:, i] - 1.96 * std[:, i],
                mean[:, i] + 1.96 * std[:, i],
                color=colour,
                alpha=0.2,
                lw=0,
            )
    for i, ax in enumerate(axes):
        ax.set_xlabel("alpha (deg)")
        ax.set_ylabel(COEFFICIENTS[i])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{db.source_name}, Mach {m:.3g}: exact vs Kriging (95 % band)", fontsize=9)
    return _save(fig, path)
