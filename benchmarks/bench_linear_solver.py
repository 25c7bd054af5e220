"""IPOPT's linear solvers on the default landing OCP: MUMPS (the default) against the
others CasADi's IPOPT build ships, and MUMPS's orderings.

    python benchmarks/bench_linear_solver.py [--runs 5] [--solvers mumps spral
        mumps:mumps_pivot_order=5] [--json-out FILE]

A solver is ``NAME`` or ``NAME:OPTION=VALUE,...`` (IPOPT options added to that solver's
runs, e.g. ``mumps:mumps_pivot_order=5`` for METIS, ``mumps:mumps_scaling=0``).  The
default scenario's OCP (Hermite-Simpson N = 100, Kriging aerodynamics, MX+JIT) is built
once per solver; after an untimed solve each, the cold solves alternate between the
solvers, ``--runs`` rounds; then a warm weight step (``w = 0.5`` from the J-only optimum)
per solver.  Printed per solver: the median cold solve time and its ratio to the first
solver's (the anchor, measured in the same run), IPOPT iterations, the status of every
solve, and the per-iteration split of the median cold solve from IPOPT's own timers
(``rest`` is IPOPT's own work, the linear solver's factorizations included).

SPRAL reads ``OMP_CANCELLATION`` and ``OMP_PROC_BIND`` when the OpenMP runtime starts
(with IPOPT's plugin, at the first solver built); ``main`` sets both to ``TRUE`` (SPRAL's
requirement) when they are unset, before it builds a solver.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from ocp.landing.config import ocp_config
from ocp.landing.objective import Objective
from ocp.landing.recipe import LandingSetup, build_landing_ocp
from ocp.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, save, start  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)
#: The result file the docs render (``render_results.py``, ``ocp-linear-solver``).
SOURCE = "benchmarks/results/bench_linear_solver.json"


def solver_spec(text: str) -> tuple[str, dict[str, Any]]:
    """``NAME[:OPTION=VALUE,...]`` as ``(name, ipopt_options)``; integers stay integers."""
    name, _, rest = text.partition(":")
    options: dict[str, Any] = {}
    for item in filter(None, rest.split(",")):
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise argparse.ArgumentTypeError(f"{item!r} in {text!r} is not OPTION=VALUE")
        options[key] = int(value) if value.lstrip("-").isdigit() else value
    if not name:
        raise argparse.ArgumentTypeError(f"{text!r} names no linear solver")
    return name, options


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--runs", type=at_least_one, default=5, help="cold solves per solver")
    ap.add_argument(
        "--solvers",
        nargs="+",
        default=["mumps", "spral", "mumps:mumps_pivot_order=5", "mumps:mumps_scaling=0"],
        help="linear solvers, NAME[:OPTION=VALUE,...]; the first is the anchor",
    )
    add_json_out(ap)
    return ap


def _setups(solvers: list[str]) -> dict[str, LandingSetup]:
    sc = load_scenario()
    cfg = ocp_config(sc)
    out = {}
    for text in solvers:
        name, extra = solver_spec(text)
        options = replace(
            cfg.solver, linear_solver=name, ipopt_options={**cfg.solver.ipopt_options, **extra}
        )
        out[text] = build_landing_ocp(sc, config=replace(cfg, solver=options))
    return out


def measure(solvers: list[str], runs: int) -> dict[str, Any]:
    """The cold solves (alternating, ``runs`` rounds) and a warm weight step per solver."""
    setups = _setups(solvers)
    for s in setups.values():
        s.ocp.solve(s.params())  # the model's compilation and the first factorization
    cold: dict[str, list] = {k: [] for k in setups}
    for _ in range(runs):
        for k, s in setups.items():
            cold[k].append(s.ocp.solve(s.params()))
    anchor = statistics.median(r.solve_s for r in cold[solvers[0]])
    rows = []
    for k, s in setups.items():
        res = cold[k]
        mid = sorted(res, key=lambda r: r.solve_s)[len(res) // 2]
        warm = s.ocp.solve(s.params(objective=Objective.weighted(0.5)), warm=mid)
        med = statistics.median(r.solve_s for r in res)
        rows.append(
            {
                "solver": k,
                "cold_s": med,
                "cold_times_s": [r.solve_s for r in res],
                "ratio": med / anchor,
                "iterations": [r.iterations for r in res],
                "statuses": [r.status for r in res],
                "split_ms": {a: 1e3 * b for a, b in mid.profile.per_iteration().items()},
                "warm_w05_s": warm.solve_s,
                "warm_w05_iterations": warm.iterations,
                "warm_w05_status": warm.status,
            }
        )
    return {"runs": runs, "anchor": solvers[0], "rows": rows}


def lines(result: dict[str, Any]) -> list[str]:
    """The printed table of a run: per solver the cold solve's median and ratio to the
    anchor, iterations, statuses, the per-iteration split and the warm weight step."""
    out = [
        f"default landing OCP, cold, median of {result['runs']} solves, ratio to "
        f"{result['anchor']}; ms per iteration: evaluations (objective, constraints, "
        "gradient, Jacobian, Hessian) + rest (IPOPT and the linear solver)"
    ]
    for r in result["rows"]:
        split = r["split_ms"]
        evaluations = sum(v for k, v in split.items() if k != "rest")
        statuses = "/".join(sorted(set(r["statuses"])))
        out.append(
            f"  {r['solver']:26s} {r['cold_s']:.3f} s = {r['ratio']:5.2f}x "
            f"{r['iterations'][0]:4d} it  {evaluations:5.2f} + {split['rest']:6.2f} ms/it  "
            f"{statuses};  warm w=0.5: {r['warm_w05_s']:.3f} s {r['warm_w05_iterations']} it "
            f"{r['warm_w05_status']}"
        )
    return out


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = parser().parse_args(argv)
    for name in ("OMP_CANCELLATION", "OMP_PROC_BIND"):
        os.environ.setdefault(name, "TRUE")
    prov = start(PACKAGES, None if argv is None else ["benchmarks/bench_linear_solver.py", *argv])
    result = measure(args.solvers, args.runs)
    print("\n".join(lines(result)))
    save(args.json_out, "bench_linear_solver", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
