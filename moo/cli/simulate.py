"""``landing-opt simulate``: the trimmed approach flown with fixed controls.

Thin: parses, runs :func:`moo.studies.simulate.run_simulation_study`, prints.  ``--json``
prints its ``summary.json`` object on the last stdout line.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from moo.cli.common import Common, fail, foreign_out, human, load_scenario, print_json

__all__ = ["register", "cmd_simulate"]


def cmd_simulate(args: argparse.Namespace) -> int:
    """Fly the scenario's trimmed approach and print the summary."""
    from moo.studies.simulate import run_simulation_study  # lazy (see moo.cli)

    problem = foreign_out(args.out, "simulate")
    if problem is not None:
        return fail("landing-opt", f"--out {args.out}: {problem}; choose another --out")
    scenario = load_scenario(args.scenario)
    study = run_simulation_study(scenario, args.out, plots=not args.no_plots)
    s = study.summary
    if human(args):
        print(f"scenario {s.scenario}: {s.aircraft}, wind {s.wind}")
        t = s.trim
        print(
            f"trim: alpha {t.alpha_deg:.2f} deg, theta {t.theta_deg:.2f} deg, "
            f"elevator {t.elevator_rad:.4f} rad, throttle {t.throttle:.3f}"
        )
        print(
            f"fixed control through the wind: J = {s.J:.1f}, "
            f"acc_max = {s.acc_max:.3f} m/s^2, "
            f"h(tf) = {s.h_final_m:.1f} m, max glide deviation {s.max_glide_dev_m:.1f} m"
        )
        if s.crashed:
            print(
                f"crashed: ground contact at t = {s.contact_time_s:.2f} s, "
                f"x = {s.contact_x_m:.0f} m (J and acc_max of the flown part)"
            )
        print(f"files in {args.out}: " + ", ".join(Path(f).name for f in study.files.values()))
    if args.json:
        print_json(s.to_json())
    return 0


def register(subparsers: Any, common: Common) -> None:
    """Add ``simulate`` to the ``landing-opt`` subparsers."""
    sp = subparsers.add_parser("simulate", help="fly the trimmed approach with fixed controls")
    common(sp)
    sp.add_argument("--out", default="runs/simulate", help="output folder (default runs/simulate)")
    sp.add_argument("--no-plots", action="store_true", help="skip figures")
    sp.set_defaults(func=cmd_simulate)
