"""``landing-opt solve``: build the scenario's landing OCP, solve it, verify it, write a run
folder (config used, solution CSV, the solution as a warm start, summary JSON, plots),
optionally compared with the same OCP in still air and with the paper's fixed-control
trajectory from the same initial state, optionally warm-started from another run folder.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from moo.runtime import write_run_file
from moo.studies.phases import Phases
from ocp.landing.recipe import build_landing_ocp, flight_setup
from ocp.landing.refine import solve_with_refinement
from ocp.landing.saved import warm_on_saved_mesh
from ocp.landing.solution import make_solution, save_solution
from ocp.landing.warm_start import WarmReport
from ocp.model.simulate import Simulator
from ocp.model.trajectory import Trajectory
from ocp.plots.trajectories import plot_trajectories
from ocp.population.fixed_control import PaperDesign, fixed_control_run
from ocp.scenario import Scenario

__all__ = ["MeshRoundSummary", "StillAirSummary", "SolveSummary", "run_solve_study"]

#: IPOPT statuses counted as solved.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class MeshRoundSummary:
    """One round of the mesh refinement: the mesh and its re-simulation error."""

    n_intervals: int
    status: str
    max_dh_m: float
    max_dV_mps: float

    def to_json(self) -> dict[str, Any]:
        """``{"N", "status", "max_dh_m", "max_dV_mps"}`` (an entry of ``mesh_rounds``)."""
        return {
            "N": self.n_intervals,
            "status": self.status,
            "max_dh_m": self.max_dh_m,
            "max_dV_mps": self.max_dV_mps,
        }


@dataclass(frozen=True)
class StillAirSummary:
    """The same OCP solved in still air (``--compare``)."""

    status: str
    J: float
    acc_max: float

    def to_json(self) -> dict[str, Any]:
        """``{"status", "J", "acc_max"}``."""
        return {"status": self.status, "J": self.J, "acc_max": self.acc_max}


@dataclass(frozen=True)
class SolveSummary:
    """Outcome of :func:`run_solve_study` (``summary.json`` of the run folder).

    Attributes
    ----------
    status, iterations, solve_s
        IPOPT status, iterations and solver wall time (s) of the final mesh.
    J, acc_max
        Objectives of the optimum: J (-) and the largest acceleration, m/s^2.
    resim_max_dh_m, resim_max_dV_mps
        Largest altitude (m) and airspeed (m/s) error of the optimal controls re-simulated.
    J_fixed_control, acc_max_fixed_control
        The same objectives of the paper's fixed trim controls from the same state.
    build_s, transcription, n_variables, mode
        NLP build time (s), transcription, decision variables and objective mode.
    mesh_rounds, resim_within_tolerance
        The mesh refinement rounds and whether the last one met the tolerances.
    violations
        The largest constraint violations (``LandingSolution.summary()["violations"]``).
    still_air
        The still-air solve, with ``compare`` only.
    warm
        How the warm start from another run went (``warm`` given), else ``None``.
    """

    status: str
    J: float
    acc_max: float
    iterations: int
    solve_s: float
    resim_max_dh_m: float
    resim_max_dV_mps: float
    J_fixed_control: float
    acc_max_fixed_control: float
    build_s: float
    transcription: str
    n_variables: int
    mode: str
    mesh_rounds: tuple[MeshRoundSummary, ...]
    resim_within_tolerance: bool
    violations: tuple[dict[str, Any], ...]
    still_air: StillAirSummary | None = None
    warm: WarmReport | None = None

    @property
    def success(self) -> bool:
        """IPOPT solved (to the requested or the acceptable level)."""
        return self.status in SUCCESS_STATUSES

    def to_json(self) -> dict[str, Any]:
        """The ``summary.json`` object (``still_air`` only with ``compare``; ``warm``,
        ``{"from", "abandoned", "iterations"}``, only with a warm start)."""
        out: dict[str, Any] = {
            "status": self.status,
            "J": self.J,
            "acc_max": self.acc_max,
            "iterations": self.iterations,
            "solve_s": self.solve_s,
            "resim_max_dh_m": self.resim_max_dh_m,
            "resim_max_dV_mps": self.resim_max_dV_mps,
            "J_fixed_control": self.J_fixed_control,
            "acc_max_fixed_control": self.acc_max_fixed_control,
            "build_s": self.build_s,
            "transcription": self.transcription,
            "n_variables": self.n_variables,
            "mode": self.mode,
            "mesh_rounds": [r.to_json() for r in self.mesh_rounds],
            "resim_within_tolerance": self.resim_within_tolerance,
            "violations": [dict(v) for v in self.violations],
        }
        if self.warm is not None:
            out["warm"] = self.warm.to_json()
        if self.still_air is not None:
            out["still_air"] = self.still_air.to_json()
        return out


def run_solve_study(
    scenario: Scenario,
    out_dir: str | Path,
    compare: bool = False,
    plots: bool = True,
    warm: str | Path | None = None,
    progress: bool = False,
) -> SolveSummary:
    """Solve the scenario's landing OCP and write the run folder; returns the summary.

    Writes ``scenario.toml``, ``solution.csv``, ``solution.npz`` (the solution as a warm
    start, :func:`ocp.landing.solution.save_solution`), ``resimulated.csv``,
    ``summary.json``, ``run.json`` (the kind of run and its provenance,
    :func:`moo.runtime.write_run_file`), with ``compare`` ``solution_still_air.csv`` and
    with ``plots`` ``solution.png``.

    ``warm``: a run folder of this command (or its ``solution.npz``) to start from.  The
    OCP is built on that run's mesh (its final, refined one) when only the mesh differs,
    then refined as usual.  A missing or foreign path, another transcription or another
    problem size is a :class:`~ocp.landing.saved.WarmStartError`, raised before the run
    folder is made.

    ``progress``: the phases that last (database build, NLP build, the model's compilation,
    solves, re-simulation, figures) on stderr when it is a terminal
    (:class:`moo.studies.phases.Phases`).
    """
    out = Path(out_dir)
    phases = Phases(progress)
    with phases.phase("aerodynamic database") as bar:
        flight = flight_setup(
            scenario,
            progress=lambda r: bar.set_description_str(
                f"aerodynamic database: sampling, fitting Kriging ({r.n_samples} samples)"
            ),
        )
    with phases.phase("building the NLP"):
        setup = build_landing_ocp(scenario, flight=flight)
    cfg, ocp = setup.config, setup.ocp
    how = "solving (IPOPT)"
    if ocp.nlp.compiling:
        how += ", the model in CasADi's virtual machine while gcc compiles it"
    dyn, wind, trim = setup.flight.dyn, setup.flight.wind, setup.flight.trim
    params = setup.params()
    start = None
    if warm is not None:
        ocp, start = warm_on_saved_mesh(ocp, warm)
    out.mkdir(parents=True, exist_ok=True)
    with phases.phase(how):
        refined = solve_with_refinement(
            ocp,
            params,
            cfg.resim_tol_h,
            cfg.resim_tol_V,
            max_rounds=cfg.max_refinements,
            warm=start,
        )
    sol, ocp, rs = refined.solution, refined.ocp, refined.resimulation
    tr = ocp.transcription
    sim = Simulator(dyn)
    (out / "scenario.toml").write_bytes(
        Path(scenario.source).read_bytes() if scenario.source else b""
    )
    sol.trajectory.to_csv(out / "solution.csv")
    save_solution(out, ocp, sol)
    rs.trajectory.to_csv(out / "resimulated.csv")
    ap = scenario.approach
    design = PaperDesign(trim.alpha, trim.mach, trim.theta, trim.delta_e)
    with phases.phase("flying the fixed control"):
        fixed = fixed_control_run(
            dyn, sim, design, trim.throttle, ap.h0, ap.time_grid, scenario.objective, x0=ap.x0
        )
    summary = SolveSummary(
        status=sol.status,
        J=sol.J,
        acc_max=sol.acc_max,
        iterations=sol.iterations,
        solve_s=sol.solve_s,
        resim_max_dh_m=rs.max_dh_m,
        resim_max_dV_mps=rs.max_dV_mps,
        J_fixed_control=fixed.objectives.J,
        acc_max_fixed_control=fixed.objectives.acc_max,
        build_s=ocp.nlp.build_s,
        transcription=tr.describe(),
        n_variables=ocp.nlp.n_z,
        mode=cfg.mode,
        mesh_rounds=tuple(
            MeshRoundSummary(r.n_intervals, r.status, r.max_dh_m, r.max_dV_mps)
            for r in refined.rounds
        ),
        resim_within_tolerance=refined.converged,
        violations=tuple(sol.summary()["violations"]),
        warm=None if refined.warm is None else refined.warm.report(str(warm)),
    )
    trajs = [sol.trajectory]
    if compare:
        calm_p = setup.params(wind_scale=0.0)
        with phases.phase("solving in still air"):
            calm = make_solution(ocp, ocp.solve(calm_p))
        calm.trajectory.to_csv(out / "solution_still_air.csv")
        still_air = StillAirSummary(status=calm.status, J=calm.J, acc_max=calm.acc_max)
        summary = replace(summary, still_air=still_air)
        trajs.append(_relabel(calm.trajectory, "optimal, still air"))
        trajs.append(_relabel(fixed.trajectory, "fixed control (paper)"))
    if plots:
        with phases.phase("figures"):
            plot_trajectories(
                trajs,
                out / "solution.png",
                glide_path=(ap.x0, ap.h0, ap.glide_slope),
                wind_region=wind.region(),
                title=f"{scenario.name}: optimal approach ({tr.describe()})",
            )
    (out / "summary.json").write_text(json.dumps(summary.to_json(), indent=2, default=float))
    write_run_file(out, "solve")
    if setup.ocp.nlp.compiling:  # for the next run: the compiled model in the cache
        with phases.phase("finishing the model's compilation for later runs"):
            setup.ocp.nlp.finish_compilation()
    return summary


def _relabel(traj: Trajectory, label: str) -> Trajectory:
    """The same trajectory under another legend label."""
    return replace(traj, label=label)
