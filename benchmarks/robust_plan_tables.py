"""The default robust plan, solved, re-simulated and flown: the measured figures of the
``robust-plan`` section of ``docs/guides/guidance.md``.

Runs the public functions behind the Monte Carlo's ``robust-plan`` method and writes what
they give as one result file::

    python benchmarks/robust_plan_tables.py [--intervals 60] [--json-out FILE]

* The K microbursts of the default settings (:func:`ocp.guidance.robust.plan_draws`:
  the Monte Carlo's prior, the plan's own seed) and the plan solved for them
  (:func:`ocp.guidance.robust.robust_plan_for_draws`, the flown guess): NLP size, IPOPT's
  iterations and status, the largest violation, build and solve time, J per scenario,
  acc_max, and per scenario the lowest height and the largest angle of attack.
* The shared controls re-flown open loop by CVODES (:class:`ocp.model.simulate.Simulator`)
  in each scenario's wind against that scenario's collocated copy: the largest height
  and airspeed differences over the first :data:`EARLY_S` seconds and over the whole
  horizon, and the elevator's range after :data:`EARLY_S`.
* The plan tracked in JSBSim (:func:`ocp.guidance.flight.fly_plan`, then the glide path)
  through still air and through the scenario's own microburst (wind scale 0 and 1): the
  outcome, and the height, airspeed and sink rate at the threshold.

``--intervals`` changes the mesh (1 s intervals by default).  The tables
(:func:`plan_table`, :func:`flights_table`) are printed at the end and rendered into the
page from the result file by ``render_results.py``.  Lengths m, speeds m/s, angles deg,
times s, accelerations m/s^2.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/robust_plan_tables.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: The early part of the horizon over which the re-flown copies are compared apart, s.
EARLY_S = 30.0
#: Wind scales of the JSBSim flights: label -> scale of the scenario's microburst.
FLIGHTS = {"still air": 0.0, "the default microburst": 1.0}


# ------------------------------------------------------------------ measuring
def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def resimulated(plan: Any, k: int, aircraft: Any, wind: Any) -> dict[str, float]:
    """Scenario ``k``'s collocated copy against the shared controls flown by CVODES in
    its wind: largest |dh| (m) and |dV| (m/s) up to :data:`EARLY_S` and over the horizon."""
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import Simulator

    tr = plan.scenario_trajectories[k]
    sim = Simulator(LongitudinalDynamics(aircraft, wind=wind)).run(
        tr.states[0], tr.t, plan.controls, wind_scale=1.0
    )
    early = tr.t <= EARLY_S
    dh, dV = np.abs(sim["h"] - tr["h"]), np.abs(sim["V"] - tr["V"])
    return {
        "dh_early_m": float(dh[early].max()),
        "dV_early_mps": float(dV[early].max()),
        "dh_max_m": float(dh.max()),
        "dV_max_mps": float(dV.max()),
    }


def flown(plan: Any, start: Any, wind: Any, scale: float) -> dict[str, Any]:
    """The plan tracked in JSBSim through ``wind`` at ``scale``: its outcome."""
    from ocp.guidance.flight import fly_plan

    o = fly_plan(plan.trajectory, start, wind, wind_scale=scale).outcome
    return {
        "wind_scale": scale,
        "crashed": o.crashed,
        "crash_reason": o.crash_reason,
        "crash_t_s": _finite(o.crash_t_s),
        "reached_threshold": o.reached_threshold,
        "stabilized": o.stabilized,
        "threshold": {k: _finite(v) for k, v in o.threshold.items()},
        "h_contact_min_m": _finite(o.h_contact_min_m),
    }


def measure(intervals: int) -> dict[str, Any]:
    """Every figure of the section (see the module docstring)."""
    from ocp.guidance.flight import approach_start
    from ocp.guidance.robust import plan_draws, robust_plan_for_draws
    from ocp.guidance.robust_plan import RobustPlanSettings
    from ocp.landing.config import ocp_config, with_aero_box
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario

    sc = load_scenario()
    ac = sc.aircraft()
    alpha_box = with_aero_box(ocp_config(sc).options, ac).alpha_box
    start = approach_start(sc.approach, LongitudinalDynamics(ac))
    settings = RobustPlanSettings(intervals=intervals)
    draws = plan_draws(sc, settings)
    print(f"robust plan: K = {settings.scenarios}, {intervals} intervals", flush=True)
    plan = robust_plan_for_draws(sc, settings, start=start, aircraft=ac)
    scenarios = []
    for k, d in enumerate(draws):
        tr = plan.scenario_trajectories[k]
        scenarios.append(
            {
                "draw": d.to_dict(),
                "wind": plan.winds[k],
                "J": plan.J_per_scenario[k],
                "h_min_m": float(np.min(tr["h"])),
                "alpha_max_deg": math.degrees(float(np.max(tr["alpha"]))),
                "resimulated": resimulated(plan, k, ac, d.wind()),
            }
        )
    late = plan.trajectory.t > EARLY_S
    de = np.degrees(plan.trajectory["delta_e"][late])
    print("JSBSim flights", flush=True)
    flights = {name: flown(plan, start, sc.wind(), s) for name, s in FLIGHTS.items()}
    return {
        "settings": {
            "scenarios": settings.scenarios,
            "seed": settings.seed,
            "intervals": settings.intervals,
        },
        "plan": plan.summary(),
        "a_max": plan.a_max,
        "alpha_limit_deg": math.degrees(min(ac.limits.alpha_max_rad, alpha_box[1])),
        "early_s": EARLY_S,
        "elevator_late_deg": [float(de.min()), float(de.max())],
        "scenarios": scenarios,
        "flights": flights,
    }


# ------------------------------------------------------------------ the tables
def _draw(d: Mapping[str, Any]) -> str:
    p = d["params"]
    if d["family"] == "microburst":
        return f"KW {p['KW']:.1f} m/s, XL {p['XL'] / 1e3:.1f} km"
    return f"Oseguera-Bowles, dV {d['dV_mps']:.1f} m/s"


def plan_table(result: Mapping[str, Any]) -> list[str]:
    """The solve (size, iterations, times, J, acc_max) and one row per scenario: its
    microburst, J, lowest height, largest alpha and the re-flown copy's differences."""
    p, s = result["plan"], result["settings"]
    early = f"{result['early_s']:g}"
    lines = [
        f"K = {s['scenarios']} microbursts of seed {s['seed']}, {s['intervals']} intervals: "
        f"{p['n_variables']} NLP variables, {p['n_constraints']} constraints; "
        f"{p['iterations']} IPOPT iterations ({p['status']}, largest violation "
        f"{p['max_violation']:.1e}); build {p['build_s']:.1f} s, solve {p['solve_s']:.1f} s. "
        f"J mean {p['J_mean']:.3g}, acc_max over the scenarios {p['acc_max']:.2f} m/s^2; "
        f"after {early} s the elevator spans {result['elevator_late_deg'][0]:.1f} to "
        f"{result['elevator_late_deg'][1]:.1f} deg.",
        "",
        "| scenario | microburst | J | lowest height m | alpha max deg "
        f"(limit {result['alpha_limit_deg']:.2f}) | re-flown max dh m / dV m/s, first {early} s "
        "| re-flown max dh m, whole horizon |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, sc in enumerate(result["scenarios"]):
        r = sc["resimulated"]
        lines.append(
            f"| {k + 1} | {_draw(sc['draw'])} | {sc['J']:.3g} | {sc['h_min_m']:.0f} "
            f"| {sc['alpha_max_deg']:.2f} | {r['dh_early_m']:.2f} / {r['dV_early_mps']:.2f} "
            f"| {r['dh_max_m']:.1f} |"
        )
    return lines


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def flights_table(result: Mapping[str, Any]) -> list[str]:
    """The plan tracked in JSBSim: one row per wind."""
    lines = [
        "| flown through | outcome | h at threshold m | V at threshold m/s | sink m/s |",
        "|---|---|---|---|---|",
    ]
    for name, f in result["flights"].items():
        if f["crashed"]:
            outcome = f"crashed: {f['crash_reason']}"
        else:
            outcome = "stabilized" if f["stabilized"] else "no crash, not stabilized"
        th = f["threshold"]
        lines.append(
            f"| {name} | {outcome} | {_num(th['h_m'], '.1f')} | {_num(th['V_mps'], '.1f')} "
            f"| {_num(th['sink_mps'], '.1f')} |"
        )
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--intervals", type=int, default=60, help="collocation intervals (default 60: 1 s)"
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.intervals < 2:
        ap.error(f"--intervals {args.intervals}: must be >= 2")
    prov = provenance(PACKAGES)
    result = measure(args.intervals)
    for lines in (plan_table(result), flights_table(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "robust_plan_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
