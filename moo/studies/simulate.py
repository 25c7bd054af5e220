"""The default study of the flight model: the trimmed approach flown with fixed controls
through the scenario's wind and in still air, written as CSV, plots and a summary.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ocp.landing.fixed_control import PaperDesign, fixed_control_run
from ocp.landing.recipe import flight_setup
from ocp.model.objectives import glide_deviation
from ocp.model.simulate import Simulator
from ocp.plots.trajectories import plot_trajectories
from ocp.scenario import Scenario

__all__ = ["SimulationStudy", "run_simulation_study"]


@dataclass(frozen=True)
class SimulationStudy:
    """Summary of :func:`run_simulation_study` (what ``landing-opt simulate`` prints)."""

    summary: dict[str, Any]
    files: dict[str, str]


def run_simulation_study(
    scenario: Scenario, out_dir: str | Path, plots: bool = True
) -> SimulationStudy:
    """Trim, then fly the fixed trim controls with and without the scenario's wind.

    Writes ``trajectory_wind.csv``, ``trajectory_calm.csv``, ``approach.png`` and
    ``summary.json`` into ``out_dir``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    flight = flight_setup(scenario)
    aircraft, wind, dyn, trim = flight.aircraft, flight.wind, flight.dyn, flight.trim
    sim = Simulator(dyn)
    design = PaperDesign(trim.alpha, trim.mach, trim.theta, trim.delta_e)
    ap = scenario.approach
    t = ap.time_grid
    runs = {}
    for key, scale, label in (("wind", 1.0, "fixed control, wind"), ("calm", 0.0, "still air")):
        runs[key] = fixed_control_run(
            dyn,
            sim,
            design,
            trim.throttle,
            ap.h0,
            t,
            scenario.objective,
            x0=ap.x0,
            wind_scale=scale,
            label=label,
        )
    files = {}
    for key, res in runs.items():
        files[f"trajectory_{key}"] = str(res.trajectory.to_csv(out / f"trajectory_{key}.csv"))
    if plots:
        files["plot"] = str(
            plot_trajectories(
                [runs["wind"].trajectory, runs["calm"].trajectory],
                out / "approach.png",
                glide_path=(ap.x0, ap.h0, ap.glide_slope),
                wind_region=wind.region(),
                title=f"{scenario.name}: {aircraft.name}, fixed trim controls",
            )
        )
    main = runs["wind"]
    summary = {
        "J": main.objectives.J,
        "acc_max": main.objectives.acc_max,
        "t_final_s": float(main.trajectory.t[-1]),
        "h_final_m": float(main.trajectory["h"][-1]),
        "max_glide_dev_m": _glide_dev(main.trajectory, ap),
        "trim": {
            k: v
            for k, v in trim.as_dict().items()
            if k in ("alpha_deg", "theta_deg", "elevator_rad", "throttle")
        },
        "still_air": {
            "J": runs["calm"].objectives.J,
            "acc_max": runs["calm"].objectives.acc_max,
            "h_final_m": float(runs["calm"].trajectory["h"][-1]),
            "max_glide_dev_m": _glide_dev(runs["calm"].trajectory, ap),
        },
        "scenario": scenario.name,
        "aircraft": aircraft.name,
        "wind": wind.describe() if hasattr(wind, "describe") else str(wind),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    files["summary"] = str(out / "summary.json")
    return SimulationStudy(summary=summary, files=files)


def _glide_dev(traj, ap) -> float:
    """Largest distance (m) from the scenario's glide path through the initial point."""
    d = glide_deviation(traj["x"], traj["h"], ap.x0, ap.h0, ap.glide_slope)
    return float(np.max(np.abs(d)))
