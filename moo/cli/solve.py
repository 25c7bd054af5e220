"""``landing-opt solve``: solve the scenario's landing optimal control problem.

Thin: parses, runs :func:`moo.studies.solve.run_solve_study` (which writes the run
folder), prints.  ``--json`` prints the :data:`JSON_KEYS` of its summary on the last
stdout line; the exit status is 1 when IPOPT did not solve.  ``--warm RUN`` starts from
the solution of another solve run; a bad ``RUN`` is one line on stderr, exit status 2,
and no run folder is made.
"""

from __future__ import annotations

import argparse
from typing import Any

from moo.cli.common import Common, fail, foreign_out, human, load_scenario, print_json

__all__ = ["register", "cmd_solve", "JSON_KEYS"]

#: Keys of the ``solve --json`` object (a subset of ``summary.json``); with ``--warm`` also
#: ``"warm"``: ``{"from": RUN, "abandoned": null or why, "iterations": n}``.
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
    from ocp.landing.saved import WarmStartError, load_solution

    problem = foreign_out(args.out, "solve")
    if problem is not None:
        return fail("landing-opt", f"--out {args.out}: {problem}; choose another --out")
    if args.warm is not None:
        try:
            load_solution(args.warm)  # a bad path fails before the scenario is built
        except WarmStartError as exc:
            return fail("landing-opt", f"--warm {exc}")
    scenario = load_scenario(args.scenario)
    try:
        s = run_solve_study(
            scenario,
            args.out,
            compare=args.compare,
            plots=not args.no_plots,
            warm=args.warm,
            progress=not args.no_progress,
        )
    except WarmStartError as exc:
        return fail("landing-opt", f"--warm {exc}")
    if human(args) and s.warm is not None:
        w = s.warm
        how = "kept" if w.abandoned is None else f"abandoned ({w.abandoned}), solved cold"
        print(f"warm start from {w.source}: {w.iterations} iterations, {how}")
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
        keys = (*JSON_KEYS, "warm") if s.warm is not None else JSON_KEYS
        print_json({k: summary[k] for k in keys})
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
    sp.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress lines (drawn on stderr only when it is a terminal)",
    )
    sp.add_argument(
        "--warm",
        metavar="RUN",
        default=None,
        help="start from the solution of an earlier solve: its run folder or its "
        "solution.npz (same problem size and transcription; the run's mesh is kept); "
        "a warm start not converged within 200 iterations is redone from the guess",
    )
    sp.set_defaults(func=cmd_solve)
