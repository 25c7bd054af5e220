"""``landing-opt solve``: solve the scenario's landing optimal control problem.

Thin: parses, runs :func:`moo.studies.solve.run_solve_study` (which writes the run
folder), prints.  ``--json`` prints the :data:`JSON_KEYS` of its summary on the last
stdout line; the exit status is 1 when IPOPT did not solve.
"""

from __future__ import annotations

import argparse
from typing import Any

from moo.cli.common import Common, fail, foreign_out, human, load_scenario, print_json

__all__ = ["register", "cmd_solve", "JSON_KEYS"]

#: Keys of the ``solve --json`` object (a subset of ``summary.json``).
JSON_KEYS = (
    "status",
    "J",
    "acc_max",
    "iterations",
    "solve_s",
    "resim_max_dh_m",
    "resim_max_dV_mps",
    "J_fixed_control",
    "acc_max_fixed_control",
)


def cmd_solve(args: argparse.Namespace) -> int:
    """Solve, verify and write the run folder; print the summary."""
    from moo.studies.solve import run_solve_study  # lazy (see moo.cli)

    problem = foreign_out(args.out, "solve")
    if problem is not None:
        return fail("landing-opt", f"--out {args.out}: {problem}; choose another --out")
    scenario = load_scenario(args.scenario)
    s = run_solve_study(scenario, args.out, compare=args.compare, plots=not args.no_plots)
    if human(args):
        print(
            f"{s.transcription}: {s.status} in {s.iterations} iterations, "
            f"{s.solve_s:.2f} s (build {s.build_s:.2f} s, {s.n_variables} variables)"
        )
        print(
            f"optimal: J = {s.J:.2f}, acc_max = {s.acc_max:.3f} m/s^2; fixed control: "
            f"J = {s.J_fixed_control:.1f}, acc_max = {s.acc_max_fixed_control:.3f} m/s^2"
        )
        print(
            f"re-simulation: max |dh| = {s.resim_max_dh_m:.3f} m, "
            f"max |dV| = {s.resim_max_dV_mps:.3f} m/s; files in {args.out}"
        )
    if args.json:
        summary = s.to_json()
        print_json({k: summary[k] for k in JSON_KEYS})
    return 0 if s.success else 1


def register(subparsers: Any, common: Common) -> None:
    """Add ``solve`` to the ``landing-opt`` subparsers."""
    sp = subparsers.add_parser("solve", help="solve the landing optimal control problem")
    common(sp)
    sp.add_argument("--out", default="runs/solve", help="run folder (default runs/solve)")
    sp.add_argument(
        "--compare",
        action="store_true",
        help="also solve in still air and fly the paper's fixed control",
    )
    sp.add_argument("--no-plots", action="store_true", help="skip figures")
    sp.set_defaults(func=cmd_solve)
