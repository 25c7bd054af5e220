"""The HTML page of a guidance Monte Carlo run (``RUN/report.html``): the scenario, the
per-method statistics with human names and units, the crash-probability figure, the
NMPC's solve times, every draw's outcome per method and the provenance the run recorded;
built with :mod:`moo.studies.html_page` as every other report."""

from __future__ import annotations

import html
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from moo.studies.html_page import DASH, cell_text, html_page, html_table
from moo.studies.report_parts import (
    J_UNIT,
    figure,
    j_description,
    provenance_block,
    scenario_block,
    scenario_of,
)

__all__ = ["guidance_page", "write_report"]

#: The per-method statistics shown: ``summary.json`` key, heading.
COLUMNS = (
    ("p_crash", "P(crash) [-]"),
    ("p_crash_ci", "P(crash) 95 % bootstrap interval [-]"),
    ("p_crash_wilson", "P(crash) Wilson interval [-]"),
    ("p_stabilized", "P(stabilized arrival) [-]"),
    ("J_median", f"median J [{J_UNIT}]"),
    ("acc_max_median", "median acc_max [m/s^2]"),
    ("h_margin_p5_m", "5th percentile height margin [m]"),
    ("flights", "flights"),
    ("failed", "failed flights"),
)


def _fmt(v: Any) -> Any:
    """An interval as ``[lo, hi]`` (6 significant digits), anything else as it is."""
    if isinstance(v, list):
        return "[" + ", ".join(cell_text(x) for x in v) + "]"
    return v


def _outcome(r: Any) -> str:
    if not r.ok:
        return "failed: " + r.status
    if r.crashed:
        return "CRASH (" + r.crash_reason.split(" ")[0] + ")"
    return "stabilized" if r.stabilized else ("arrived" if r.reached_threshold else "short")


def _meta(out: Path) -> dict[str, Any]:
    try:
        meta = json.loads((out / "montecarlo.json").read_text())
    except (OSError, ValueError):
        return {}
    return meta if isinstance(meta, dict) else {}


def guidance_page(
    out: Path, summary: Mapping[str, Any], records: Mapping[str, Any]
) -> tuple[str, list[str]]:
    """The title and the parts of the page of the run in ``out`` from its ``--json``
    object (``summary.json``) and its flight records by key."""
    methods = summary["methods"]
    meta = _meta(out)
    sc = scenario_of(meta.get("scenario"), meta.get("scenario_source"))
    sensing = "ideal sensors" if summary.get("ideal_sensors") else "real sensing"
    extra = [
        ("draws", summary["draws"], ""),
        ("seed", summary["seed"], ""),
        ("methods", ", ".join(methods), ""),
        ("sensing", sensing, ""),
        ("microburst of each draw", "drawn from the prior (see every draw below)", ""),
    ]
    objective = f"closed-loop guidance to the threshold; measured: {j_description(sc)}"
    name = sc.name if sc else str(meta.get("scenario_source") or out.name)
    parts = [
        scenario_block(sc, objective, extra, name=name),
        "<h2>Results</h2>",
        f"<p>{summary['draws']} draws (seed {summary['seed']}), {len(methods)} methods, "
        f"{summary['workers']} workers, {summary['wall_s']:.0f} s for the "
        f"{summary['flights_new']} flights flown last; {summary['failed']} flights "
        "failed. J and acc_max over the flight to the threshold; a crash counts as "
        "infinitely bad in the medians (a dash: half the flights or more crashed).</p>",
        html_table(
            [[m, *(_fmt(s.get(c)) for c, _ in COLUMNS)] for m, s in methods.items()],
            ["method", *(h for _, h in COLUMNS)],
            css="results",
        ),
        figure(out, "crash_probability.png"),
    ]
    ms = summary.get("nmpc_solve_ms") or {}
    if ms.get("solves"):
        parts.append(
            f"<p>NMPC: {ms['solves']} solves, median {ms['median']:.1f} ms, p95 "
            f"{ms['p95']:.1f} ms, max {ms['max']:.0f} ms; {summary['nmpc_fallbacks']} samples "
            f"kept the previous plan; {summary['nmpc_late']} solves over the budget.</p>"
        )
    lethal = summary.get("lethal_draws")
    parts.append(
        f"<p>Draws that crashed every method: {html.escape(str(lethal)) if lethal else 'none'}.</p>"
    )
    draws_file = out / "draws.json"
    draws = json.loads(draws_file.read_text()) if draws_file.exists() else []
    rows = []
    for d in draws:
        i = d["index"]
        params = ", ".join(f"{k} {v:.4g}" for k, v in d["params"].items())
        row = [i, d["family"], float(d["dV_mps"]), params]
        for m in methods:
            r = records.get(f"{i:05d}/{m}")
            row.append(DASH if r is None else _outcome(r))
        rows.append(row)
    parts.append("<h2>Every draw</h2>")
    heads = ["draw", "family", "airspeed loss dV [m/s]", "parameters (SI units)", *methods]
    parts.append(html_table(rows, heads))
    parts.append(provenance_block((meta.get("stamp") or {}).get("provenance"), "montecarlo.json"))
    title = (
        f"landing-opt guidance Monte Carlo: {len(methods)} methods over {summary['draws']} draws"
    )
    return title, parts


def write_report(
    out: Path,
    summary: Mapping[str, Any],
    records: Mapping[str, Any],
    path: Path | None = None,
) -> Path:
    """Write the page of the run in ``out`` (:func:`guidance_page`) to ``path`` (default
    ``out/report.html``)."""
    title, parts = guidance_page(out, summary, records)
    path = path or out / "report.html"
    path.write_text(html_page(title, parts))
    return path
