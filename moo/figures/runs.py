"""Figures of the multiobjective layer: fronts, parallel coordinates of the non-dominated
designs, hypervolume histories, Sobol indices.  PNG (or SVG by suffix), Agg backend."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from moo.methods.registry import method_of
from moo.metrics.fronts import (
    DEFAULT_NORMALIZATION,
    Normalization,
    hypervolume_history,
    pareto_mask,
)
from moo.metrics.sensitivity import SobolIndices, design_sensitivity
from ocp.landing.design import DESIGN_NAMES
from ocp.plots.trajectories import new_figure, save_figure

__all__ = ["plot_fronts", "plot_parallel", "plot_hv_history", "plot_sensitivity", "plot_run"]

_UNITS = {"alpha0": "deg", "theta0": "deg", "mach0": "-", "delta_e0": "rad", "w": "-"}


def _figure(width: float, height: float, ncols: int | None = None):
    """A figure on its own Agg canvas (no pyplot state) with one axes, or a row of
    ``ncols`` axes (an array) when ``ncols`` is given."""

    fig = new_figure(width, height)
    axes = fig.subplots(1, ncols or 1, squeeze=False)[0]
    return fig, (axes if ncols is not None else axes[0])


def _save(fig, path: str | Path) -> Path:

    return save_figure(fig, path, dpi=90)


def plot_fronts(
    fronts: Mapping[str, np.ndarray],
    path: str | Path,
    title: str = "",
    all_points: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """Overlay the non-dominated sets of several methods (J on a log axis)."""
    fig, ax = _figure(6.4, 4.4)
    for i, (label, F) in enumerate(fronts.items()):
        F = np.asarray(F, float).reshape(-1, 2)
        color = f"C{i}"
        if all_points is not None and label in all_points:
            P = np.asarray(all_points[label], float).reshape(-1, 2)
            ax.scatter(P[:, 0], P[:, 1], s=6, color=color, alpha=0.25)
        if F.size:
            P = F[pareto_mask(F)]
            P = P[np.argsort(P[:, 0])]
            ax.step(P[:, 0], P[:, 1], where="post", color=color, lw=1)
            ax.plot(P[:, 0], P[:, 1], "o", ms=4, color=color, label=f"{label} ({len(P)})")
        else:  # no feasible design (e.g. every fixed-control flight crashed): say so
            ax.plot([], [], "o", ms=4, color=color, label=f"{label} (no feasible design)")
    ax.set_xscale("log")
    ax.set_xlabel("J (-)")
    ax.set_ylabel("acc_max (m/s$^2$)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def plot_parallel(
    X: np.ndarray,
    F: np.ndarray,
    names: Sequence[str],
    lower: np.ndarray,
    upper: np.ndarray,
    path: str | Path,
    title: str = "",
) -> Path:
    """Parallel coordinates of the non-dominated designs (axes scaled to the design box,
    then J (log) and acc_max scaled to their ranges), coloured by acc_max."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    X, F = np.asarray(X, float), np.asarray(F, float).reshape(-1, 2)
    m = pareto_mask(F) if F.size else np.zeros(0, bool)
    X, F = X[m], F[m]
    fig, ax = _figure(7.0, 3.8)
    if len(X):
        U = (X - lower) / (upper - lower)
        logJ = np.log10(np.maximum(F[:, 0], 1e-12))
        obj = np.column_stack([logJ, F[:, 1]])
        span = np.ptp(obj, axis=0)
        obj = (obj - obj.min(axis=0)) / np.where(span > 0, span, 1.0)
        Z = np.column_stack([U, obj])
        cmap = colormaps["viridis"]
        c = obj[:, 1]
        for z, ci in zip(Z, c, strict=True):
            ax.plot(range(Z.shape[1]), z, color=cmap(ci), alpha=0.8, lw=1)
        sm = ScalarMappable(cmap=cmap, norm=Normalize(F[:, 1].min(), F[:, 1].max()))
        fig.colorbar(sm, ax=ax, label="acc_max (m/s$^2$)")
    labels = []
    for n, lo, hi in zip(names, lower, upper, strict=True):
        k = 180 / np.pi if _UNITS.get(n) == "deg" else 1.0
        labels.append(f"{n}\n[{lo * k:.3g}, {hi * k:.3g}] {_UNITS.get(n, '')}")
    labels += ["log10 J", "acc_max"]
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("scaled to range")
    ax.set_title(title or "non-dominated designs", fontsize=9)
    return _save(fig, path)


def plot_hv_history(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: str | Path,
    xlabel: str,
    title: str = "",
    logx: bool = False,
) -> Path:
    """Hypervolume against evaluations or wall time, one curve per method."""
    fig, ax = _figure(6.0, 3.8)
    for label, (x, hv) in curves.items():
        ax.step(x, hv, where="post", label=label)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("hypervolume (normalized)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


_OUTPUT_UNITS = {"acc_max": "m/s$^2$"}


def plot_sensitivity(indices: Sequence[SobolIndices], path: str | Path, title: str = "") -> Path:
    """Bar chart of first-order and total Sobol indices, one panel per output, with each
    index's bootstrap interval as an error bar (Monte Carlo error of the estimator)."""
    fig, axes = _figure(3.4 * len(indices), 3.6, ncols=len(indices))
    lowest, highest = -0.05, 1.05
    level = round(100 * indices[0].level)
    for ax, s in zip(axes, indices, strict=True):
        x = np.arange(len(s.names))
        for dx, est, ci, label in (
            (-0.2, s.first, s.first_order_ci, "first order"),
            (0.2, s.total, s.total_order_ci, "total"),
        ):
            err = np.clip(np.stack([est - ci[:, 0], ci[:, 1] - est]), 0.0, None)
            ax.bar(x + dx, est, 0.4, label=label)
            ax.errorbar(
                x + dx,
                est,
                yerr=err,
                fmt="none",
                ecolor="k",
                elinewidth=1,
                capsize=3,
                label=f"{level} % bootstrap interval" if dx > 0 else None,
            )
            lowest, highest = min(lowest, float(ci.min()) - 0.02), max(highest, float(ci.max()))
        ax.set_xticks(x)
        ax.set_xticklabels(
            [f"{n} ({_UNITS[n]})" if n in _UNITS else n for n in s.names], fontsize=8, rotation=20
        )
        unit = _OUTPUT_UNITS.get(s.output)
        ax.set_title(f"{s.output} ({unit})" if unit else s.output, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in axes:
        ax.set_ylim(lowest, highest + 0.03)
    axes[0].set_ylabel("Sobol index (share of variance, -)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=8)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def history(records, norm: Normalization = DEFAULT_NORMALIZATION):  # noqa: ANN001
    """``(evaluations, wall_s, hv)`` of records in completion order (NaN = failed)."""
    F = np.array([r.objectives if r.success else (np.nan, np.nan) for r in records])
    counts, hv = hypervolume_history(F.reshape(-1, 2), norm)
    wall = np.array([records[k - 1].wall_at for k in counts]) if len(counts) else np.zeros(0)
    return counts, wall, hv


def plot_run(
    store,
    names: Sequence[str],
    norm: Normalization = DEFAULT_NORMALIZATION,  # noqa: ANN001
    exact: Sequence | None = None,
    front: bool = True,
    rest: bool = True,
) -> list[Path]:
    """The figures of one run folder: front (with the exact front's evaluations
    ``exact`` beside it), parallel coordinates, hypervolume history, and (with enough
    samples) the Sobol indices; ``front`` and ``rest`` choose the front figure and the
    others (drawn apart when the exact front comes later)."""
    s = store.settings
    recs = store.records()
    ok = [r for r in recs if r.success]
    folder = store.folder
    method = s["method"]
    F = np.array([r.objectives for r in ok]).reshape(-1, 2)
    if method_of(method).knots:  # knots aside: the flown design (gate or initial state)
        names = DESIGN_NAMES
        X = np.array([r.extra["design"] for r in ok]).reshape(-1, 4)
    else:
        X = np.array([r.x for r in ok]).reshape(-1, len(names))
    fronts = {method: F}
    if exact is not None:
        fronts["exact"] = np.array([r.objectives for r in exact if r.success])
    title = f"{method} and the exact front" if exact is not None else method
    paths = [plot_fronts(fronts, folder / "front.png", title, {method: F})] if front else []
    if not rest:
        return paths
    lo, hi = np.array(s["box_lower"], float), np.array(s["box_upper"], float)
    if len(names) == 5:
        if names[4] == "w":
            fifth = s["w_bounds"]
        else:  # eps: the range of the evaluations
            col = X[:, 4][np.isfinite(X[:, 4])] if X.size else np.zeros(0)
            fifth = (float(col.min()), float(col.max()) + 1e-9) if col.size else (0.0, 1.0)
        lo, hi = np.append(lo, fifth[0]), np.append(hi, fifth[1])
    paths.append(plot_parallel(X, F, names, lo, hi, folder / "parallel.png", method))
    counts, wall, hv = history(recs, norm)
    paths.append(
        plot_hv_history(
            {method: (counts, hv)}, folder / "hypervolume.png", "model evaluations", method
        )
    )
    if method_of(method).sobol and len(ok) >= 2 * len(names) + 2:
        try:
            sJ, sa = design_sensitivity(ok, names, lo, hi, n=2048, seed=0)
        except (ValueError, np.linalg.LinAlgError):
            return paths
        paths.append(
            plot_sensitivity(
                [sJ, sa],
                folder / "sensitivity.png",
                f"{method}: Sobol indices (Kriging of the evaluations)",
            )
        )
        import json

        (folder / "sensitivity.json").write_text(json.dumps([sJ.as_dict(), sa.as_dict()], indent=2))
    return paths
