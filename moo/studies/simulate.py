"""The default study of the flight model: the trimmed approach flown with fixed controls
through the scenario's wind and in still air, written as CSV, plots and a summary.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from moo.runtime import write_run_file
from ocp.landing.recipe import flight_setup
from ocp.model.objectives import glide_deviation
from ocp.model.simulate import Simulator
from ocp.model.trajectory import Trajectory
from ocp.plots.trajectories import plot_trajectories
from ocp.population.fixed_control import PaperDesign, fixed_control_run
from ocp.scenario import ApproachSpec, Scenario

__all__ = [
    "TrimSummary",
    "StillAirFlight",
    "SimulationSummary",
    "SimulationStudy",
    "run_simulation_study",
]


@dataclass(frozen=True)
class TrimSummary:
    """The trim of the approach: alpha and theta (deg), elevator (rad), throttle (-)."""

    alpha_deg: float
    theta_deg: float
    elevator_rad: float
    throttle: float

    def to_json(self) -> dict[str, Any]:
        """``{"alpha_deg", "theta_deg", "elevator_rad", "throttle"}``."""
        return {
            "alpha_deg": self.alpha_deg,
            "theta_deg": self.theta_deg,
            "elevator_rad": self.elevator_rad,
            "throttle": self.throttle,
        }


@dataclass(frozen=True)
class StillAirFlight:
    """The fixed trim controls flown in still air: J (-), acc_max (m/s^2), h(tf) and the
    largest glide-path deviation (m)."""

    J: float
    acc_max: float
    h_final_m: float
    max_glide_dev_m: float
    crashed: bool = False

    def to_json(self) -> dict[str, Any]:
        """``{"J", "acc_max", "h_final_m", "max_glide_dev_m", "crashed"}``."""
        return {
            "J": self.J,
            "acc_max": self.acc_max,
            "h_final_m": self.h_final_m,
            "max_glide_dev_m": self.max_glide_dev_m,
            "crashed": self.crashed,
        }


@dataclass(frozen=True)
class SimulationSummary:
    """``summary.json`` of :func:`run_simulation_study` (the ``simulate --json`` object).

    Attributes
    ----------
    J, acc_max
        Objectives of the fixed trim controls through the wind: J (-), acc_max (m/s^2).
    t_final_s, h_final_m, max_glide_dev_m
        Final time (s), final altitude (m) and largest glide-path deviation (m); a flight
        that hits the ground ends there (``h_final_m = 0``).
    crashed, contact_time_s, contact_x_m
        Whether it hit the ground before the horizon, when (s) and where (m); ``None``
        (JSON ``null``) without a crash.
    trim, still_air
        The trim, and the same controls flown in still air.
    scenario, aircraft, wind
        Names of the scenario and the aircraft, one-line description of the wind.
    """

    J: float
    acc_max: float
    t_final_s: float
    h_final_m: float
    max_glide_dev_m: float
    trim: TrimSummary
    still_air: StillAirFlight
    scenario: str
    aircraft: str
    wind: str
    crashed: bool = False
    contact_time_s: float | None = None
    contact_x_m: float | None = None

    def to_json(self) -> dict[str, Any]:
        """The ``summary.json`` object."""
        return {
            "J": self.J,
            "acc_max": self.acc_max,
            "t_final_s": self.t_final_s,
            "h_final_m": self.h_final_m,
            "max_glide_dev_m": self.max_glide_dev_m,
            "trim": self.trim.to_json(),
            "still_air": self.still_air.to_json(),
            "scenario": self.scenario,
            "aircraft": self.aircraft,
            "wind": self.wind,
            "crashed": self.crashed,
            "contact_time_s": self.contact_time_s,
            "contact_x_m": self.contact_x_m,
        }


@dataclass(frozen=True)
class SimulationStudy:
    """Outcome of :func:`run_simulation_study` (what ``landing-opt simulate`` prints):
    the summary and the files written (name -> path)."""

    summary: SimulationSummary
    files: dict[str, str]


def run_simulation_study(
    scenario: Scenario, out_dir: str | Path, plots: bool = True
) -> SimulationStudy:
    """Trim, then fly the fixed trim controls with and without the scenario's wind.

    Writes ``scenario.toml`` (the scenario file flown; empty for the built-in one),
    ``trajectory_wind.csv``, ``trajectory_calm.csv``, ``approach.png``, ``summary.json``
    and ``run.json`` (the kind of run and its provenance,
    :func:`moo.runtime.write_run_file`) into ``out_dir``.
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
    main, calm = runs["wind"], runs["calm"]
    trim_d = trim.as_dict()
    summary = SimulationSummary(
        J=main.objectives.J,
        acc_max=main.objectives.acc_max,
        t_final_s=float(main.trajectory.t[-1]),
        h_final_m=float(main.trajectory["h"][-1]),
        max_glide_dev_m=_glide_dev(main.trajectory, ap),
        trim=TrimSummary(
            alpha_deg=trim_d["alpha_deg"],
            theta_deg=trim_d["theta_deg"],
            elevator_rad=trim_d["elevator_rad"],
            throttle=trim_d["throttle"],
        ),
        still_air=StillAirFlight(
            J=calm.objectives.J,
            acc_max=calm.objectives.acc_max,
            h_final_m=float(calm.trajectory["h"][-1]),
            max_glide_dev_m=_glide_dev(calm.trajectory, ap),
            crashed=calm.crashed,
        ),
        scenario=scenario.name,
        aircraft=aircraft.name,
        wind=wind.describe() if hasattr(wind, "describe") else str(wind),
        crashed=main.crashed,
        contact_time_s=main.contact_time_s if main.crashed else None,
        contact_x_m=main.contact_x_m if main.crashed else None,
    )
    (out / "summary.json").write_text(json.dumps(summary.to_json(), indent=2, default=str))
    files["summary"] = str(out / "summary.json")
    (out / "scenario.toml").write_bytes(
        Path(scenario.source).read_bytes() if scenario.source else b""
    )
    files["scenario"] = str(out / "scenario.toml")
    files["run"] = str(write_run_file(out, "simulate"))
    return SimulationStudy(summary=summary, files=files)


def _glide_dev(traj: Trajectory, ap: ApproachSpec) -> float:
    """Largest distance (m) from the scenario's glide path through the initial point."""
    d = glide_deviation(traj["x"], traj["h"], ap.x0, ap.h0, ap.glide_slope)
    return float(np.max(np.abs(d)))
