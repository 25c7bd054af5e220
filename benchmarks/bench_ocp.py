"""Landing-OCP benchmark: build time, solve time (median of runs) and IPOPT iterations for
N = 25, 50, 100, 200, Hermite-Simpson vs Radau, Kriging vs analytic (symbolic JSBSim)
aerodynamics, MX+JIT vs SX vs plain MX graphs (MX+JIT: IPOPT's Jacobian and Hessian
assembled from the compiled point derivatives, ``ocp.solver.structured``; MX+JITad:
CasADi's AD of the whole graph instead; MX+JIT0: that with the model compiled, its
derivatives not), and warm re-solves for a changed weight and
for an epsilon step.  Default scenario: JSBSim 737 through the KW/X1/XL microburst, 60 s.

    python benchmarks/bench_ocp.py [--runs 3] [--sizes 25 50 100 200] [--quick] [--anchor-only]
        [--json-out FILE]

First an anchor block, timed in the same run: the windshear abort landing written as one
plain CasADi script (``anchor_windshear.py``, Radau degree 3, N = 200), the project's
solve of the same NLP (``ocp.examples.abort_landing.build_nlp(200, "radau")``, SX and
MX+JIT graphs), and the default landing OCP's cold solve (the scenario as loaded:
Hermite-Simpson N = 100, Kriging aerodynamics, MX+JIT), each as a ratio to the anchor
(medians of ``--runs``, the solves alternating), then the default OCP's per-iteration
profile (IPOPT's own timers, ``NLPResult.profile``) and its warm epsilon step.
``--anchor-only`` stops there.

``--quick``: Hermite-Simpson at the default mesh (N = 100) only, unless ``--sizes`` is given.
The last lines compare the Kriging and analytic aerodynamics per IPOPT iteration (same
method, graph and run), against the cost target (<= 1.5x), and per call of the
Lagrangian Hessian and of the constraint Jacobian (IPOPT's own timers, median over the
cold solves): the per-iteration ratio also carries the linear algebra and a different
mix of iterations when the two models converge in different numbers of iterations.

``--json-out FILE`` writes every printed figure (anchor block, profiles, warm steps, sweep
rows with the status of every solve, the Kriging / analytic ratios) with the run's
provenance (``_results.provenance``); ``render_results.py`` renders it into
``docs/results/benchmarks_ocp.md``.

The JIT rows reuse the on-disk object cache (``ocp.solver.jit_cache``): their build time is the
cached build; the first build of a new model compiles for 10-30 s more.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ocp.examples.abort_landing import build_nlp, initial_guess, solver_options
from ocp.landing.config import with_aero_box
from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOCP, LandingOptions
from ocp.landing.recipe import build_landing_ocp, trim_scenario
from ocp.landing.solution import make_solution
from ocp.model.dynamics import LongitudinalDynamics
from ocp.scenario import load_scenario
from ocp.solver.collocation import HermiteSimpson, Radau
from ocp.solver.nlp import SolveProfile, SolverOptions

sys.path.insert(0, str(Path(__file__).resolve().parent))
import anchor_windshear  # noqa: E402
import ocp_tables  # noqa: E402
from _results import add_json_out, at_least_one, save, start  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)

GRAPHS = {
    # IPOPT's Jacobian and Hessian assembled from the compiled point derivatives
    "MX+JIT": SolverOptions(symbolic="MX", jit=True),
    # CasADi's AD of the whole graph, the point derivatives compiled
    "MX+JITad": SolverOptions(symbolic="MX", jit=True, structured_derivatives=False),
    # the model compiled, its derivatives in CasADi's SX virtual machine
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
    times, res, hess_ms, jac_ms, cold = [], first, [], [], []
    for _ in range(runs):
        res = ocp.solve(p)
        cold.append(res)
        times.append(res.solve_s)
        prof = res.profile  # the solver's per-function timers of this cold solve
        hess_ms.append(1e3 * prof.wall.hessian / max(prof.calls["hessian"], 1))
        jac_ms.append(1e3 * prof.wall.jacobian / max(prof.calls["jacobian"], 1))
    pw = ocp.params(trim.state, trim.delta_e, trim.throttle, objective=Objective.weighted(0.9))
    warm_w = [ocp.solve(pw, warm=res) for _ in range(runs)]
    pe = ocp.params(
        trim.state, trim.delta_e, trim.throttle, objective=Objective.bound(eps_step(ocp, res))
    )
    warm_e = [ocp.solve(pe, warm=res) for _ in range(runs)]
    return {
        "method": tr.describe(),
        "graph": graph,
        "n_w": ocp.nlp.n_z,
        "build_s": build,
        "solve_s": statistics.median(times),
        "solve_times_s": times,
        "iters": res.iterations,
        "statuses": [r.status for r in (first, *cold, *warm_w, *warm_e)],
        "hess_ms": statistics.median(hess_ms),
        "jac_ms": statistics.median(jac_ms),
        "warm_w_s": statistics.median(r.solve_s for r in warm_w),
        "warm_w_it": warm_w[0].iterations,
        "warm_eps_s": statistics.median(r.solve_s for r in warm_e),
        "warm_eps_it": warm_e[0].iterations,
    }


def eps_step(ocp: LandingOCP, res) -> float:
    """The epsilon bound of the warm step, m/s^2: 0.9 of the acceleration maximum flown
    by the J-only optimum ``res`` (its ``a_max`` is free there: the epigraph rows are
    lifted when the objective ignores it)."""
    return 0.9 * make_solution(ocp, res).acc_max


def profile(prof: SolveProfile) -> dict[str, Any]:
    """The per-iteration split of one solve (IPOPT's wall timers): ``{"ms_per_iter",
    "split_ms"}``, ms an iteration in total and by item."""
    return {
        "ms_per_iter": 1e3 * prof.wall.total / max(prof.iterations, 1),
        "split_ms": {k: 1e3 * v for k, v in prof.per_iteration().items()},
    }


def _solves(times: list[float], median_anchor: float) -> dict[str, Any]:
    med = statistics.median(times)
    return {"solve_s": med, "solve_times_s": times, "ratio": med / median_anchor}


def anchor_block(runs: int) -> dict[str, Any]:
    """Anchor, the project's solve of the same NLP and the default landing OCP, timed
    alternately in this run; medians of ``runs`` solves and their ratios to the anchor's,
    the per-iteration profiles, warm epsilon steps (see :func:`ocp_tables.anchor_lines`)."""
    a = anchor_windshear.build(200)
    projects = {g: build_nlp(200, "radau", options=solver_options(g)) for g in ("SX", "MX")}
    setup = build_landing_ocp(load_scenario())
    ocp, p = setup.ocp, setup.params()
    guess, k = initial_guess(), np.array([1.0])
    ocp.solve(p)  # the lazy derivative compilation (JIT) once, untimed
    for nlp in projects.values():
        nlp.solve(k, guess)
    t_anchor, t_proj, cold, status_a = [], {g: [] for g in projects}, [], []
    for _ in range(runs):
        r = anchor_windshear.solve(a)
        t_anchor.append(r["solve_s"])
        status_a.append(r)
        for g, nlp in projects.items():
            t_proj[g].append(nlp.solve(k, guess))
        cold.append(ocp.solve(p))
    med_a = statistics.median(t_anchor)
    out: dict[str, Any] = {
        "runs": runs,
        "anchor": {
            "label": "windshear radau3(N=200) plain CasADi",
            "n_w": a["n_w"],
            "solve_s": med_a,
            "solve_times_s": t_anchor,
            "iterations": status_a[0]["iterations"],
            "h_min_ft": status_a[0]["h_min_ft"],
            "statuses": [s["status"] for s in status_a],
        },
        "project": [
            {
                "graph": g,
                **_solves([x.solve_s for x in res], med_a),
                "iterations": res[0].iterations,
                "h_min_ft": float(res[0].v[0]),
                "statuses": [x.status for x in res],
            }
            for g, res in t_proj.items()
        ],
        "default_cold": {
            "method": ocp.transcription.describe(),
            "n_w": ocp.nlp.n_z,
            **_solves([x.solve_s for x in cold], med_a),
            "iterations": cold[0].iterations,
            "statuses": [x.status for x in cold],
        },
    }
    mid = sorted(cold, key=lambda x: x.solve_s)[len(cold) // 2]
    out["profile"] = {
        "default_cold": profile(mid.profile),
        "anchor": profile(SolveProfile.from_stats(a["solver"].stats())),  # its last solve
    }
    out["warm"] = []
    for frac in (0.99, 0.9):
        eps = frac / 0.9 * eps_step(ocp, mid)
        pe = setup.params(objective=Objective.bound(eps))
        warm = [ocp.solve(pe, warm=mid) for _ in range(runs)]
        out["warm"].append(
            {
                "fraction": frac,
                "eps_m_s2": eps,
                **_solves([x.solve_s for x in warm], med_a),
                "iterations": warm[0].iterations,
                "statuses": [x.status for x in warm],
            }
        )
    return out


def sweep(args: argparse.Namespace) -> dict[str, Any]:
    """Every configuration of the sweep (sizes, transcriptions, graphs, both aerodynamic
    models), each row printed as it is measured."""
    sc = load_scenario()
    trims = {}
    models = {}
    for aero in ("kriging", "analytic"):
        ac = sc.aircraft() if aero == "kriging" else sc.base_aircraft()
        dyn = LongitudinalDynamics(ac, wind=sc.wind())
        models[aero] = (dyn, with_aero_box(LandingOptions(), ac))
        trims[aero] = trim_scenario(sc, dyn)
    out: dict[str, Any] = {"runs": args.runs, "rows": []}
    print(ocp_tables.sweep_lines(out)[0])
    print(ocp_tables.SWEEP_HEAD)
    sizes = args.sizes or ([100] if args.quick else [25, 50, 100, 200])
    for N in sizes:
        for name in ("hs",) if args.quick else ("hs", "radau"):
            tr = HermiteSimpson(N) if name == "hs" else Radau(max(N // 2, 2), degree=3)
            graphs = ["MX+JIT", "MX+JITad", "MX+JIT0"] + (["SX", "MX"] if N == 50 else [])
            for graph in graphs:
                for aero in ("kriging", "analytic"):
                    dyn, opts = models[aero]
                    r = {"aero": aero, **bench(dyn, sc, trims[aero], opts, tr, graph, args.runs)}
                    out["rows"].append(r)
                    print(ocp_tables.sweep_row(r), flush=True)
    out["kriging_ratios"] = ocp_tables.kriging_ratios(out["rows"])
    print()
    print("\n".join(ocp_tables.ratio_lines(out["rows"])))
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=at_least_one, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=None, help="(25 50 100 200)")
    ap.add_argument(
        "--quick", action="store_true", help="Hermite-Simpson only, N = 100 unless --sizes"
    )
    ap.add_argument(
        "--anchor-only", action="store_true", help="only the anchor block (and the profile)"
    )
    add_json_out(ap)
    return ap


def main() -> None:
    ap = parser()
    args = ap.parse_args()
    prov = start(PACKAGES)
    anchor = anchor_block(args.runs)
    print("\n".join(ocp_tables.anchor_lines(anchor)), flush=True)
    figures = {"anchor": anchor, "sweep": None if args.anchor_only else sweep(args)}
    save(args.json_out, "bench_ocp", prov, figures)


if __name__ == "__main__":
    main()
