"""The blocks every run report shares: the scenario table, the provenance block and a
results table that gives each ``summary.json`` number a human name and its unit.

The numbers are the files' own (shown with 6 significant digits by
:func:`moo.studies.html_page.html_table`); missing ones are a dash, never ``None``."""

from __future__ import annotations

import dataclasses
import html
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from moo.runtime import provenance
from moo.studies.html_page import DASH, html_figure, html_table
from ocp.scenario import Scenario, load_scenario, scenario_from_dict

__all__ = [
    "CAPTIONS",
    "J_UNIT",
    "QUANTITIES",
    "figure",
    "j_description",
    "provenance_block",
    "quantity_rows",
    "results_table",
    "scenario_block",
    "scenario_from_file",
    "scenario_of",
]

#: The unit of the glide-path objective J (distance squared and elevator angle squared,
#: integrated over time).
J_UNIT = "m^2 s + deg^2 s"

#: Human name and unit of the ``summary.json`` keys the reports show.
QUANTITIES: dict[str, tuple[str, str]] = {
    "J": ("glide-path objective J", J_UNIT),
    "acc_max": ("largest acceleration acc_max", "m/s^2"),
    "status": ("solver status", ""),
    "iterations": ("solver iterations", ""),
    "solve_s": ("solve time", "s"),
    "build_s": ("NLP build time", "s"),
    "resim_max_dh_m": ("re-simulation: largest altitude error", "m"),
    "resim_max_dV_mps": ("re-simulation: largest airspeed error", "m/s"),
    "resim_within_tolerance": ("re-simulation within tolerance", ""),
    "J_fixed_control": ("J of the fixed trim controls", J_UNIT),
    "acc_max_fixed_control": ("acc_max of the fixed trim controls", "m/s^2"),
    "transcription": ("transcription", ""),
    "n_variables": ("decision variables", ""),
    "mode": ("objective", ""),
    "t_final_s": ("final time", "s"),
    "h_final_m": ("final altitude", "m"),
    "max_glide_dev_m": ("largest glide-path deviation", "m"),
    "crashed": ("hit the ground", ""),
    "contact_time_s": ("time of ground contact", "s"),
    "contact_x_m": ("distance of ground contact", "m"),
    "alpha_deg": ("trim angle of attack", "deg"),
    "theta_deg": ("trim pitch angle", "deg"),
    "elevator_rad": ("trim elevator", "rad"),
    "throttle": ("trim throttle", "-"),
    "method": ("method", ""),
    "evaluations_total": ("evaluations", ""),
    "evaluations_new": ("evaluations added by the last start or resume", ""),
    "failed": ("failed evaluations", ""),
    "n_pareto": ("non-dominated designs", ""),
    "hypervolume": ("hypervolume (normalized)", "-"),
    "wall_s": ("wall time", "s"),
    "front_acc_max_at_start": ("front designs with acc_max at t = 0", ""),
    "exact_run_dir": ("exact front's run folder", ""),
    "igd_to_exact": ("IGD to the exact front", "-"),
    "J_utopia": ("anchor: smallest J", J_UNIT),
    "J_nadir": ("anchor: J at the smallest acc_max", J_UNIT),
    "acc_utopia": ("anchor: smallest acc_max", "m/s^2"),
    "acc_nadir": ("anchor: acc_max at the smallest J", "m/s^2"),
    "solves": ("solves", ""),
    "skipped": ("points skipped beyond an infeasible one", ""),
    "infeasible": ("points without a feasible approach", ""),
    "solver_failed": ("points whose solver failed", ""),
    "survivable_fraction": ("survivable fraction of the grid", "-"),
    "solves_per_s": ("solves per second", "1/s"),
    "workers": ("workers", ""),
    "horizon_s": ("horizon", "s"),
    "objective": ("objective", ""),
}


_CURVES = (
    "altitude over distance with the reference glide path and the microburst shaded; "
    "airspeed, angle of attack, pitch angle, elevator, throttle, acceleration and the "
    "wind met over time"
)

#: What each figure a run writes shows, by file name.
CAPTIONS: dict[str, str] = {
    "solution.png": "The optimal approach (with --compare also the still-air optimum and "
    f"the paper's fixed trim controls): {_CURVES}.",
    "approach.png": "The trimmed approach flown with fixed controls through the wind and in "
    f"still air: {_CURVES}.",
    "front.png": "The designs evaluated in the objective plane, acc_max against J (log "
    "axis), the non-dominated front marked.",
    "parallel.png": "Parallel coordinates of the non-dominated designs: each line is one "
    "design, its variables scaled to the design box, coloured by its objectives.",
    "hypervolume.png": "The hypervolume of the non-dominated set after each evaluation "
    "(higher is better; 1 would fill the reference box).",
    "sensitivity.png": "Sensitivity of the objectives J and acc_max to each design "
    "variable over the evaluated designs.",
    "trajectories.png": "The knee design of each front (the best compromise of J and "
    "acc_max) flown: altitude over distance with the reference line, angle of attack, "
    "elevator, throttle and acceleration over time.",
    "fronts.png": "Each method's non-dominated set of its median seed (markers, its "
    "evaluations faint) over the exact front (black line), acc_max against J (log axis).",
    "hv_evaluations.png": "Hypervolume against evaluations: per method the median over its "
    "seeds (line) and the interquartile range (band).",
    "hv_wall_time.png": "Hypervolume against wall time: per method the median over its seeds "
    "(line) and the interquartile range (band).",
    "atlas.png": "Contour maps of the optimal J, acc_max and the margins over the first two "
    "gridded wind parameters (the others at the slice named in the title); points without "
    "a feasible approach crossed, the survivability boundary as curves (grid: dashed, "
    "boundary NLP: solid red).",
    "crash_probability.png": "Each method's probability of a crash with its 95 % bootstrap "
    "interval (error bars) and Wilson interval (thin caps), and of a stabilized arrival.",
}


def figure(folder: Path, name: str) -> str:
    """The figure ``folder/name`` with its caption (empty when the run did not draw it)."""
    path = folder / name
    if not path.exists():
        return ""
    return html_figure(path, CAPTIONS.get(name, name))


def quantity_rows(
    summary: Mapping[str, Any],
    keys: Sequence[str],
    prefix: str = "",
    names: Mapping[str, tuple[str, str]] | None = None,
) -> list[list[Any]]:
    """``[name, value, unit]`` per key of ``keys`` that ``summary`` holds (``prefix``
    before each name; ``names`` before :data:`QUANTITIES`)."""
    rows = []
    for k in keys:
        if k in summary:
            name, unit = {**QUANTITIES, **(names or {})}.get(k, (k.replace("_", " "), ""))
            rows.append([prefix + name, summary[k], unit or DASH])
    return rows


def results_table(rows: list[list[Any]]) -> str:
    """The ``[name, value, unit]`` rows as a table."""
    return html_table(rows, ["quantity", "value", "unit"], css="results")


def scenario_of(doc: Mapping[str, Any] | None, source: str | None) -> Scenario | None:
    """The scenario of a run's saved TOML document (``None`` when it does not load)."""
    try:
        return scenario_from_dict(dict(doc or {}), source=source)
    except (ValueError, OSError, KeyError, TypeError):
        return None


def scenario_from_file(path: Path) -> Scenario | None:
    """The scenario of a run folder's ``scenario.toml`` (empty: the built-in one)."""
    try:
        return load_scenario(str(path)) if path.read_text().strip() else load_scenario()
    except (ValueError, OSError, KeyError, TypeError):
        return None


def _wind_strength(wind: Any) -> str:
    """The wind model's first parameter (its strength: KW, u_max, k) with its unit."""
    if not dataclasses.is_dataclass(wind):
        return DASH
    fields = dataclasses.fields(wind)
    if not fields:
        return "0 (still air)"
    f = fields[0]
    unit = f.metadata.get("unit", "")
    unit = "" if unit in ("", "-") else f" {unit}"
    doc = f.metadata.get("doc", "")
    return f"{f.name} = {getattr(wind, f.name):g}{unit}" + (f" ({doc})" if doc else "")


def scenario_block(
    sc: Scenario | None,
    objective: str,
    extra: Sequence[tuple[str, Any, str]] = (),
    name: str | None = None,
) -> str:
    """The scenario table: aircraft, approach airspeed, glide slope, initial altitude,
    wind model and its strength, the objective and the horizon (with units), then
    ``extra`` rows ``(setting, value, unit)``; ``name`` when the scenario did not load."""
    rows: list[list[Any]] = []
    if sc is None:
        rows.append(["scenario", name or DASH, DASH])
        rows.append(["objective", objective, DASH])
    else:
        ap = sc.approach
        wind = sc.wind()
        try:
            aircraft = sc.base_aircraft().name
        except (ValueError, OSError):
            aircraft = sc.aircraft_model
        rows += [
            ["scenario", sc.name, DASH],
            ["scenario file", sc.source or "built-in", DASH],
            ["aircraft", f"{aircraft} ({sc.aero.model} aerodynamics)", DASH],
            ["approach airspeed", float(ap.airspeed), "m/s"],
            ["glide slope", float(math.degrees(ap.glide_slope)), "deg"],
            ["initial altitude h0", float(ap.h0), "m"],
            ["initial distance x0", float(ap.x0), "m"],
            ["wind model", wind.describe() if hasattr(wind, "describe") else str(wind), DASH],
            ["wind strength", _wind_strength(wind), DASH],
            ["objective", objective, DASH],
            ["horizon", float(ap.duration), "s"],
            ["time step", float(ap.dt), "s"],
        ]
    rows += [[k, v, u or DASH] for k, v, u in extra]
    return "<h2>Scenario</h2>" + html_table(rows, ["setting", "value", "unit"], css="scenario")


def j_description(sc: Scenario | None) -> str:
    """What J is, with the scenario's weights."""
    if sc is None:
        return f"J [{J_UNIT}]"
    o = sc.objective
    return (
        f"J [{J_UNIT}]: glide-path deviation on the {math.degrees(o.reference_angle):g} deg "
        f"ruler (weight {o.w_distance:g}) plus elevator effort (weight {o.w_elevator:g}) "
        f"and terminal terms (weight {o.w_terminal:g})"
    )


def provenance_block(recorded: Mapping[str, Any] | None, where: str = "") -> str:
    """The provenance table: the one the run recorded (``where``: which file), else this
    process's, labelled *report made with*."""
    if isinstance(recorded, Mapping) and recorded:
        p, note = dict(recorded), f"Recorded by the run{f' ({where})' if where else ''}."
    else:
        p = provenance()
        note = "The run recorded no provenance: report made with the following."
    pk = p.get("packages") or {}
    m = p.get("machine") or {}
    rows: list[list[Any]] = [
        ["landing-opt version", p.get("version")],
        ["git commit", p.get("commit")],
        ["date (UTC)", p.get("date")],
        ["Python", p.get("python")],
        *([name, pk.get(name)] for name in ("casadi", "numpy", "scipy", "pymoo")),
        *([name, pk.get(name)] for name in ("matplotlib", "jsbsim")),
        ["platform", m.get("platform")],
        ["processor", m.get("processor")],
        ["cores", m.get("cores")],
    ]
    return f"<h2>Provenance</h2><p>{html.escape(note)}</p>" + html_table(
        rows, ["item", "value"], css="provenance"
    )
