"""Figure of guided flights through one microburst: several methods on common axes.

Four panels against the along-track position ``x`` (m): height above the runway with the
nominal glide path, the threshold (15 m) and the crash points; true airspeed with the
approach speed; angle of attack with the stall angle; and the wind the aircraft met
(``Wx`` tailwind, ``Wh`` updraft, of the first flight).  A crash is marked with a cross
where it happened.  Matplotlib object API (no pyplot state), as the other figures.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ocp.plots.trajectories import new_figure, save_figure

__all__ = ["plot_crash_probability", "plot_guided_flights"]


def plot_guided_flights(
    flights: Mapping[str, Any],
    path: str | Path,
    glide_path: tuple[float, float, float],
    x_threshold_m: float,
    V_ref_mps: float,
    alpha_stall_rad: float,
    title: str = "",
):
    """Write the figure of ``flights`` (``{method: flight}``, each with ``trajectory``
    and ``outcome`` as :class:`ocp.guidance.flight.Flight`) to ``path`` (.png or .svg);
    ``glide_path`` is ``(x0, h0, glide_slope_rad)``.  Returns the Figure."""
    if not flights:
        raise ValueError("plot_guided_flights needs at least one flight")
    fig = new_figure(11.0, 9.0)
    ax_h, ax_v, ax_a, ax_w = fig.subplots(4, 1, sharex=True)
    x0, h0, gs = glide_path
    x_end = max(float(np.max(f.trajectory["x"])) for f in flights.values())
    xs = np.linspace(x0, min(x_end, x_threshold_m + 500.0), 200)
    ax_h.plot(xs, h0 - (xs - x0) * math.tan(gs), "k--", lw=1, label="glide path")
    ax_h.axvline(x_threshold_m, color="0.5", lw=0.8)
    ax_h.plot([x_threshold_m], [15.0], "k|", ms=14)
    for name, f in flights.items():
        tr, out = f.trajectory, f.outcome
        x = tr["x"]
        keep = x <= x_threshold_m + 500.0
        if out.crashed:  # what follows a crash (tumbling, below ground) is not shown
            keep &= tr.t <= out.crash_t_s + 1.0
        status = "crash" if out.crashed else ("stabilized" if out.stabilized else "arrived")
        if not out.crashed and not out.reached_threshold:
            status = "did not arrive"
        (line,) = ax_h.plot(x[keep], tr["h"][keep], lw=1.3, label=f"{name} ({status})")
        ax_v.plot(x[keep], tr["V"][keep], lw=1.1, color=line.get_color())
        ax_a.plot(x[keep], np.degrees(tr["alpha"][keep]), lw=1.1, color=line.get_color())
        if out.crashed:
            i = int(np.searchsorted(tr.t, out.crash_t_s))
            i = min(i, len(tr.t) - 1)
            ax_h.plot([x[i]], [tr["h"][i]], "x", color=line.get_color(), ms=9, mew=2)
    first = next(iter(flights.values())).trajectory
    keep = first["x"] <= x_threshold_m + 500.0
    ax_w.plot(first["x"][keep], first["Wx"][keep], "C0", label="Wx (tailwind +)")
    ax_w.plot(first["x"][keep], first["Wh"][keep], "C3", label="Wh (updraft +)")
    ax_v.axhline(V_ref_mps, color="k", ls="--", lw=1)
    ax_a.axhline(math.degrees(alpha_stall_rad), color="r", ls="--", lw=1, label="stall")
    ax_h.set_ylabel("h (m)")
    ax_h.set_ylim(bottom=min(-5.0, ax_h.get_ylim()[0]))
    ax_v.set_ylabel("V (m/s)")
    ax_a.set_ylabel("alpha (deg)")
    ax_w.set_ylabel("wind (m/s)")
    ax_w.set_xlabel("x (m)")
    ax_h.legend(fontsize=8, loc="upper right")
    ax_a.legend(fontsize=8, loc="upper right")
    ax_w.legend(fontsize=8, loc="upper right")
    for ax in (ax_h, ax_v, ax_a, ax_w):
        ax.grid(alpha=0.3)
    if title:
        ax_h.set_title(title)
    save_figure(fig, path)
    return fig


def plot_crash_probability(
    methods: Mapping[str, Mapping[str, Any]], path: str | Path, title: str = ""
):
    """Bar chart of each method's probability of crash with its 95 % bootstrap interval
    (error bars) and Wilson interval (thin caps), and of a stabilized arrival, from
    ``{method: summary}`` (:func:`moo.studies.guidance.summarize_records`'s
    ``"methods"``).  Methods without flights are left out.  Returns the Figure."""
    names = [m for m, s in methods.items() if s.get("flights")]
    if not names:
        raise ValueError("plot_crash_probability needs at least one method with flights")
    fig = new_figure(10.0, 4.8)
    ax = fig.subplots()
    y = np.arange(len(names))
    p = np.array([methods[m]["p_crash"] for m in names])
    ci = np.array([methods[m]["p_crash_ci"] for m in names])
    wil = np.array([methods[m].get("p_crash_wilson", methods[m]["p_crash_ci"]) for m in names])
    stab = np.array([methods[m]["p_stabilized"] for m in names])
    ax.barh(y - 0.2, p, 0.4, color="C3", label="P(crash), 95 % bootstrap interval")
    ax.errorbar(p, y - 0.2, xerr=[p - ci[:, 0], ci[:, 1] - p], fmt="none", ecolor="k", capsize=4)
    ax.errorbar(
        p,
        y - 0.2,
        xerr=[p - wil[:, 0], wil[:, 1] - p],
        fmt="none",
        ecolor="0.5",
        capsize=2,
        lw=0.8,
        label="Wilson interval",
    )
    ax.barh(y + 0.2, stab, 0.4, color="C2", alpha=0.7, label="P(stabilized arrival)")
    for yi, pi, n in zip(y, p, names, strict=True):
        ax.text(min(pi, 1.0) + 0.01, yi - 0.2, f"{pi:.2f}", va="center", fontsize=8)
        ax.text(1.005, yi, f"n={methods[n]['flights']}", va="center", fontsize=7, color="0.4")
    ax.set_yticks(y, names)
    ax.invert_yaxis()
    ax.set_xlim(0.0, 1.08)
    ax.set_xlabel("probability over the draws")
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if title:
        ax.set_title(title)
    save_figure(fig, path)
    return fig
