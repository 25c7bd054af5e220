"""Validation of a ``landing-opt solve`` run folder: replay, deviation table, overlay plots.

Run-folder convention (``docs/results/validation.md``): ``RUN/scenario.toml`` is the scenario
used, ``RUN/solution.csv`` the chosen solution (a Trajectory CSV); optional
``RUN/pareto/*.csv`` are further solutions (e.g. Pareto points) of the same scenario,
replayed with ``all_points=True``.  Results go to ``RUN/validation/`` by default:
``deviations.csv`` (one row per solution and mode), ``jsbsim_<name>[_closed_loop].csv``
(the JSBSim trajectories) and ``overlay_<name>.png``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ocp.model.trajectory import Trajectory
from ocp.plots.trajectories import new_figure, save_figure
from ocp.scenario import Scenario, load_scenario
from ocp.validate.closed_loop import TrackingController, TrackingGains
from ocp.validate.compare import (
    BREAKDOWN_ROWS,
    Deviation,
    breakdown,
    compare_objectives,
    deviation,
)
from ocp.validate.replay import ReplayOptions, check_jsbsim_aircraft, replay

__all__ = [
    "JSON_KEYS",
    "ValidationFigures",
    "FlownPlan",
    "SolutionValidation",
    "DeviationRow",
    "ValidationRun",
    "validate_run",
    "validate_solution",
    "plot_overlay",
]

#: Keys of the ``--json`` object (per solution and mode).
JSON_KEYS = (
    "max_dh_m",
    "max_dV_mps",
    "max_dtheta_deg",
    "J_opt",
    "J_jsbsim",
    "acc_max_opt",
    "acc_max_jsbsim",
)


@dataclass(frozen=True)
class ValidationFigures:
    """The ``--json`` figures of one solution flown one way (:data:`JSON_KEYS`).

    Largest altitude (m), airspeed (m/s) and pitch (deg) deviation of JSBSim from the
    plan, and J (-) and acc_max (m/s^2) of the plan (``_opt``) and of the flight.
    """

    max_dh_m: float
    max_dV_mps: float
    max_dtheta_deg: float
    J_opt: float
    J_jsbsim: float
    acc_max_opt: float
    acc_max_jsbsim: float

    def to_json(self) -> dict[str, Any]:
        """``{JSON_KEYS...}`` in that order."""
        return {
            "max_dh_m": self.max_dh_m,
            "max_dV_mps": self.max_dV_mps,
            "max_dtheta_deg": self.max_dtheta_deg,
            "J_opt": self.J_opt,
            "J_jsbsim": self.J_jsbsim,
            "acc_max_opt": self.acc_max_opt,
            "acc_max_jsbsim": self.acc_max_jsbsim,
        }


@dataclass(frozen=True)
class FlownPlan:
    """One solution flown in JSBSim one way: its figures, deviation and trajectory."""

    figures: ValidationFigures
    deviation: Deviation
    trajectory: Trajectory


@dataclass(frozen=True)
class SolutionValidation:
    """Outcome of :func:`validate_solution`: open loop, and closed loop when asked."""

    open_loop: FlownPlan
    closed_loop: FlownPlan | None = None

    def modes(self) -> list[tuple[str, FlownPlan]]:
        """``[("open_loop", ...), ("closed_loop", ...)]`` (the flights made)."""
        out = [("open_loop", self.open_loop)]
        if self.closed_loop is not None:
            out.append(("closed_loop", self.closed_loop))
        return out


@dataclass(frozen=True)
class DeviationRow:
    """One row of ``deviations.csv``: one solution flown one way."""

    solution: str
    mode: str
    engine_command: str
    figures: ValidationFigures
    deviation: Deviation

    def to_json(self) -> dict[str, Any]:
        """The row: names, :data:`JSON_KEYS`, ``max_dalpha_deg`` (deg), ``t_max_dh_s`` (s),
        ``final_dh_m`` (m)."""
        d = self.deviation
        return {
            "solution": self.solution,
            "mode": self.mode,
            "engine_command": self.engine_command,
            **self.figures.to_json(),
            "max_dalpha_deg": d.max_dalpha_deg,
            "t_max_dh_s": d.t_max_dh_s,
            "final_dh_m": d.final_dh_m,
        }


@dataclass(frozen=True)
class ValidationRun:
    """Outcome of :func:`validate_run`.

    Attributes
    ----------
    chosen, chosen_closed_loop
        Figures of ``solution.csv`` open loop, and closed loop when asked.
    rows
        One per solution and mode (``deviations.csv``).
    files
        Paths written.
    breakdown
        Row of :data:`~ocp.validate.compare.BREAKDOWN_ROWS` -> deviation, when asked.
    """

    chosen: ValidationFigures
    chosen_closed_loop: ValidationFigures | None
    rows: tuple[DeviationRow, ...]
    files: tuple[str, ...]
    breakdown: dict[str, Deviation] | None = None

    def to_json(self) -> dict[str, Any]:
        """``breakdown`` (when asked: ``{row: Deviation.as_dict()}``), ``chosen`` (the
        figures, with ``closed_loop`` when asked), ``rows`` and ``files``."""
        out: dict[str, Any] = {}
        if self.breakdown is not None:
            out["breakdown"] = {k: v.as_dict() for k, v in self.breakdown.items()}
        chosen = self.chosen.to_json()
        if self.chosen_closed_loop is not None:
            chosen["closed_loop"] = self.chosen_closed_loop.to_json()
        out.update(
            {"chosen": chosen, "rows": [r.to_json() for r in self.rows], "files": list(self.files)}
        )
        return out


def validate_solution(
    plan: Trajectory,
    scenario: Scenario,
    closed_loop: bool = False,
    options: ReplayOptions | None = None,
    gains: TrackingGains | None = None,
) -> SolutionValidation:
    """Replay one solution open loop (and closed loop); deviations and objectives."""
    check_jsbsim_aircraft(scenario.aircraft_model)
    wind = scenario.wind()
    opts = options or ReplayOptions()
    flown: dict[str, FlownPlan] = {}
    modes = [("open_loop", None)]
    if closed_loop:
        modes.append(("closed_loop", TrackingController(plan, gains)))
    for mode, law in modes:
        label = "JSBSim, open loop" if law is None else "JSBSim, closed loop"
        tr = replay(plan, wind, opts, law=law, label=label).trajectory
        dev = deviation(plan, tr)
        fig = ValidationFigures(
            max_dh_m=dev.max_dh_m,
            max_dV_mps=dev.max_dV_mps,
            max_dtheta_deg=dev.max_dtheta_deg,
            **compare_objectives(plan, tr, scenario.objective),
        )
        flown[mode] = FlownPlan(figures=fig, deviation=dev, trajectory=tr)
    return SolutionValidation(flown["open_loop"], flown.get("closed_loop"))


def plot_overlay(plan: Trajectory, flown: list[Trajectory], path: Path, title: str = "") -> Path:
    """Optimizer vs JSBSim: altitude, airspeed, alpha, theta, elevator, throttle, acc."""
    fig = new_figure(12.0, 10.0)
    axes = fig.subplots(4, 2)
    panels = [
        ("h", 1.0, "altitude h [m]"),
        ("V", 1.0, "airspeed V [m/s]"),
        ("alpha", np.degrees(1.0), "alpha [deg]"),
        ("theta", np.degrees(1.0), "theta [deg]"),
        ("delta_e", np.degrees(1.0), "elevator [deg]"),
        ("throttle", 1.0, "throttle (solid), N2norm (dotted) [-]"),
        ("acc", 1.0, "|acceleration| [m/s^2]"),
    ]
    trajs = [plan, *flown]
    for ax, (name, k, ylabel) in zip(axes.flat, panels, strict=False):
        for i, tr in enumerate(trajs):
            ax.plot(tr.t, tr[name] * k, color=f"C{i}", label=tr.label or f"#{i}")
            if name == "throttle":
                ax.plot(tr.t, tr["power"], color=f"C{i}", ls=":", lw=1)
        ax.set_ylabel(ylabel)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    ax = axes[3, 1]
    for i, tr in enumerate(flown, start=1):
        dh = np.interp(plan.t, tr.t, tr["h"]) - plan["h"]
        dV = np.interp(plan.t, tr.t, tr["V"]) - plan["V"]
        ax.plot(plan.t, dh, color=f"C{i}", label=f"dh [m] {tr.label}")
        ax.plot(plan.t, dV, color=f"C{i}", ls="--", label="dV [m/s]")
    ax.set_ylabel("deviation from the plan")
    ax.set_xlabel("t [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def _solutions(run: Path, all_points: bool) -> list[tuple[str, Path]]:
    main = run / "solution.csv"
    if not main.is_file():
        raise ValueError(f"run folder {run}: no solution.csv (write one with landing-opt solve)")
    sols = [("solution", main)]
    if all_points:
        pareto = run / "pareto"
        if pareto.is_dir():
            sols += [(f"pareto_{p.stem}", p) for p in sorted(pareto.glob("*.csv"))]
    return sols


def _read_plan(path: Path) -> Trajectory:
    """A solution CSV of a run folder (``ValueError`` naming the file when unreadable)."""
    try:
        plan = Trajectory.from_csv(path, label="optimizer")
    except (OSError, UnicodeDecodeError, csv.Error, IndexError) as exc:
        raise ValueError(f"{path}: not a trajectory CSV ({exc})") from None
    except ValueError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
    if plan.t.size < 2 or not np.all(np.isfinite(plan.t)):
        raise ValueError(f"{path}: not a trajectory CSV (need at least two finite times)")
    return plan


def validate_run(
    run_dir: str | Path,
    all_points: bool = False,
    closed_loop: bool = False,
    out_dir: str | Path | None = None,
    with_breakdown: bool = False,
    plots: bool = True,
    options: ReplayOptions | None = None,
) -> ValidationRun:
    """Validate a run folder; writes the deviation table, trajectories and plots.

    The run folder, its scenario and every solution CSV are read and checked before
    anything is flown or written (a bad one: ``ValueError``, one line).
    """
    run = Path(run_dir)
    if not run.is_dir():
        what = "a file, not a folder" if run.exists() else "no such folder"
        raise ValueError(f"run folder {run}: {what}")
    scen_path = run / "scenario.toml"
    if not scen_path.is_file():
        raise ValueError(f"run folder {run}: no scenario.toml")
    solutions = _solutions(run, all_points)
    scenario = load_scenario(scen_path)
    check_jsbsim_aircraft(scenario.aircraft_model)
    plans = [(name, _read_plan(path)) for name, path in solutions]
    out = Path(out_dir) if out_dir is not None else run / "validation"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out {out}: cannot create the folder ({exc.strerror or exc})") from None
    eng = (options or ReplayOptions()).engine_command
    rows: list[DeviationRow] = []
    files: list[str] = []
    chosen: SolutionValidation | None = None
    parts: dict[str, Deviation] | None = None
    for name, plan in plans:
        res = validate_solution(plan, scenario, closed_loop, options)
        for mode, r in res.modes():
            rows.append(DeviationRow(name, mode, eng, r.figures, r.deviation))
            suffix = "" if mode == "open_loop" else "_closed_loop"
            files.append(str(r.trajectory.to_csv(out / f"jsbsim_{name}{suffix}.csv")))
        if plots:
            files.append(
                str(
                    plot_overlay(
                        plan,
                        [r.trajectory for _, r in res.modes()],
                        out / f"overlay_{name}.png",
                        title=f"{scenario.name}: {name}, optimizer vs JSBSim 737",
                    )
                )
            )
        if name == "solution":
            chosen = res
            if with_breakdown:
                parts = breakdown(
                    plan,
                    scenario.wind(),
                    scenario.aircraft(),
                    scenario.base_aircraft(),
                    options,
                    jsbsim=res.open_loop.trajectory,
                )
    assert chosen is not None  # _solutions() puts solution.csv first
    table = out / "deviations.csv"
    with table.open("w", newline="") as fh:
        lines = [r.to_json() for r in rows]
        w = csv.DictWriter(fh, fieldnames=list(lines[0]))
        w.writeheader()
        for line in lines:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in line.items()})
    files.append(str(table))
    if parts is not None:
        bfile = out / "breakdown.csv"
        with bfile.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["row", "description", "max_dh_m", "max_dV_mps", "max_dtheta_deg"])
            desc = dict(BREAKDOWN_ROWS)
            for k, v in parts.items():
                w.writerow(
                    [
                        k,
                        desc[k],
                        f"{v.max_dh_m:.4g}",
                        f"{v.max_dV_mps:.4g}",
                        f"{v.max_dtheta_deg:.4g}",
                    ]
                )
        files.append(str(bfile))
    return ValidationRun(
        chosen=chosen.open_loop.figures,
        chosen_closed_loop=None if chosen.closed_loop is None else chosen.closed_loop.figures,
        rows=tuple(rows),
        files=tuple(files),
        breakdown=parts,
    )
