"""The classic laws through the default microburst at four strengths, as the markdown
table of ``docs/guides/guidance.md`` ("The classic laws").

Each row is one JSBSim flight (:func:`ocp.guidance.flight.fly_law`) from the trimmed
approach of the built-in scenario; crashes are scored by the 737's wheels
(:mod:`ocp.jsbsim.contacts`).  Run from the repository root::

    python benchmarks/guidance_laws_table.py > /tmp/laws.md
"""

from __future__ import annotations

import math

from ocp.guidance.flight import approach_start, fly_law
from ocp.guidance.laws import CLASSIC_LAWS
from ocp.model.dynamics import LongitudinalDynamics
from ocp.scenario import load_scenario

SCALES = (0.0, 0.5, 1.0, 1.5)


def _num(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.1f}"


def main() -> None:
    sc = load_scenario()
    st = approach_start(sc.approach, LongitudinalDynamics(sc.aircraft()))
    wind = sc.wind()
    print(
        "| wind scale | law | crashed | stabilized | h at threshold m "
        "| V at threshold m/s | lowest wheel m | lowest CG m | detection s |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for s in SCALES:
        for law in CLASSIC_LAWS:
            f = fly_law(law, st, wind, wind_scale=s)
            o = f.outcome
            crash = "no"
            if o.crashed:
                crash = "yes: stall" if "stall" in o.crash_reason else "yes: ground"
            trig = f.law.triggered_at_s
            print(
                f"| {s:g} | {law} | {crash} | {'yes' if o.stabilized else 'no'} "
                f"| {_num(o.threshold['h_m'])} | {_num(o.threshold['V_mps'])} "
                f"| {_num(o.h_contact_min_m)} | {_num(o.h_cg_min_m)} "
                f"| {'-' if trig is None else f'{trig:.1f}'} |"
            )


if __name__ == "__main__":
    main()
