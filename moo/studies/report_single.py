"""The report pages of the run folders of ``solve``, ``simulate`` and ``atlas``: the
scenario, the numbers of ``summary.json`` with human names and units, the figures with
captions and the provenance the run recorded (:mod:`moo.studies.report` picks the kind
and writes the page)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from moo.evaluations.run_store import StoreError
from moo.runtime.provenance import RUN_FILE
from moo.studies.html_page import DASH, html_table
from moo.studies.report_parts import (
    figure,
    j_description,
    provenance_block,
    quantity_rows,
    results_table,
    scenario_block,
    scenario_from_file,
    scenario_of,
)

__all__ = ["atlas_page", "read_json", "simulate_page", "solve_page"]

Page = tuple[str, list[str]]

_SOLVE_KEYS = (
    "status",
    "J",
    "acc_max",
    "J_fixed_control",
    "acc_max_fixed_control",
    "iterations",
    "solve_s",
    "build_s",
    "transcription",
    "n_variables",
    "resim_max_dh_m",
    "resim_max_dV_mps",
    "resim_within_tolerance",
)
_SIM_KEYS = (
    "J",
    "acc_max",
    "t_final_s",
    "h_final_m",
    "max_glide_dev_m",
    "crashed",
    "contact_time_s",
    "contact_x_m",
)
_ATLAS_KEYS = (
    "solves",
    "failed",
    "infeasible",
    "solver_failed",
    "skipped",
    "survivable_fraction",
    "wall_s",
    "solves_per_s",
    "workers",
)
_ATLAS_NAMES = {
    "failed": ("points without a known approach (infeasible or solver failed)", ""),
    "solves": ("grid points solved", ""),
}
_MODES = {
    "J": "minimize J",
    "acc_max": "minimize acc_max",
}


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object file of a run folder (one-line :class:`StoreError` otherwise)."""
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise StoreError(f"{path}: unreadable ({exc})") from None
    if not isinstance(doc, dict):
        raise StoreError(f"{path}: not a JSON object")
    return doc


def _summary(folder: Path, kind: str) -> dict[str, Any]:
    """The run's ``summary.json``, checked to hold the objectives (one-line
    :class:`StoreError` otherwise)."""
    path = folder / "summary.json"
    if not path.exists():
        raise StoreError(f"{folder}: the {kind} run has not finished (no summary.json)")
    s = read_json(path)
    missing = [k for k in ("J", "acc_max") if not isinstance(s.get(k), int | float)]
    if missing:
        raise StoreError(f"{path}: not a {kind} summary (no {', '.join(missing)})")
    return s


def _run_provenance(folder: Path) -> str:
    p = folder / RUN_FILE
    doc = read_json(p) if p.exists() else {}
    return provenance_block(doc.get("provenance"), RUN_FILE)


def _objective(mode: str, sc: Any) -> str:
    """A run's objective in words: the mode, and what J is."""
    head = _MODES.get(mode, f"minimize J with acc_max <= {mode.partition('=')[2]} m/s^2")
    return f"{head}; {j_description(sc)}"


def solve_page(folder: Path) -> Page:
    """The page of a ``solve`` run folder."""
    s = _summary(folder, "solve")
    sc = scenario_from_file(folder / "scenario.toml")
    name = sc.name if sc else folder.name
    parts = [scenario_block(sc, _objective(str(s.get("mode", "J")), sc), name=name)]
    rows = quantity_rows(s, _SOLVE_KEYS)
    still = s.get("still_air")
    if isinstance(still, Mapping):
        rows += quantity_rows(still, ("status", "J", "acc_max"), prefix="still air: ")
    warm = s.get("warm")
    if isinstance(warm, Mapping):
        rows += [
            ["warm start from", warm.get("from"), DASH],
            ["warm start abandoned because", warm.get("abandoned"), DASH],
            ["warm start iterations", warm.get("iterations"), DASH],
        ]
    parts += ["<h2>Results</h2>", results_table(rows)]
    mesh = s.get("mesh_rounds") or []
    if mesh:
        parts.append("<h2>Mesh refinement</h2>")
        parts.append(
            html_table(
                [
                    [r.get("N"), r.get("status"), r.get("max_dh_m"), r.get("max_dV_mps")]
                    for r in mesh
                ],
                [
                    "intervals",
                    "status",
                    "largest altitude error [m]",
                    "largest airspeed error [m/s]",
                ],
            )
        )
    viol = s.get("violations") or []
    if viol:
        parts.append("<h2>Largest constraint violations</h2>")
        parts.append(
            html_table(
                [[v.get("name"), v.get("value"), v.get("t")] for v in viol],
                ["constraint", "violation (the constraint's unit)", "at time [s]"],
            )
        )
    parts.append(figure(folder, "solution.png"))
    parts.append(_run_provenance(folder))
    return f"landing-opt solve: optimal approach of scenario {name}", parts


def simulate_page(folder: Path) -> Page:
    """The page of a ``simulate`` run folder."""
    s = _summary(folder, "simulate")
    toml = folder / "scenario.toml"
    sc = scenario_from_file(toml) if toml.exists() else None
    extra = [] if sc else [("aircraft", s.get("aircraft"), ""), ("wind", s.get("wind"), "")]
    objective = f"none (fixed trim controls flown); measured: {j_description(sc)}"
    name = str(s.get("scenario") or folder.name)
    parts = [scenario_block(sc, objective, extra, name=name)]
    rows = quantity_rows(s, _SIM_KEYS)
    trim = s.get("trim")
    if isinstance(trim, Mapping):
        rows += quantity_rows(trim, ("alpha_deg", "theta_deg", "elevator_rad", "throttle"))
    still = s.get("still_air")
    if isinstance(still, Mapping):
        keys = ("J", "acc_max", "h_final_m", "max_glide_dev_m", "crashed")
        rows += quantity_rows(still, keys, prefix="still air: ")
    parts += ["<h2>Results</h2>", results_table(rows)]
    parts.append(figure(folder, "approach.png"))
    parts.append(_run_provenance(folder))
    return f"landing-opt simulate: fixed trim controls in scenario {name}", parts


def atlas_page(folder: Path) -> Page:
    """The page of an ``atlas`` run folder."""
    meta = read_json(folder / "atlas.json")
    s = read_json(folder / "summary.json") if (folder / "summary.json").exists() else {}
    sc = scenario_of(meta.get("scenario"), meta.get("scenario_source"))
    grid = meta.get("grid") or {}
    extra = [
        (f"grid {n}", f"{min(v):g} .. {max(v):g} ({len(v)} values)", _wind_unit(sc, n))
        for n, v in grid.items()
        if isinstance(v, list) and v
    ]
    extra += [
        ("boundary NLP", bool(meta.get("boundary")), ""),
        ("stop a line at its first infeasible point", bool(meta.get("stop_at_infeasible")), ""),
    ]
    name = sc.name if sc else folder.name
    parts = [scenario_block(sc, _objective(str(meta.get("objective", "J")), sc), extra, name)]
    if not s:
        parts.append("<p>The atlas has not finished: no summary.json yet.</p>")
    else:
        rows = quantity_rows(s, _ATLAS_KEYS, names=_ATLAS_NAMES)
        over = s.get("survivable_over") or {}
        rows += [["grid points", s.get("points"), DASH]]
        rows += [["horizon of each approach", over.get("horizon_s"), "s"]]
        parts += ["<h2>Results</h2>", results_table(rows)]
        bound = s.get("boundary") or []
        if bound:
            head = list(dict.fromkeys(k for row in bound for k in row))
            parts.append("<h2>Survivability boundary</h2>")
            parts.append(
                "<p>Per combination of the other parameters, the strongest value of the "
                "first (continuation) parameter with a feasible approach; a dash where "
                "there is none.</p>"
            )
            parts.append(
                html_table([[row.get(k) for k in head] for row in bound], [_unit(k) for k in head])
            )
    parts.append(figure(folder, "atlas.png"))
    parts.append(provenance_block((meta.get("stamp") or {}).get("provenance"), "atlas.json"))
    return f"landing-opt atlas: survivability over the wind grid of scenario {name}", parts


def _wind_unit(sc: Any, name: str) -> str:
    """The unit of the wind model's parameter ``name`` (SI)."""
    try:
        wind = sc.wind()
        return next(f.metadata.get("unit", "") for f in dataclasses.fields(wind) if f.name == name)
    except (AttributeError, StopIteration, TypeError):
        return "SI"


def _unit(key: str) -> str:
    """A boundary column's key as a heading: ``KW_max_mps`` -> ``KW max [m/s]``."""
    for suffix, unit in (("_mps", "m/s"), ("_m", "m")):
        if key.endswith(suffix):
            return f"{key[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return key.replace("_", " ")
