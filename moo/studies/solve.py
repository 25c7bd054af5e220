"""``landing-opt solve``: build the scenario's landing OCP, solve it, verify it, write a run
folder (config used, solution CSV, summary JSON, plots), optionally compared with the same
OCP in still air and with the paper's fixed-control trajectory from the same initial state.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ocp.landing.fixed_control import PaperDesign, fixed_control_run
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.refine import solve_with_refinement
from ocp.landing.solution import make_solution, resimulate
from ocp.model.simulate import Simulator
from ocp.plots.trajectories import plot_trajectories
from ocp.scenario import Scenario

__all__ = ["run_solve_study"]

def run_solve_study(
    scenario: Scenario, out_dir: str | Path, compare: bool = False, plots: bool = True
) -> dict[str, Any]:
    """Solve the scenario's landing OCP and write the run folder; returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    setup = build_landing_ocp(scenario)
    cfg, ocp = setup.config, setup.ocp
    dyn, wind, trim = setup.flight.dyn, setup.flight.wind, setup.flight.trim
    params = setup.params()
    refined = solve_with_refinement(
        ocp, params, cfg.resim_tol_h, cfg.resim_tol_V, max_rounds=cfg.max_refinements
    )
    sol, ocp = refined.solution, refined.ocp
    tr = ocp.transcription
    sim = Simulator(dyn)
    rs = resimulate(ocp, sol, sim)
    (out / "scenario.toml").write_bytes(
        Path(scenario.source).read_bytes() if scenario.source else b""
    )
    sol.trajectory.to_csv(out / "solution.csv")
    rs.trajectory.to_csv(out / "resimulated.csv")
    ap = scenario.approach
    design = PaperDesign(trim.alpha, trim.mach, trim.theta, trim.delta_e)
    fixed = fixed_control_run(
        dyn, sim, design, trim.throttle, ap.h0, ap.time_grid, scenario.objective, x0=ap.x0
    )
    summary: dict[str, Any] = {
        "status": sol.status,
        "J": sol.J,
        "acc_max": sol.acc_max,
        "iterations": sol.iterations,
        "solve_s": sol.solve_s,
        "resim_max_dh_m": rs.max_dh_m,
        "resim_max_dV_mps": rs.max_dV_mps,
        "J_fixed_control": fixed.objectives.J,
        "acc_max_fixed_control": fixed.objectives.acc_max,
        "build_s": ocp.nlp.build_s,
        "transcription": tr.describe(),
        "n_variables": ocp.nlp.n_z,
        "mode": cfg.mode,
        "mesh_rounds": [
            {
                "N": r.n_intervals,
                "status": r.status,
                "max_dh_m": r.max_dh_m,
                "max_dV_mps": r.max_dV_mps,
            }
            for r in refined.rounds
        ],
        "resim_within_tolerance": refined.converged,
        "violations": sol.summary()["violations"],
    }
    trajs = [sol.trajectory]
    if compare:
        calm_p = setup.params(wind_scale=0.0)
        calm = make_solution(ocp, ocp.solve(calm_p))
        calm.trajectory.to_csv(out / "solution_still_air.csv")
        summary["still_air"] = {"status": calm.status, "J": calm.J, "acc_max": calm.acc_max}
        trajs.append(_relabel(calm.trajectory, "optimal, still air"))
        trajs.append(_relabel(fixed.trajectory, "fixed control (paper)"))
    if plots:
        plot_trajectories(
            trajs,
            out / "solution.png",
            glide_path=(ap.x0, ap.h0, ap.glide_slope),
            wind_region=wind.region(),
            title=f"{scenario.name}: optimal approach ({tr.describe()})",
        )
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


def _relabel(traj, label: str):
    from dataclasses import replace

    return replace(traj, label=label)
