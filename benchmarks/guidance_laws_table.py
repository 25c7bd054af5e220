"""The classic laws and the tracked optimum through the default microburst: the measured
figures of ``docs/guides/guidance.md`` ("The classic laws").

Each classic law (:data:`ocp.guidance.laws.CLASSIC_LAWS`) is flown once in JSBSim
(:func:`ocp.guidance.flight.fly_law`) from the trimmed approach of the built-in scenario
through its microburst scaled by each of :data:`SCALES`; crashes are scored by the 737's
wheels (:mod:`ocp.jsbsim.contacts`).  Then the scenario's optimum (what
``landing-opt solve`` solves) is tracked through its own microburst
(:func:`ocp.guidance.flight.fly_plan`, the ``open-loop-optimal`` method), and its J over
the optimizer's horizon is set beside the optimum's.  Run from the repository root::

    python benchmarks/guidance_laws_table.py [--json-out FILE]

The tables (:func:`laws_table`, :func:`optimum_lines`) are printed at the end and
rendered into the page from the result file by ``render_results.py``.  Heights m,
speeds m/s, times s.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/guidance_laws_table.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: Strengths of the scenario's microburst the laws are flown through.
SCALES = (0.0, 0.5, 1.0, 1.5)


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


# ------------------------------------------------------------------ measuring
def measure() -> dict[str, Any]:
    """Every figure of the section (see the module docstring)."""
    from ocp.guidance.flight import approach_start, fly_law, fly_plan, horizon_objectives
    from ocp.guidance.laws import CLASSIC_LAWS
    from ocp.landing.recipe import build_landing_ocp
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario

    sc = load_scenario()
    st = approach_start(sc.approach, LongitudinalDynamics(sc.aircraft()))
    wind = sc.wind()
    flights = []
    for s in SCALES:
        for law in CLASSIC_LAWS:
            print(f"{law}, wind scale {s:g}", flush=True)
            f = fly_law(law, st, wind, wind_scale=s)
            o = f.outcome
            flights.append(
                {
                    "wind_scale": s,
                    "law": law,
                    "crashed": o.crashed,
                    "crash_reason": o.crash_reason,
                    "stabilized": o.stabilized,
                    "threshold": {k: _finite(v) for k, v in o.threshold.items()},
                    "h_contact_min_m": _finite(o.h_contact_min_m),
                    "h_cg_min_m": _finite(o.h_cg_min_m),
                    "detection_s": f.law.triggered_at_s,
                }
            )
    print("the optimum, solved and tracked", flush=True)
    sol = build_landing_ocp(sc).solve()
    tracked = fly_plan(sol.trajectory, st, wind)
    horizon = float(sol.trajectory.t[-1] - sol.trajectory.t[0])
    J_flown = horizon_objectives(
        tracked.trajectory, sc.objective, horizon, st.reference.delta_e0_rad
    )
    return {
        "flights": flights,
        "optimum": {
            "status": sol.status,
            "J_planned": sol.J,
            "J_flown": J_flown.J,
            "horizon_s": horizon,
            "crashed": tracked.outcome.crashed,
            "stabilized": tracked.outcome.stabilized,
        },
    }


# ------------------------------------------------------------------ the tables
def _num(v: float | None) -> str:
    return "nan" if v is None else f"{v:.1f}"


def laws_table(result: Mapping[str, Any]) -> list[str]:
    """One row per flight: crash (stall or ground), stabilized arrival, height and
    airspeed at the threshold, lowest wheel and CG, time of the windshear detection; then
    each crash's reason (where and when)."""
    lines = [
        "| wind scale | law | crashed | stabilized | h at threshold m | V at threshold m/s "
        "| lowest wheel m | lowest CG m | detection s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for f in result["flights"]:
        crash = "no"
        if f["crashed"]:
            crash = "yes: stall" if "stall" in f["crash_reason"] else "yes: ground"
        th, trig = f["threshold"], f["detection_s"]
        lines.append(
            f"| {f['wind_scale']:g} | {f['law']} | {crash} | {'yes' if f['stabilized'] else 'no'} "
            f"| {_num(th['h_m'])} | {_num(th['V_mps'])} "
            f"| {_num(f['h_contact_min_m'])} | {_num(f['h_cg_min_m'])} "
            f"| {'-' if trig is None else f'{trig:.1f}'} |"
        )
    crashes = [f for f in result["flights"] if f["crashed"]]
    if crashes:
        lines += ["", "Crashes:", ""]
        lines += [
            f"* {f['law']}, wind scale {f['wind_scale']:g}: {f['crash_reason']}." for f in crashes
        ]
    return lines


def optimum_lines(result: Mapping[str, Any]) -> list[str]:
    """The optimum tracked through its own microburst: J flown against J planned."""
    o = result["optimum"]
    if o["crashed"]:
        outcome = "crashed"
    else:
        outcome = "stabilized" if o["stabilized"] else "not stabilized"
    return [
        f"The optimum ({o['status']}) tracked in JSBSim through its own microburst: J "
        f"{o['J_flown']:.2f} over its {o['horizon_s']:g} s horizon against the optimum's "
        f"{o['J_planned']:.2f}; {outcome} at the threshold."
    ]


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    prov = provenance(PACKAGES)
    result = measure()
    for lines in (laws_table(result), optimum_lines(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "guidance_laws_table", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
