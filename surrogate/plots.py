"""Figures of surrogate quality (matplotlib object API, no pyplot state).

Matplotlib is imported when a figure is drawn, not with the package: a process that only
evaluates fitted models (an optimizer's worker) never draws one, and the import costs it
about half a second.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .kriging import Kriging
from .validation import loo_errors, loo_report

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_loo", "save_figure"]

_SUFFIXES = (".png", ".svg")


def save_figure(fig: Figure, path: str | Path, dpi: int = 150) -> Path:
    """Write ``fig`` as PNG or SVG, chosen by the suffix of ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    p = Path(path)
    if p.suffix.lower() not in _SUFFIXES:
        raise ValueError(f"figure path {str(p)!r} must end in one of {_SUFFIXES}")
    FigureCanvasAgg(fig)
    fig.savefig(p, dpi=dpi)
    return p


def plot_loo(
    model: Kriging,
    path: str | Path | None = None,
    output_names: list[str] | None = None,
) -> Figure:
    """Leave-one-out predicted vs exact values, one panel per output.

    Parameters
    ----------
    model : Kriging
        Fitted model.
    path : str, Path or None
        If given, write the figure (``.png`` or ``.svg``).
    output_names : list of str or None
        Panel titles; default ``"output k"``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    loo = loo_errors(model)
    rep = loo_report(model, loo)
    m = model.n_outputs_
    names = output_names or [f"output {k}" for k in range(m)]
    if len(names) != m:
        raise ValueError(f"output_names has {len(names)} names for {m} outputs")
    fig = Figure(figsize=(3.6 * m, 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, m, squeeze=False)[0]
    for k, ax in enumerate(axes):
        exact = model.y_train_[:, k]
        pred = loo.predictions[:, k]
        ax.errorbar(
            exact,
            pred,
            yerr=2.0 * loo.std[:, k],
            fmt="o",
            ms=3,
            lw=0.8,
            alpha=0.8,
            label="LOO prediction (±2σ)",
        )
        lims = [min(exact.min(), pred.min()), max(exact.max(), pred.max())]
        ax.plot(lims, lims, "k--", lw=0.8, label="exact")
        ax.set_xlabel("exact")
        ax.set_ylabel("leave-one-out prediction")
        ax.set_title(
            f"{names[k]}\nRMSE {rep.rmse_pct[k]:.2g} %, max {rep.max_pct[k]:.2g} % of range",
            fontsize=9,
        )
        ax.legend(fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig
