"""``landing-opt validate RUN``: replay a run's optimal approach in JSBSim's 6-DoF 737.

Thin: parses, calls :func:`moo.studies.validate.validate_run`, prints.  Registered in
:mod:`moo.cli.app` (see :func:`register`).  ``--json`` prints one JSON object on the last
stdout line with exactly the keys ``max_dh_m``, ``max_dV_mps``, ``max_dtheta_deg``,
``J_opt``, ``J_jsbsim``, ``acc_max_opt``, ``acc_max_jsbsim`` of the chosen solution
(plus ``closed_loop`` with the same keys under ``--closed-loop``, and ``breakdown`` under
``--breakdown``).  A run made for another aircraft than JSBSim's 737 is
refused on one stderr line with exit status 2.  ``--engine-command throttle`` replays the
plan's throttle instead of its N2 history (``docs/results/validation.md``, "Engine command").
"""

from __future__ import annotations

import argparse
from typing import Any

from moo.cli.common import Common, add_json_options, fail, human, print_json

__all__ = ["register", "cmd_validate"]


def cmd_validate(args: argparse.Namespace) -> int:
    """Run the validation and print (human lines, or one JSON line last)."""
    from moo.studies.validate import validate_run  # lazy (see moo.cli)
    from ocp.validate.replay import ReplayOptions

    try:
        res = validate_run(
            args.run,
            all_points=args.all,
            closed_loop=args.closed_loop,
            out_dir=args.out,
            with_breakdown=args.breakdown,
            plots=not args.no_plots,
            options=ReplayOptions(engine_command=args.engine_command),
        )
    except ValueError as exc:
        return fail("landing-opt validate", exc)
    summary = res.to_json()
    if human(args):
        for r in summary["rows"]:
            print(
                f"{r['solution']} {r['mode']}: max |dh| {r['max_dh_m']:.2f} m, "
                f"max |dV| {r['max_dV_mps']:.3f} m/s, max |dtheta| "
                f"{r['max_dtheta_deg']:.2f} deg; J {r['J_opt']:.2f} -> {r['J_jsbsim']:.2f}, "
                f"acc_max {r['acc_max_opt']:.3f} -> {r['acc_max_jsbsim']:.3f} m/s^2"
            )
        for k, v in summary.get("breakdown", {}).items():
            print(
                f"  breakdown {k}: max |dh| {v['max_dh_m']:.2f} m, "
                f"max |dV| {v['max_dV_mps']:.3f} m/s"
            )
        print("files: " + ", ".join(summary["files"]))
    if args.json:
        obj = dict(summary["chosen"])
        if "breakdown" in summary:
            obj["breakdown"] = summary["breakdown"]
        print_json(obj)
    return 0


def register(subparsers: Any, common: Common) -> None:
    """Add ``validate`` to the ``landing-opt`` subparsers.

    ``common`` (the scenario positional) is not used: the scenario is the run folder's.
    """
    sp = subparsers.add_parser(
        "validate", help="replay a solved run in JSBSim's nonlinear 6-DoF 737"
    )
    sp.add_argument("run", help="run folder written by 'landing-opt solve'")
    sp.add_argument(
        "--all", action="store_true", help="also replay RUN/pareto/*.csv (Pareto points)"
    )
    sp.add_argument(
        "--closed-loop", action="store_true", help="also fly a tracking controller around the plan"
    )
    sp.add_argument(
        "--breakdown",
        action="store_true",
        help="attribute the open-loop error to the model differences",
    )
    sp.add_argument(
        "--engine-command",
        choices=("n2", "throttle"),
        default="n2",
        help="engine input: the plan's N2 history (default; JSBSim's turbine is "
        "a rate-limited N2 servo) or the plan's throttle",
    )
    sp.add_argument("--out", default=None, help="output folder (default RUN/validation)")
    sp.add_argument("--no-plots", action="store_true", help="skip figures")
    add_json_options(sp)
    sp.set_defaults(func=cmd_validate)
