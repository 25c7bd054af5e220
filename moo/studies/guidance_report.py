"""The HTML page of a guidance Monte Carlo run (``RUN/report.html``): the per-method
statistics, the crash-probability figure, the NMPC's solve times and every draw's
outcome per method."""

from __future__ import annotations

import html
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from moo.studies.html_page import html_figure, html_page, html_table

__all__ = ["write_report"]

_COLS = (
    "p_crash",
    "p_crash_ci",
    "p_crash_wilson",
    "p_stabilized",
    "J_median",
    "acc_max_median",
    "h_margin_p5_m",
    "flights",
    "failed",
)


def _fmt(v: Any) -> Any:
    if v is None:
        return "inf / n.a."
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"
    return v


def _outcome(r: Any) -> str:
    if not r.ok:
        return "failed: " + r.status
    if r.crashed:
        return "CRASH (" + r.crash_reason.split(" ")[0] + ")"
    return "stabilized" if r.stabilized else ("arrived" if r.reached_threshold else "short")


def write_report(out: Path, summary: Mapping[str, Any], records: Mapping[str, Any]) -> Path:
    """Write ``out/report.html`` from the run's ``--json`` object and its flight records."""
    methods = summary["methods"]
    parts = [
        f"<h1>landing-opt guidance Monte Carlo: {html.escape(str(out))}</h1>",
        f"<p>{summary['draws']} draws (seed {summary['seed']}), {len(methods)} methods, "
        f"{summary['workers']} workers, {summary['wall_s']:.0f} s for the "
        f"{summary['flights_new']} flights flown in the last session; "
        f"{summary['failed']} flights failed. J and acc_max over the flight to the threshold; a "
        "crash counts as infinitely bad in the medians.</p>",
        html_table(
            [[m, *(_fmt(s.get(c)) for c in _COLS)] for m, s in methods.items()],
            ["method", *_COLS],
        ),
    ]
    fig = out / "crash_probability.png"
    if fig.exists():
        parts.append(html_figure(fig))
    ms = summary["nmpc_solve_ms"]
    if ms.get("solves"):
        parts.append(
            f"<p>NMPC: {ms['solves']} solves, median {ms['median']:.1f} ms, p95 "
            f"{ms['p95']:.1f} ms, max {ms['max']:.0f} ms; {summary['nmpc_fallbacks']} samples "
            f"kept the previous plan; {summary['nmpc_late']} solves over the budget.</p>"
        )
    lethal = summary["lethal_draws"]
    parts.append(f"<p>Draws that crashed every method: {lethal if lethal else 'none'}.</p>")
    draws_file = out / "draws.json"
    draws = json.loads(draws_file.read_text()) if draws_file.exists() else []
    rows = []
    for d in draws:
        i = d["index"]
        params = ", ".join(f"{k} {v:.4g}" for k, v in d["params"].items())
        row = [i, d["family"], round(d["dV_mps"], 1), params]
        for m in methods:
            r = records.get(f"{i:05d}/{m}")
            row.append("-" if r is None else _outcome(r))
        rows.append(row)
    parts.append("<h2>Every draw</h2>")
    parts.append(html_table(rows, ["draw", "family", "dV m/s", "parameters", *methods]))
    path = out / "report.html"
    path.write_text(html_page("landing-opt guidance Monte Carlo", parts))
    return path
