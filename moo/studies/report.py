"""Self-contained HTML reports of every kind of run folder (``landing-opt report RUN``).

:func:`write_report` reads what the folder holds to tell its kind (:func:`run_kind`):
``solve`` and ``simulate`` (their ``run.json``, or ``solution.npz`` / the trajectory CSV
files of older runs), a multiobjective run of ``pareto``, ``baseline`` or ``sweep``
(``settings.json`` with ``evaluations.sqlite``), a ``compare`` folder
(``comparison.json``), a guidance Monte Carlo (``montecarlo.json``) and an ``atlas``
(``atlas.json``).  Every page says what was run, the scenario (aircraft, approach,
wind, objective, horizon, with units), the results under human names with their units
(the same numbers as ``summary.json``, to 6 significant digits; a dash where there is
none), each figure embedded as base64 PNG under a caption saying what it shows, and the
provenance the run recorded (else the report's own, labelled so).  Angles are shown in
degrees (the CSV files stay in SI units and radians).  A comparison adds the table of
every method (median and interquartile range of the hypervolume over the seeds, the raw
and equal-wall-time hypervolumes, the IGD to the exact front), the fronts over the exact
front, the hypervolume curves, the trajectories of each method's knee design, and per
method its seeds and the front of its median seed.
"""

from __future__ import annotations

import csv
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.guidance import FlightRecord
from moo.evaluations.run_store import EvalRecord, RunStore, StoreError
from moo.figures.report import plot_front_trajectories
from moo.methods.registry import METHOD_REGISTRY, method_of
from moo.metrics.fronts import pareto_mask
from moo.runtime import RecordLog
from moo.runtime.provenance import RUN_FILE
from moo.studies.guidance_report import guidance_page
from moo.studies.html_page import html_figure, html_page, html_table
from moo.studies.report_parts import (
    CAPTIONS,
    figure,
    j_description,
    provenance_block,
    quantity_rows,
    results_table,
    scenario_block,
    scenario_of,
)
from moo.studies.report_single import atlas_page, read_json, simulate_page, solve_page
from moo.studies.runs import load_settings, run_summary
from ocp.landing.design import DESIGN_NAMES
from ocp.model.trajectory import Trajectory
from ocp.scenario import scenario_from_dict

__all__ = ["KINDS", "run_kind", "write_report"]

_METHOD_COLS = ("hypervolume", "evaluations", "wall_s", "n_pareto")


def _read_comparison(path: Path) -> dict[str, Any]:
    """``comparison.json``, checked (one-line :class:`StoreError` when corrupted)."""
    cols = _METHOD_COLS
    try:
        c = json.loads(path.read_text())
        ok = (
            isinstance(c, dict)
            and {"scenario", "reference_point", "methods"} <= set(c)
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


_DEG = ("alpha0", "theta0", "delta_e0")
_LABEL = {
    "alpha0": "alpha0 [deg]",
    "mach0": "Ma0 [-]",
    "theta0": "theta0 [deg]",
    "delta_e0": "delta_e0 [deg]",
}


def _design(r: EvalRecord, method: str) -> list[float]:
    """``(alpha0, mach0, theta0, delta_e0)`` of an evaluation (rad): the flown gate or
    initial state of ``ga-control``, else the first four variables."""
    if method_of(method).knots:
        return [float(v) for v in (r.extra or {}).get("design", [np.nan] * 4)]
    return [float(v) for v in np.asarray(r.x, float)[:4]]


def _front_table(store: RunStore, method: str, limit: int = 60) -> str:
    """The non-dominated designs in degrees, sorted by J (every ``k``-th beyond ``limit``)."""
    ok = [r for r in store.records() if r.success]
    if not ok:
        return "<p>No feasible design.</p>"
    F = np.array([r.objectives for r in ok])
    front = sorted((r for r, m in zip(ok, pareto_mask(F), strict=True) if m), key=lambda r: r.J)
    step = max(1, int(np.ceil(len(front) / limit)))
    fifth = {"w": "w [-]", "eps": "eps [m/s^2]"}
    head = ["key", *(_LABEL[n] for n in DESIGN_NAMES)]
    extra_col = None
    for k in ("w", "eps"):
        if any((r.extra or {}).get(k) is not None for r in front) and not method_of(method).knots:
            extra_col = k
    if extra_col:
        head.append(fifth[extra_col])
    head += ["J [m^2 s + deg^2 s]", "acc_max [m/s^2]", "t(acc_max) [s]"]
    rows = []
    for r in front[::step]:
        d = _design(r, method)
        row: list[Any] = [r.key]
        row += [
            float(np.degrees(v)) if n in _DEG else v for n, v in zip(DESIGN_NAMES, d, strict=True)
        ]
        if extra_col:
            v = (r.extra or {}).get(extra_col)
            row.append(None if v is None else float(v))
        t_acc = (r.extra or {}).get("t_acc_max_s")
        row += [float(r.J), float(r.acc_max), None if t_acc is None else float(t_acc)]
        rows.append(row)
    note = f"<p>{len(front)} non-dominated designs" + (
        f", every {step}th shown.</p>" if step > 1 else ".</p>"
    )
    return note + html_table(rows, head)


_SETTING = {
    "method": "method",
    "seed": "seed",
    "pop": "population size",
    "generations": "generations",
    "evaluations": "evaluations asked",
    "wind_scale": "wind scale [-]",
}

#: The rows of a run's summary, in order (``anchors`` after them).
_RUN_KEYS = (
    "method",
    "hypervolume",
    "n_pareto",
    "evaluations_total",
    "evaluations_new",
    "failed",
    "wall_s",
    "front_acc_max_at_start",
    "exact_run_dir",
    "igd_to_exact",
)
_ANCHOR_KEYS = ("J_utopia", "acc_nadir", "acc_utopia", "J_nadir")


def _settings_table(st: dict[str, Any]) -> str:
    """The run's settings for people: the design box in degrees, one row per variable."""
    rows: list[list[Any]] = []
    for k in ("method", "seed", "pop", "generations", "evaluations", "wind_scale"):
        if k in st:
            rows.append([_SETTING.get(k, k), st[k]])
    shown = METHOD_REGISTRY[st["method"]].report_keys if st.get("method") in METHOD_REGISTRY else ()
    for k in shown:
        if k == "w_bounds":
            rows.append(["w bounds [-]", f"{st['w_bounds'][0]:g} .. {st['w_bounds'][1]:g}"])
        elif k in st:
            rows.append([_SETTING.get(k, k.replace("_", " ")), st[k]])
    for n, lo, hi in zip(DESIGN_NAMES, st["box_lower"], st["box_upper"], strict=True):
        conv = np.degrees if n in _DEG else float
        rows.append([f"box {_LABEL[n]}", f"{conv(lo):.4g} .. {conv(hi):.4g}"])
    hv = st.get("hv", [None, None, None])
    rows.append(["hypervolume J range (log) [-]", f"{hv[0]:g} .. {hv[1]:g}"])
    rows.append(["hypervolume acc_max reference [m/s^2]", f"{hv[2]:g}"])
    return html_table(rows, ["setting", "value"])


def _knee(folder: Path) -> Trajectory | None:
    p = folder / "solution.csv"
    if not p.exists():
        return None
    try:
        return Trajectory.from_csv(p)
    except (OSError, ValueError):
        return None


def _check_pareto_csv(sub: Path) -> None:
    """A run's ``pareto.csv`` must be readable (a corrupted one: one line naming it)."""
    pareto = sub / "pareto.csv"
    if pareto.exists():
        try:
            with pareto.open(newline="") as fh:
                list(csv.reader(fh))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise StoreError(f"{pareto}: unreadable ({exc})") from None


def _run_section(sub: Path, title: str) -> tuple[str, Trajectory | None]:
    """The HTML of one run folder, and its knee trajectory."""
    _check_pareto_csv(sub)
    store = RunStore.open(sub, read_only=True)
    try:
        summ = run_summary(store)
        st = store.settings
        front = _front_table(store, summ.method)
    finally:
        store.close()
    parts = [f"<h2>{html.escape(title)}</h2>"]
    doc = summ.to_json()
    rows = quantity_rows(doc, _RUN_KEYS)
    rows += quantity_rows(doc.get("anchors") or {}, _ANCHOR_KEYS)
    parts.append(results_table(rows))
    parts.append("<h3>Settings</h3>" + _settings_table(st))
    parts.append("<h3>Non-dominated designs</h3>" + front)
    parts += [
        figure(sub, n) for n in ("front.png", "parallel.png", "hypervolume.png", "sensitivity.png")
    ]
    return "".join(parts), _knee(sub)


def _method_runs(folder: Path, method: str) -> list[Path]:
    d = folder / method
    if (d / "settings.json").exists():
        return [d]
    return sorted((p for p in d.glob("seed-*") if (p / "settings.json").exists()), key=_seed_of)


def _seed_of(p: Path) -> int:
    try:
        return int(p.name.split("-", 1)[1])
    except (IndexError, ValueError):
        return 0


def _comparison(folder: Path) -> tuple[list[str], dict[str, Trajectory]]:
    c = _read_comparison(folder / "comparison.json")
    parts = ["<h2>Results</h2>"]
    norm = c.get("normalization") or {}
    if norm:
        parts.append(
            "<p>Hypervolume: J normalized as "
            f"{html.escape(str(norm.get('J')))} (J_min {norm.get('J_min'):g}, J_max "
            f"{norm.get('J_max'):g}), acc_max as {html.escape(str(norm.get('acc_max')))} "
            f"(acc_hi {norm.get('acc_hi_mps2'):g} m/s&sup2;), reference point (1, 1); the raw "
            f"hypervolume has its reference at {html.escape(str(norm.get('raw_reference')))}"
            f" = (J {c['reference_point_raw'][0]:.4g}, acc_max "
            f"{c['reference_point_raw'][1]:.4g} m/s&sup2;), as a fraction of its box. "
            f"Equal wall time: {c.get('equal_wall_s') or 0:.1f} s (the median of the ocp-nsga2 "
            "seeds).</p>"
        )
    head = [
        "method",
        "hypervolume median [-]",
        "hypervolume q25 [-]",
        "hypervolume q75 [-]",
        "hypervolume raw [-]",
        "hypervolume at equal wall time [-]",
        "IGD to the exact front [-]",
        "evaluations",
        "wall time [s]",
        "non-dominated designs",
    ]
    rows = []
    for m, d in c["methods"].items():
        q = d.get("hypervolume_iqr") or [None, None]
        rows.append(
            [
                m,
                d["hypervolume"],
                q[0],
                q[1],
                d.get("hypervolume_raw"),
                d.get("hypervolume_at_equal_wall"),
                d.get("igd_to_exact"),
                d["evaluations"],
                d["wall_s"],
                d["n_pareto"],
            ]
        )
    parts.append(html_table(rows, head, css="results"))
    parts += [figure(folder, n) for n in ("fronts.png", "hv_evaluations.png", "hv_wall_time.png")]
    knees: dict[str, Trajectory] = {}
    sections = []
    for m in c["methods"]:
        runs = _method_runs(folder, m)
        if not runs:
            continue
        hv = []
        for r in runs:
            st = RunStore.open(r, read_only=True)
            try:
                summ = run_summary(st)
            finally:
                st.close()
            hv.append((summ.hypervolume, r, summ))
        hv.sort(key=lambda t: t[0])
        median_run = hv[len(hv) // 2][1]
        if len(runs) > 1:
            seed_rows = [
                [r.name, s.hypervolume, s.evaluations_total, s.failed, s.wall_s, s.n_pareto]
                for _, r, s in sorted(hv, key=lambda t: _seed_of(t[1]))
            ]
            sections.append(f"<h2>{html.escape(m)}: seeds</h2>")
            sections.append(
                html_table(
                    seed_rows,
                    [
                        "run",
                        "hypervolume [-]",
                        "evaluations",
                        "failed evaluations",
                        "wall time [s]",
                        "non-dominated designs",
                    ],
                )
            )
        title = f"{m}" + (f" (median seed: {median_run.name})" if len(runs) > 1 else "")
        html_part, knee = _run_section(median_run, title)
        sections.append(html_part)
        if knee is not None:
            knees[m] = knee
    return parts + ["__TRAJECTORIES__"] + sections, knees


#: The kinds of run folder a report is made of, with the files that tell them.
KINDS = {
    "solve": "run.json of kind solve (or solution.npz with summary.json)",
    "simulate": "run.json of kind simulate (or trajectory_wind.csv with summary.json)",
    "pareto": "settings.json with evaluations.sqlite (pareto, baseline, sweep runs)",
    "compare": "comparison.json",
    "guidance": "montecarlo.json",
    "atlas": "atlas.json",
}


def run_kind(folder: Path) -> str:
    """The kind of run in ``folder`` (a key of :data:`KINDS`), from what it holds; a
    one-line :class:`StoreError` for a folder that is none."""
    if not folder.is_dir():
        raise StoreError(f"{folder}: not a run folder (no such folder)")
    if (folder / "comparison.json").exists():
        return "compare"
    for name, kind in (("montecarlo.json", "guidance"), ("atlas.json", "atlas")):
        if (folder / name).exists():
            return kind
    if (folder / "settings.json").exists() or (folder / "evaluations.sqlite").exists():
        return "pareto"
    if (folder / RUN_FILE).exists():
        kind = read_json(folder / RUN_FILE).get("kind")
        if kind in ("solve", "simulate"):
            return str(kind)
        raise StoreError(f"{folder / RUN_FILE}: unknown kind of run {kind!r}")
    if (folder / "summary.json").exists():
        if (folder / "solution.npz").exists() or (folder / "solution.csv").exists():
            return "solve"
        if (folder / "trajectory_wind.csv").exists():
            return "simulate"
    raise StoreError(
        f"{folder}: not a run folder (none of run.json, settings.json, comparison.json, "
        "montecarlo.json, atlas.json)"
    )


def _trajectories(folder: Path, knees: dict[str, Trajectory], settings: Any) -> str:
    """The figure of the knee designs' trajectories (empty without one)."""
    if not knees:
        return ""
    first = next(iter(knees.values()))
    a0 = float(np.arctan2(-(first["h"][-1] - first["h"][0]), first["x"][-1] - first["x"][0]))
    a0 = _reference_angle(folder, settings, a0)
    fig = plot_front_trajectories(
        knees, folder / "trajectories.png", a0, "knee design of each front (on the ruler)"
    )
    return "<h2>Trajectories of the knee designs</h2>" + html_figure(
        fig, CAPTIONS["trajectories.png"]
    )


def _objective_text(sc: Any) -> str:
    return f"two objectives, minimize both J and acc_max [m/s^2]; {j_description(sc)}"


def _stamp_provenance(run: Path) -> Any:
    """The provenance in a multiobjective run's stamp (``None`` without one)."""
    try:
        store = RunStore.open(run, read_only=True)
    except StoreError:
        return None
    try:
        return (store.stamp or {}).get("provenance")
    finally:
        store.close()


def _pareto_page(folder: Path) -> tuple[str, list[str]]:
    settings = load_settings(folder)  # a run folder, or one line saying why not
    sc = scenario_of(settings.scenario_doc, settings.scenario_source)
    extra = [("wind scale", settings.wind_scale, "-")]
    name = sc.name if sc else folder.name
    html_part, knee = _run_section(folder, f"Results: {settings.method}")
    knees = {} if knee is None else {settings.method: knee}
    parts = [
        scenario_block(sc, _objective_text(sc), extra, name=name),
        html_part,
        _trajectories(folder, knees, settings),
        provenance_block(_stamp_provenance(folder), "evaluations.sqlite"),
    ]
    command = (
        METHOD_REGISTRY[settings.method].command if settings.method in METHOD_REGISTRY else "pareto"
    )
    title = f"landing-opt {command}: {settings.method} front of scenario {name}"
    return title, parts


def _compare_page(folder: Path) -> tuple[str, list[str]]:
    c = _read_comparison(folder / "comparison.json")
    runs = [r for m in c["methods"] for r in _method_runs(folder, m)]
    settings = None
    for r in runs:
        try:
            settings = load_settings(r)
            break
        except StoreError:
            continue
    sc = scenario_of(settings.scenario_doc, settings.scenario_source) if settings else None
    extra = [
        ("wind scale", c.get("wind_scale", 1.0), "-"),
        ("seeds", ", ".join(str(x) for x in c.get("seeds", [])) or None, ""),
        ("methods", ", ".join(c["methods"]), ""),
    ]
    body, knees = _comparison(folder)
    traj = _trajectories(folder, knees, None)
    recorded, where = c.get("provenance"), "comparison.json"
    if not recorded and runs:
        recorded, where = _stamp_provenance(runs[0]), f"{runs[0].relative_to(folder)}"
    parts = [scenario_block(sc, _objective_text(sc), extra, name=c["scenario"])]
    parts += [traj if b == "__TRAJECTORIES__" else b for b in body]
    parts.append(provenance_block(recorded, where))
    title = f"landing-opt compare: {len(c['methods'])} methods on scenario {c['scenario']}"
    return title, parts


def _guidance_page(folder: Path) -> tuple[str, list[str]]:
    summary_path = folder / "summary.json"
    if not summary_path.exists():
        raise StoreError(f"{folder}: the guidance Monte Carlo has not finished (no summary.json)")
    summary = read_json(summary_path)
    flights = folder / "flights.jsonl"
    records = (
        RecordLog(flights, FlightRecord.from_json, "a flight record", read_only=True).by_key()
        if flights.exists()
        else {}
    )
    try:
        return guidance_page(folder, summary, records)
    except (KeyError, TypeError) as exc:
        raise StoreError(f"{summary_path}: not a guidance summary (missing {exc})") from None


_PAGES = {
    "solve": solve_page,
    "simulate": simulate_page,
    "pareto": _pareto_page,
    "compare": _compare_page,
    "guidance": _guidance_page,
    "atlas": atlas_page,
}


def write_report(folder: str | Path, path: str | Path | None = None) -> Path:
    """Write the self-contained HTML page (figures as base64 PNG, tables) of the run
    folder ``folder`` of any of the :data:`KINDS` to ``path`` (default
    ``folder/report.html``); returns the path.  A folder that is no run, or an output
    path that cannot be written: one-line :class:`StoreError`."""
    folder = Path(folder)
    path = Path(path) if path else folder / "report.html"
    kind = run_kind(folder)
    if path.is_dir() or not path.parent.is_dir():
        raise StoreError(f"{path}: cannot write the report there (a folder, or no such folder)")
    if path.exists() and path.suffix.lower() not in (".html", ".htm"):
        raise StoreError(f"{path}: exists and is not an HTML file; not overwritten")
    title, parts = _PAGES[kind](folder)
    page = html_page(title, [p for p in parts if p])
    try:
        path.write_text(page)
    except OSError as exc:
        raise StoreError(f"{path}: cannot write the report ({exc.strerror or exc})") from None
    return path


def _reference_angle(folder: Path, settings: Any, fallback: float) -> float:
    """J's reference angle (rad) of the scenario the folder's runs used."""
    try:
        if settings is None:
            # any OCP method's run: the runs of a comparison share their scenario
            ocp = [m.name for m in METHOD_REGISTRY.values() if not m.simulated]
            first = next(p for m in ocp for p in _method_runs(folder, m))
            settings = load_settings(first)
        sc = scenario_from_dict(settings.scenario_doc or {}, source=settings.scenario_source)
        return float(sc.objective.angle(fallback))
    except (StopIteration, StoreError, ValueError, OSError):
        return fallback
