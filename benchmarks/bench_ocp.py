"""Landing-OCP benchmark: build time, solve time (median of runs) and IPOPT iterations for
N = 25, 50, 100, 200, Hermite-Simpson vs Radau, Kriging vs analytic (symbolic JSBSim)
aerodynamics, MX+JIT vs SX vs plain MX graphs (MX+JIT: IPOPT's Jacobian and Hessian
assembled from the compiled point derivatives, ``ocp.solver.structured``; MX+JITad:
CasADi's AD of the whole graph instead; MX+JIT0: that with the model compiled, its
derivatives not), and warm re-solves for a changed weight and
for an epsilon step.  Default scenario: JSBSim 737 through the KW/X1/XL microburst, 60 s.

    python benchmarks/bench_ocp.py [--runs 3] [--sizes 25 50 100 200] [--quick]

``--quick``: Hermite-Simpson at the default mesh (N = 100) only, unless ``--sizes`` is given.
The last lines compare the Kriging and analytic aerodynamics per IPOPT iteration (same
method, graph and run), the ratio of issue 13's cost target (<= 1.5x), and per call of the
Lagrangian Hessian and of the constraint Jacobian (IPOPT's own timers, median over the
cold solves): the per-iteration ratio also carries the linear algebra and a different
mix of iterations when the two models converge in different numbers of iterations.

The JIT rows reuse the on-disk object cache (``ocp.jit_cache``): their build time is the
cached build; the first build of a new model compiles for 10-30 s more.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

import casadi as ca

from ocp.landing.config import with_aero_box
from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOCP, LandingOptions
from ocp.landing.recipe import trim_scenario
from ocp.model.dynamics import LongitudinalDynamics
from ocp.scenario import load_scenario
from ocp.solver.collocation import HermiteSimpson, Radau
from ocp.solver.nlp import SolverOptions

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model  # noqa: E402

GRAPHS = {
    # IPOPT's Jacobian and Hessian assembled from the compiled point derivatives (stop 22)
    "MX+JIT": SolverOptions(symbolic="MX", jit=True),
    # CasADi's AD of the whole graph, the point derivatives compiled (stops 21-22)
    "MX+JITad": SolverOptions(symbolic="MX", jit=True, structured_derivatives=False),
    # the model compiled, its derivatives in CasADi's SX virtual machine (before stop 21)
    "MX+JIT0": SolverOptions(
        symbolic="MX", jit=True, jit_derivatives=0, structured_derivatives=False
    ),
    "SX": SolverOptions(symbolic="SX"),
    "MX": SolverOptions(symbolic="MX", jit=False),
}


def bench(dyn, sc, trim, opts, tr, graph, runs):
    t0 = time.perf_counter()
    ocp = LandingOCP(dyn, sc.objective, opts, tr, GRAPHS[graph])
    build = time.perf_counter() - t0
    p = ocp.params(trim.state, trim.delta_e, trim.throttle)
    first = ocp.solve(p)  # triggers lazy derivative compilation (JIT) once
    times, res, hess_ms, jac_ms = [], first, [], []
    for _ in range(runs):
        res = ocp.solve(p)
        times.append(res.solve_s)
        st = ocp.nlp._solver_cold.stats()  # per-function timers of the last cold solve
        hess_ms.append(1e3 * st["t_wall_nlp_hess_l"] / max(st["n_call_nlp_hess_l"], 1))
        jac_ms.append(1e3 * st["t_wall_nlp_jac_g"] / max(st["n_call_nlp_jac_g"], 1))
    pw = ocp.params(trim.state, trim.delta_e, trim.throttle, objective=Objective.weighted(0.9))
    warm_w = [ocp.solve(pw, warm=res) for _ in range(runs)]
    pe = ocp.params(
        trim.state, trim.delta_e, trim.throttle, objective=Objective.bound(0.9 * res.v[0])
    )
    warm_e = [ocp.solve(pe, warm=res) for _ in range(runs)]
    return {
        "method": tr.describe(),
        "graph": graph,
        "n_w": ocp.nlp.n_z,
        "build_s": build,
        "solve_s": statistics.median(times),
        "iters": res.iterations,
        "status": res.status,
        "hess_ms": statistics.median(hess_ms),
        "jac_ms": statistics.median(jac_ms),
        "warm_w_s": statistics.median(r.solve_s for r in warm_w),
        "warm_w_it": warm_w[0].iterations,
        "warm_eps_s": statistics.median(r.solve_s for r in warm_e),
        "warm_eps_it": warm_e[0].iterations,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=None, help="(25 50 100 200)")
    ap.add_argument(
        "--quick", action="store_true", help="Hermite-Simpson only, N = 100 unless --sizes"
    )
    args = ap.parse_args()
    sc = load_scenario()
    trims = {}
    models = {}
    for aero in ("kriging", "analytic"):
        ac = sc.aircraft() if aero == "kriging" else sc.base_aircraft()
        dyn = LongitudinalDynamics(ac, wind=sc.wind())
        models[aero] = (dyn, with_aero_box(LandingOptions(), ac))
        trims[aero] = trim_scenario(sc, dyn)
    print(f"machine: {cpu_model()}, {platform.python_version()}, casadi {ca.__version__}")
    print(
        "scenario: default (JSBSim 737, microburst KW = 15 m/s), 60 s horizon; "
        f"median of {args.runs} solves; warm: w 1 -> 0.9 and eps = 0.9 a_max"
    )
    head = (
        f"{'aero':<9}{'method':<24}{'graph':<10}{'n_w':>6}{'build_s':>8}{'solve_s':>8}"
        f"{'iters':>6}{'warm_w_s':>9}{'it':>5}{'warm_e_s':>9}{'it':>5}  status"
    )
    print(head)
    sizes = args.sizes or ([100] if args.quick else [25, 50, 100, 200])
    rows = []
    for N in sizes:
        for name in ("hs",) if args.quick else ("hs", "radau"):
            tr = HermiteSimpson(N) if name == "hs" else Radau(max(N // 2, 2), degree=3)
            graphs = ["MX+JIT", "MX+JITad", "MX+JIT0"] + (["SX", "MX"] if N == 50 else [])
            for graph in graphs:
                for aero in ("kriging", "analytic"):
                    dyn, opts = models[aero]
                    r = bench(dyn, sc, trims[aero], opts, tr, graph, args.runs)
                    rows.append((aero, r))
                    print(
                        f"{aero:<9}{r['method']:<24}{r['graph']:<10}{r['n_w']:>6}"
                        f"{r['build_s']:>8.2f}{r['solve_s']:>8.2f}{r['iters']:>6}"
                        f"{r['warm_w_s']:>9.2f}{r['warm_w_it']:>5}{r['warm_eps_s']:>9.2f}"
                        f"{r['warm_eps_it']:>5}  {r['status']}",
                        flush=True,
                    )
    # Kriging / analytic cost ratio per iteration, same method and graph.
    by = {(r["method"], r["graph"], a): r for a, r in rows}
    print("\nKriging / analytic, time per iteration:")
    for (method, graph, aero), r in by.items():
        if aero != "kriging" or (method, graph, "analytic") not in by:
            continue
        a = by[(method, graph, "analytic")]
        ratio = (r["solve_s"] / r["iters"]) / (a["solve_s"] / a["iters"])
        print(
            f"  {method:<24}{graph:<10} {ratio:5.2f}x   (Lagrangian Hessian per call "
            f"{r['hess_ms']:.2f} / {a['hess_ms']:.2f} ms = {r['hess_ms'] / a['hess_ms']:.2f}x; "
            f"constraint Jacobian {r['jac_ms']:.2f} / {a['jac_ms']:.2f} ms = "
            f"{r['jac_ms'] / a['jac_ms']:.2f}x)"
        )


if __name__ == "__main__":
    main()
