"""Self-contained HTML reports of a run folder or of a comparison folder.

``write_report`` turns a folder into one HTML page with the figures embedded as base64
PNG: for a comparison (``comparison.json``, :mod:`moo.studies.compare`) the table of every
method (median and interquartile range of the hypervolume over the seeds, the raw and
equal-wall-time hypervolumes, the IGD to the exact front), the fronts over the exact front,
the hypervolume curves, the trajectories of each method's knee design, and per method its
seeds and the front of its median seed; for a run its summary, settings and front.  Angles
are shown in degrees with their units (the CSV files stay in SI units and radians).
"""

from __future__ import annotations

import csv
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.run_store import EvalRecord, RunStore, StoreError
from moo.figures.report import plot_front_trajectories
from moo.methods.registry import METHOD_REGISTRY, method_of
from moo.metrics.fronts import pareto_mask
from moo.studies.html_page import html_figure, html_page, html_table
from moo.studies.runs import load_settings, run_summary
from ocp.landing.design import DESIGN_NAMES
from ocp.model.trajectory import Trajectory
from ocp.scenario import scenario_from_dict

__all__ = ["write_report"]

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
            row.append("-" if v is None else float(v))
        t_acc = (r.extra or {}).get("t_acc_max_s")
        row += [float(r.J), float(r.acc_max), "-" if t_acc is None else float(t_acc)]
        rows.append(row)
    note = f"<p>{len(front)} non-dominated designs" + (
        f", every {step}th shown.</p>" if step > 1 else ".</p>"
    )
    return note + html_table(rows, head)


def _settings_table(st: dict[str, Any]) -> str:
    """The run's settings for people: the design box in degrees, one row per variable."""
    rows: list[list[Any]] = []
    for k in ("method", "seed", "pop", "generations", "evaluations", "wind_scale"):
        if k in st:
            rows.append([k, st[k]])
    shown = METHOD_REGISTRY[st["method"]].report_keys if st.get("method") in METHOD_REGISTRY else ()
    for k in shown:
        if k == "w_bounds":
            rows.append(["w bounds [-]", f"{st['w_bounds'][0]:g} .. {st['w_bounds'][1]:g}"])
        elif k in st:
            rows.append([k, st[k]])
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
    rows = [[k, v] for k, v in summ.to_json().items() if k not in ("anchors", "dominating_exact")]
    parts.append(html_table(rows, ["key", "value"]))
    parts.append(_settings_table(st))
    parts.append(front)
    parts += [
        html_figure(sub / n)
        for n in ("front.png", "parallel.png", "hypervolume.png", "sensitivity.png")
        if (sub / n).exists()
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


def _dash(v: Any) -> Any:
    return "-" if v is None else v


def _comparison(folder: Path) -> tuple[list[str], dict[str, Trajectory]]:
    c = _read_comparison(folder / "comparison.json")
    parts = [
        f"<p>Scenario: {html.escape(c['scenario'])}; wind scale {c.get('wind_scale', 1.0)}; "
        f"seeds {html.escape(str(c.get('seeds', [])))}.</p>"
    ]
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
        "HV median",
        "HV q25",
        "HV q75",
        "HV raw",
        "HV at equal wall",
        "IGD to exact",
        "evaluations",
        "wall [s]",
        "non-dominated",
    ]
    rows = []
    for m, d in c["methods"].items():
        q = d.get("hypervolume_iqr") or ["-", "-"]
        rows.append(
            [
                m,
                d["hypervolume"],
                q[0],
                q[1],
                d.get("hypervolume_raw", "-"),
                "-"
                if d.get("hypervolume_at_equal_wall") is None
                else d["hypervolume_at_equal_wall"],
                _dash(d.get("igd_to_exact")),
                d["evaluations"],
                d["wall_s"],
                d["n_pareto"],
            ]
        )
    parts.append(html_table(rows, head))
    parts += [
        html_figure(folder / n)
        for n in ("fronts.png", "hv_evaluations.png", "hv_wall_time.png")
        if (folder / n).exists()
    ]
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
                    ["run", "hypervolume", "evaluations", "failed", "wall [s]", "non-dominated"],
                )
            )
        title = f"{m}" + (f" (median seed: {median_run.name})" if len(runs) > 1 else "")
        html_part, knee = _run_section(median_run, title)
        sections.append(html_part)
        if knee is not None:
            knees[m] = knee
    return parts + ["__TRAJECTORIES__"] + sections, knees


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
        settings = load_settings(folder)  # a run folder, or one line saying why not
    parts = [f"<h1>landing-opt: {html.escape(str(folder))}</h1>"]
    if is_comparison:
        body, knees = _comparison(folder)
        a0_doc = None
    else:
        html_part, knee = _run_section(folder, settings.method)
        body, knees = (
            ["__TRAJECTORIES__", html_part],
            ({} if knee is None else {settings.method: knee}),
        )
        a0_doc = settings
    traj_html = ""
    if knees:
        first = next(iter(knees.values()))
        a0 = float(np.arctan2(-(first["h"][-1] - first["h"][0]), first["x"][-1] - first["x"][0]))
        a0 = _reference_angle(folder, a0_doc, a0)
        fig = plot_front_trajectories(
            knees, folder / "trajectories.png", a0, "knee design of each front (on the ruler)"
        )
        traj_html = "<h2>Trajectories of the knee designs</h2>" + html_figure(fig)
    parts += [traj_html if b == "__TRAJECTORIES__" else b for b in body]
    page = html_page("landing-opt report", parts)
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
