"""The comparison of all methods on one scenario, and self-contained HTML reports.

``run_comparison`` runs (or resumes) the four methods of the study in sub-folders of one
comparison folder, measures them with one normalization and reference point, computes the
IGD of each against the best combined front (the non-dominated set of all their feasible
evaluations), and writes ``comparison.json``, ``comparison.csv`` and the overlaid fronts
and hypervolume histories.  ``write_report`` turns a run or comparison folder into one
HTML page with the figures embedded as base64 PNG.
"""

from __future__ import annotations

import base64
import csv
import html
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from moo.metrics import Normalization, hypervolume, igd, pareto_mask
from moo.plots import history, plot_fronts, plot_hv_history
from moo.store import FOREIGN_FILES, RunStore, StoreError
from moo.studies.runs import (
    check_executor,
    load_settings,
    make_settings,
    resume_study,
    run_study,
    run_summary,
)

__all__ = ["COMPARED", "run_comparison", "comparison_metrics", "write_report"]

COMPARED = ("ocp-nsga2", "eps-sweep", "ga-baseline", "ga-kriging")


def _feasible(store: RunStore) -> np.ndarray:
    return np.array([r.objectives for r in store.records() if r.success]).reshape(-1, 2)


def comparison_metrics(folder: str | Path, methods=COMPARED) -> dict[str, Any]:  # noqa: ANN001
    """Metrics of the method sub-folders of a comparison folder (same reference point)."""

    folder = Path(folder)
    settings = {m: load_settings(folder / m) for m in methods if (folder / m).exists()}
    stores = {m: RunStore.open(folder / m) for m in settings}
    try:
        norm: Normalization = next(iter(settings.values())).normalization
        F = {m: _feasible(s) for m, s in stores.items()}
        allF = np.vstack([f for f in F.values() if f.size] or [np.zeros((0, 2))])
        best = allF[pareto_mask(allF)] if allF.size else allF
        out: dict[str, Any] = {}
        curves_n, curves_t = {}, {}
        for m, s in stores.items():
            done, failed = s.count()
            f = F[m]
            out[m] = {
                "hypervolume": hypervolume(f, norm) if f.size else 0.0,
                "igd": igd(f, best, norm),
                "evaluations": done,
                "failed": failed,
                "wall_s": float(s.get_meta("wall_s", "0")),
                "n_pareto": int(pareto_mask(f).sum()) if f.size else 0,
            }
            counts, wall, hv = history(s.records(), norm)
            curves_n[m], curves_t[m] = (counts, hv), (wall, hv)
        s0 = next(iter(settings.values()))
        wind = "still air" if s0.wind_scale == 0 else f"wind x{s0.wind_scale:g}"
        title = f"{(s0.scenario_doc or {}).get('scenario', {}).get('name', '')} ({wind})"
        plot_fronts(F, folder / "fronts.png", title, F)
        plot_hv_history(
            curves_n, folder / "hv_evaluations.png", "model evaluations", title, logx=True
        )
        plot_hv_history(curves_t, folder / "hv_wall_time.png", "wall time (s)", title, logx=True)
        return {
            "reference_point": list(norm.reference_point),
            "methods": out,
            "wind_scale": s0.wind_scale,
            "title": title,
        }
    finally:
        for s in stores.values():
            s._con.close()


def run_comparison(
    scenario,
    out: str | Path,
    workers: int | None = None,  # noqa: ANN001
    scheduler: str | None = None,
    progress: bool = False,
    methods=COMPARED,
    **overrides: Any,
) -> dict[str, Any]:  # noqa: ANN001
    """Run (or resume) every method of ``methods`` into ``out/<method>`` and compare.

    Everything is checked before the first evaluation: ``out`` (a new folder or a
    comparison folder), each ``out/<method>`` (new, or a run of that method),
    ``workers``, ``scheduler`` and the settings.
    """

    out = Path(out)
    _check_comparison_folder(out, methods)
    check_executor(workers, scheduler)
    for m in methods:
        make_settings(scenario, m, **overrides)
    scenario.check_inputs()
    for m in methods:  # the first new run makes ``out`` (after connecting its executor)
        d = out / m
        if (d / "evaluations.sqlite").exists():
            resume_study(d, workers, scheduler, progress)
        else:
            run_study(scenario, m, d, workers, scheduler, progress, **overrides)
    out.mkdir(parents=True, exist_ok=True)
    result = comparison_metrics(out, methods)
    result = {
        "reference_point": result["reference_point"],
        "scenario": scenario.name,
        "wind_scale": result["wind_scale"],
        "methods": result["methods"],
    }
    (out / "comparison.json").write_text(json.dumps(result, indent=2))
    with (out / "comparison.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        cols = ["hypervolume", "igd", "evaluations", "failed", "wall_s", "n_pareto"]
        w.writerow(["method", *cols])
        for m, d in result["methods"].items():
            w.writerow([m, *(d[c] for c in cols)])
    return result


def _check_comparison_folder(out: Path, methods: Sequence[str]) -> None:
    """Raise :class:`StoreError` unless ``out`` can hold (or holds) a comparison."""
    if out.exists() and not out.is_dir():
        raise StoreError(f"{out}: is a file, not a folder; choose another --out")
    if not (out / "comparison.json").exists():
        foreign = [n for n in FOREIGN_FILES if (out / n).exists()]
        if (out / "evaluations.sqlite").exists() or foreign:
            files = ", ".join(foreign) or "evaluations.sqlite"
            raise StoreError(
                f"{out}: holds another run ({files}), not a comparison; choose another --out"
            )
    for m in methods:
        d = out / m
        if (d / "evaluations.sqlite").exists():
            method = load_settings(d).method
            RunStore.check(d, tables=True)
            if method != m:
                raise StoreError(f"{d}: holds a run of {method!r}, not of {m!r}")
        else:
            RunStore.check_new(d)


def _read_comparison(path: Path) -> dict[str, Any]:
    """``comparison.json``, checked (one-line :class:`StoreError` when corrupted)."""
    cols = ("hypervolume", "igd", "evaluations", "failed", "wall_s", "n_pareto")
    try:
        c = json.loads(path.read_text())
        ok = (
            isinstance(c, dict)
            and {"scenario", "wind_scale", "reference_point", "methods"} <= set(c)
            and isinstance(c["methods"], dict)
            and all(isinstance(d, dict) and set(cols) <= set(d) for d in c["methods"].values())
            and isinstance(c["scenario"], str)
            and all(isinstance(m, str) and m.strip(".") and "/" not in m for m in c["methods"])
        )
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise StoreError(f"{path}: corrupted comparison ({exc})") from None
    if not ok:
        raise StoreError(f"{path}: corrupted comparison (missing keys)")
    return c


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return (
        f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{html.escape(path.name)}</figcaption></figure>"
    )


def _table(rows: list[list[Any]], head: list[str]) -> str:
    def cell(v: Any) -> str:
        return f"{v:.6g}" if isinstance(v, float) else html.escape(str(v))

    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


# Display units of the Pareto table (the CSV stays in SI units and radians).
_DISPLAY = {
    "alpha0": ("alpha0 [deg]", np.degrees),
    "theta0": ("theta0 [deg]", np.degrees),
    "delta_e0": ("delta_e0 [deg]", np.degrees),
    "mach0": ("Ma0 [-]", float),
    "w": ("w [-]", float),
    "J": ("J", float),
    "acc_max": ("acc_max [m/s^2]", float),
}


def _pareto_for_people(head: list[str], rows: list[list[str]]):
    """Pareto rows with angles in degrees and units in the headers (display only)."""
    out_head = [_DISPLAY.get(h, (h, None))[0] for h in head]
    out_rows = []
    for r in rows:
        row: list[Any] = []
        for h, v in zip(head, r, strict=False):
            conv = _DISPLAY.get(h, (h, None))[1]
            try:
                row.append(float(conv(float(v))) if conv else v)
            except ValueError:
                row.append(v)
        out_rows.append(row)
    return out_head, out_rows


def write_report(folder: str | Path, path: str | Path | None = None) -> Path:
    """One self-contained HTML page (figures as base64 PNG, tables) of a run folder or a
    comparison folder (one with ``comparison.json``)."""
    folder = Path(folder)
    path = Path(path) if path else folder / "report.html"
    if not folder.is_dir():
        raise StoreError(f"{folder}: not a run folder (no such folder)")
    if path.is_dir() or not path.parent.is_dir():
        raise StoreError(f"{path}: cannot write the report there (a folder, or no such folder)")
    if path.exists() and path.suffix.lower() not in (".html", ".htm"):
        raise StoreError(f"{path}: exists and is not an HTML file; not overwritten")
    is_comparison = (folder / "comparison.json").exists()
    if not is_comparison:
        load_settings(folder)  # a run folder, or one line saying why not
    parts = [f"<h1>landing-opt: {html.escape(str(folder))}</h1>"]
    if is_comparison:
        c = _read_comparison(folder / "comparison.json")
        parts.append(
            f"<p>Scenario: {html.escape(c['scenario'])}; wind scale "
            f"{c['wind_scale']}; reference point (J, acc_max) = "
            f"{c['reference_point']}</p>"
        )
        cols = ["hypervolume", "igd", "evaluations", "failed", "wall_s", "n_pareto"]
        parts.append(
            _table([[m, *(d[k] for k in cols)] for m, d in c["methods"].items()], ["method", *cols])
        )
        figs = [folder / n for n in ("fronts.png", "hv_evaluations.png", "hv_wall_time.png")]
        subs = [folder / m for m in c["methods"]]
    else:
        figs, subs = [], [folder]
    parts += [_img(f) for f in figs if f.exists()]
    for sub in subs:
        try:
            load_settings(sub)
            store = RunStore.open(sub)
        except StoreError:
            if sub == folder:
                raise
            continue
        try:
            summ = run_summary(store)
            st = store.settings
        finally:
            store._con.close()
        parts.append(f"<h2>{html.escape(summ.method)}</h2>")
        parts.append(_table([[k, v] for k, v in summ.to_json().items()], ["key", "value"]))
        keep = (
            "seed",
            "pop",
            "generations",
            "evaluations",
            "wind_scale",
            "w_bounds",
            "box_lower",
            "box_upper",
            "hv",
        )
        parts.append(_table([[k, st[k]] for k in keep], ["setting", "value"]))
        pareto = sub / "pareto.csv"
        if pareto.exists():
            try:
                with pareto.open(newline="") as fh:
                    rows = list(csv.reader(fh))
            except (OSError, UnicodeDecodeError, csv.Error) as exc:
                raise StoreError(f"{pareto}: unreadable ({exc})") from None
            if rows:
                head, body = _pareto_for_people(rows[0], rows[1:])
                parts.append(_table(body, head))
        parts += [
            _img(sub / n)
            for n in ("front.png", "parallel.png", "hypervolume.png", "sensitivity.png")
            if (sub / n).exists()
        ]
    style = (
        "body{font-family:sans-serif;max-width:1000px;margin:auto}"
        "table{border-collapse:collapse;margin:1em 0;font-size:12px}"
        "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}"
    )
    page = (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>landing-opt report"
        f"</title><style>{style}</style></head><body>{''.join(parts)}</body></html>"
    )
    try:
        path.write_text(page)
    except OSError as exc:
        raise StoreError(f"{path}: cannot write the report ({exc.strerror or exc})") from None
    return path
