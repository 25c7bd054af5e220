"""Figures of a comparison: the methods' fronts over the exact front, and hypervolume
curves with their spread over the seeds.  PNG, Agg backend."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from moo.methods.registry import methods_in_order
from moo.metrics.fronts import pareto_mask
from ocp.plots.trajectories import new_figure, save_figure

__all__ = ["plot_comparison_fronts", "plot_hv_bands", "plot_hv_by_severity"]


def plot_comparison_fronts(
    fronts: Mapping[str, np.ndarray],
    path: str | Path,
    title: str = "",
    all_points: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """Each method's non-dominated set (markers, with its evaluations faint) over the exact
    front (a black line), J on a log axis."""
    fig = new_figure(7.0, 4.6)
    ax = fig.subplots()
    i = 0
    for label, F in fronts.items():
        F = np.asarray(F, float).reshape(-1, 2)
        P = F[pareto_mask(F)] if F.size else F
        P = P[np.argsort(P[:, 0])] if P.size else P
        if label == "exact":
            if P.size:
                ax.plot(P[:, 0], P[:, 1], "-", color="k", lw=2.0, label=f"exact ({len(P)})")
            continue
        color = f"C{i}"
        i += 1
        if all_points is not None and label in all_points and np.size(all_points[label]):
            Q = np.asarray(all_points[label], float).reshape(-1, 2)
            ax.scatter(Q[:, 0], Q[:, 1], s=4, color=color, alpha=0.15, lw=0)
        if P.size:
            ax.step(P[:, 0], P[:, 1], where="post", color=color, lw=1)
            ax.plot(P[:, 0], P[:, 1], "o", ms=3.5, color=color, label=f"{label} ({len(P)})")
        else:
            ax.plot([], [], "o", color=color, label=f"{label} (no feasible design)")
    ax.set_xscale("log")
    ax.set_xlabel("J (m$^2$ s + deg$^2$ s)")
    ax.set_ylabel("acc_max (m/s$^2$)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title + " - median-hypervolume seed of each method", fontsize=9)
    return save_figure(fig, path, dpi=90)


def plot_hv_bands(
    curves: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]],
    path: str | Path,
    xlabel: str,
    title: str = "",
) -> Path:
    """Hypervolume against evaluations or wall time: per method the median over its seeds
    (line) and the interquartile range (band), on a log axis."""
    fig = new_figure(7.0, 4.2)
    ax = fig.subplots()
    for i, (label, runs) in enumerate(curves.items()):
        runs = [(np.asarray(x, float), np.asarray(h, float)) for x, h in runs if len(x)]
        if not runs:
            continue
        lo = max(min(float(x[0]) for x, _ in runs), 1e-3)
        hi = max(float(x[-1]) for x, _ in runs)
        grid = np.geomspace(lo, max(hi, lo * 1.01), 200)
        rows = []
        for x, h in runs:
            k = np.clip(np.searchsorted(x, grid, "right") - 1, 0, None)
            rows.append(np.where(grid >= x[0], h[k], 0.0))
        H = np.array(rows)
        color = "k" if label == "exact" else f"C{i}"
        med = np.median(H, axis=0)
        ax.plot(grid, med, color=color, label=f"{label} ({len(runs)} run{'s' * (len(runs) > 1)})")
        if len(runs) > 1:
            q1, q3 = np.quantile(H, [0.25, 0.75], axis=0)
            ax.fill_between(grid, q1, q3, color=color, alpha=0.2, lw=0)
    ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("hypervolume (normalized)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return save_figure(fig, path, dpi=90)


def plot_hv_by_severity(data: Mapping[str, object], path: str | Path, title: str = "") -> Path:
    """Median normalized hypervolume (line, markers) and its interquartile range (error
    bars) against the microburst strength (the wind scale, -), one line per method, from
    the ``{"severities", "by_severity"}`` object of a comparison across strengths."""
    by = data["by_severity"]  # type: ignore[index]
    keys = list(by)  # type: ignore[arg-type]
    x = np.array([float(k) for k in keys])
    methods = methods_in_order(by)  # type: ignore[arg-type]
    fig = new_figure(7.0, 4.2)
    ax = fig.subplots()
    for i, m in enumerate(methods):
        rows = [by[k]["methods"].get(m) for k in keys]  # type: ignore[index]
        med = np.array([np.nan if r is None else r["hypervolume"] for r in rows], float)
        iqr = np.array([[np.nan] * 2 if r is None else r["hypervolume_iqr"] for r in rows], float)
        err = np.vstack([med - iqr[:, 0], iqr[:, 1] - med])
        color = "k" if m == "exact" else f"C{i}"
        ax.errorbar(x, med, yerr=err, fmt="o-", ms=4, capsize=3, color=color, label=m)
    ax.set_xlabel("microburst strength (wind scale)")
    ax.set_ylabel("hypervolume (normalized), median and IQR over the seeds")
    ax.set_ylim(bottom=-0.02)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return save_figure(fig, path, dpi=90)


def plot_best_J_by_severity(
    data: Mapping[str, object], path: str | Path, acc_limit: float, title: str = ""
) -> Path:
    """The best J (log scale, m^2 s + deg^2 s) of a landing with acc_max <= ``acc_limit``
    (m/s^2) against the microburst strength (the wind scale, -), one line per method:
    the median over the seeds (``J_best_acc1``) and each seed's value (dots); a strength at
    which a method has no such design in most seeds is a gap in its line, marked at the
    bottom of the axes."""
    by = data["by_severity"]  # type: ignore[index]
    keys = list(by)  # type: ignore[arg-type]
    x = np.array([float(k) for k in keys])
    methods = methods_in_order(by)  # type: ignore[arg-type]
    fig = new_figure(7.0, 4.2)
    ax = fig.subplots()
    missing: list[tuple[float, str]] = []
    for i, m in enumerate(methods):
        rows = [by[k]["methods"].get(m) for k in keys]  # type: ignore[index]
        med = np.array(
            [
                np.nan if r is None or r.get("J_best_acc1") is None else r["J_best_acc1"]
                for r in rows
            ],
            float,
        )
        color = "k" if m == "exact" else f"C{i}"
        ax.plot(x, med, "o-", ms=4, color=color, label=m)
        for xs, r in zip(x, rows, strict=True):
            per = (
                [] if r is None else [v for v in r.get("J_best_acc1_per_seed", []) if v is not None]
            )
            ax.plot([xs] * len(per), per, ".", ms=3, color=color, alpha=0.4)
        missing += [(float(xs), color) for xs, v in zip(x, med, strict=True) if not np.isfinite(v)]
    ax.set_yscale("log")
    for xs, color in missing:
        ax.plot([xs], [0.02], "x", color=color, transform=ax.get_xaxis_transform(), clip_on=False)
    ax.set_xlabel("microburst strength (wind scale)")
    ax.set_ylabel(f"best J at acc_max <= {acc_limit:g} m/s^2 (m^2 s + deg^2 s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title + ("  (x: no such landing in most seeds)" if missing else ""), fontsize=9)
    return save_figure(fig, path, dpi=90)
