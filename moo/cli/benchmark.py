"""``landing-opt benchmark ...``: literature benchmarks of the optimal-control machinery.

Thin: parses, calls the studies, prints.  Registered in :mod:`moo.cli.app` (see
:func:`register`).  Each benchmark is one sub-subcommand listed in
:data:`BENCHMARKS` (name -> function adding its parser), so further benchmarks are added
by appending to that dict.  ``--json`` prints one JSON object on the last stdout line.
Bad options are reported on one stderr line with exit status 2.

* ``robustness``: the landing OCP from random initial conditions of the design box,
  each from the default guess (:mod:`moo.studies.robustness`).
* ``simulation``: throughput of the batched time-series simulation of the GA methods and
  its altitude error to CVODES (:mod:`moo.studies.sim_benchmark`).
* ``windshear``: the abort-landing maximin problem (``ocp.examples.abort_landing``),
  solved on N, 2N, 4N, ... intervals, each warm-started from the previous mesh, until
  ``h_min`` changes by less than ``--tol-ft``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from moo.cli.common import (
    Common,
    add_json_options,
    fail,
    human,
    int_at_least,
    load_scenario,
    print_json,
)

__all__ = [
    "register",
    "BENCHMARKS",
    "cmd_windshear",
    "cmd_robustness",
    "WINDSHEAR_JSON_KEYS",
    "ROBUSTNESS_JSON_KEYS",
    "cmd_simulation",
]

WINDSHEAR_JSON_KEYS = ("h_min_ft", "status", "iterations", "solve_s", "N", "transcription")


def _error(msg: str) -> int:
    """One stderr line ``landing-opt benchmark: msg``; exit status 2."""
    return fail("landing-opt benchmark", msg)


def cmd_windshear(args: argparse.Namespace) -> int:
    """Run the windshear mesh-convergence study and print it (JSON last with ``--json``)."""
    from ocp.examples.abort_landing import mesh_convergence  # lazy (see moo.cli)

    if args.N < 2:
        return _error(f"--N {args.N}: need an integer >= 2")
    if args.max_N < args.N:
        return _error(f"--max-N {args.max_N}: must be >= --N {args.N}")
    if not args.tol_ft > 0:
        return _error(f"--tol-ft {args.tol_ft}: must be > 0")
    if not 0.0 <= args.k <= 5.0:
        return _error(f"--k {args.k}: allowed range [0, 5]")
    try:
        runs, conv = mesh_convergence(args.transcription, args.N, args.max_N, args.tol_ft, k=args.k)
    except ValueError as exc:
        return _error(str(exc))
    final = conv or runs[-1]
    if human(args):
        print(f"windshear abort landing, {args.transcription}, k = {args.k:g}")
        print(
            f"{'N':>6s}{'h_min ft':>13s}{'change ft':>11s}{'iter':>6s}{'solve s':>9s}"
            f"{'build s':>9s}  status"
        )
        prev = None
        for s in runs:
            d = "" if prev is None else f"{s.h_min_ft - prev:+.4f}"
            prev = s.h_min_ft
            print(
                f"{s.N:6d}{s.h_min_ft:13.4f}{d:>11s}{s.iterations:6d}{s.solve_s:9.3f}"
                f"{s.build_s:9.3f}  {s.status}"
            )
        if conv is None:
            print(f"not converged to {args.tol_ft:g} ft up to N = {runs[-1].N}")
        else:
            print(
                f"converged: h_min = {conv.h_min_ft:.4f} ft at N = {conv.N} "
                f"(change below {args.tol_ft:g} ft)"
            )
    if args.json:
        out: dict[str, Any] = {
            "h_min_ft": final.h_min_ft,
            "status": final.status,
            "iterations": final.iterations,
            "solve_s": final.solve_s,
            "N": final.N,
            "transcription": final.transcription,
            "converged": conv is not None,
            "tol_ft": args.tol_ft,
            "history": [[s.N, s.h_min_ft] for s in runs],
        }
        print_json(out)
    return 0 if conv is not None and conv.success else 1


def _add_windshear(sub: Any, common: Common) -> None:
    sp = sub.add_parser(
        "windshear",
        help="abort landing in a windshear (maximin altitude), mesh convergence",
        description="Maximize the minimum altitude of the Boeing 727 abort landing in the "
        "Miele windshear (Bulirsch, Montrone, Pesch 1991) with the generic OCP machinery.",
    )
    sp.add_argument(
        "--transcription",
        choices=("hermite-simpson", "radau", "trapezoidal"),
        default="hermite-simpson",
        help="collocation (default hermite-simpson)",
    )
    sp.add_argument("--N", type=int, default=50, help="first mesh, intervals (default 50)")
    sp.add_argument("--max-N", type=int, default=400, help="largest mesh (default 400)")
    sp.add_argument(
        "--tol-ft",
        type=float,
        default=0.01,
        help="stop when h_min changes by less than this, ft (default 0.01)",
    )
    sp.add_argument("--k", type=float, default=1.0, help="windshear intensity (default 1)")
    add_json_options(sp)
    sp.set_defaults(func=cmd_windshear)


ROBUSTNESS_JSON_KEYS = ("attempted", "solved", "median_iterations", "median_solve_s", "failures")


def cmd_robustness(args: argparse.Namespace) -> int:
    """Solve the scenario's OCP from ``--n`` random initial conditions of the design box."""
    from tqdm import tqdm  # lazy (see moo.cli)

    from moo.studies.robustness import run_robustness
    from ocp.landing.design import DEFAULT_DESIGN_BOX, design_box_from_config

    if args.n < 1:
        return _error(f"--n {args.n}: need an integer >= 1")
    scenario = load_scenario(args.scenario)
    box = (
        design_box_from_config(scenario.raw["design"])
        if "design" in scenario.raw
        else DEFAULT_DESIGN_BOX
    )
    failed = 0
    with tqdm(total=args.n, desc="robustness", unit="solve", file=sys.stderr, disable=None) as bar:

        def progress(i: int, status: str) -> None:
            nonlocal failed
            failed += status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
            bar.set_postfix(failed=failed)
            bar.update(1)

        report = run_robustness(scenario, n=args.n, seed=args.seed, box=box, progress=progress)
    if human(args):
        print(
            f"{report.solved}/{report.attempted} solved from the default guess "
            f"(seed {args.seed}); median {report.median_iterations:.0f} iterations, "
            f"{report.median_solve_s:.2f} s; build {report.build_s:.2f} s"
        )
        for status, count in sorted(report.failures.items()):
            print(f"  {count} x {status}")
    if args.json:
        print_json(report.to_json())
    return 0


def _add_robustness(sub: Any, common: Common) -> None:
    sp = sub.add_parser(
        "robustness",
        help="solve the landing OCP from random initial conditions of the design box",
    )
    common(sp)
    sp.add_argument("--n", type=int, default=100, help="initial conditions (default 100)")
    sp.add_argument("--seed", type=int_at_least(0), default=0, help="random seed (default 0)")
    sp.set_defaults(func=cmd_robustness)


def cmd_simulation(args: argparse.Namespace) -> int:
    """Throughput and accuracy of the batched simulation (JSON last with ``--json``)."""
    from moo.studies.sim_benchmark import benchmark_simulation  # lazy (see moo.cli)

    scenario = load_scenario(args.scenario)
    try:
        b = benchmark_simulation(
            scenario, args.simulations, args.dt, args.repeats, args.reference, args.seed
        )
    except ValueError as exc:
        return _error(str(exc))
    d = b.to_json()
    if human(args):
        print(
            f"{b.simulations} simulations of {b.duration_s:g} s ({b.steps} steps of "
            f"{b.dt_s:g} s): {b.median_s:.3f} s, {b.simulations_per_s:.0f} simulations/s on "
            f"{b.threads} threads ({b.cores} cores); max |dh| against CVODES "
            f"{b.max_dh_vs_cvodes_m:.3f} m over {b.reference_flights} flights"
        )
    if args.json:
        print_json(d)
    return 0


def _add_simulation(sub: Any, common: Common) -> None:
    sp = sub.add_parser(
        "simulation",
        help="throughput of the batched time-series simulation, and its error to CVODES",
    )
    common(sp)
    sp.add_argument(
        "--simulations",
        type=int_at_least(1),
        default=400,
        help="flights per batch (default 400)",
    )
    sp.add_argument("--dt", type=float, default=0.5, help="step, s (default 0.5)")
    sp.add_argument(
        "--repeats", type=int_at_least(1), default=3, help="timed batches (median; default 3)"
    )
    sp.add_argument(
        "--reference",
        type=int_at_least(0),
        default=6,
        help="flights also flown by CVODES (default 6)",
    )
    sp.add_argument(
        "--seed", type=int_at_least(0), default=0, help="seed of the designs (default 0)"
    )
    sp.set_defaults(func=cmd_simulation)


# name -> function(subparsers of ``benchmark``, common) adding that benchmark's parser.
BENCHMARKS: dict[str, Callable[[Any, Common], None]] = {
    "windshear": _add_windshear,
    "robustness": _add_robustness,
    "simulation": _add_simulation,
}


def register(subparsers: Any, common: Common) -> None:
    """Add ``benchmark`` with one sub-subcommand per entry of :data:`BENCHMARKS`."""
    bp = subparsers.add_parser("benchmark", help="literature benchmarks of the OCP machinery")
    bsub = bp.add_subparsers(dest="benchmark_command", required=True)
    for add in BENCHMARKS.values():
        add(bsub, common)
