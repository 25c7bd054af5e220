"""Landing-OCP benchmark: build time, solve time (median of runs) and IPOPT iterations for
N = 25, 50, 100, 200, Hermite-Simpson vs Radau, Kriging vs analytic (symbolic JSBSim)
aerodynamics, MX+JIT vs SX vs plain MX graphs (MX+JIT: IPOPT's Jacobian and Hessian
assembled from the compiled point derivatives, ``ocp.solver.structured``; MX+JITad:
CasADi's AD of the whole graph instead; MX+JIT0: that with the model compiled, its
derivatives not), and warm re-solves for a changed weight and
for an epsilon step.  Default scenario: JSBSim 737 through the KW/X1/XL microburst, 60 s.

    python benchmarks/bench_ocp.py [--runs 3] [--sizes 25 50 100 200] [--quick] [--anchor-only]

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

The JIT rows reuse the on-disk object cache (``ocp.solver.jit_cache``): their build time is the
cached build; the first build of a new model compiles for 10-30 s more.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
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
from _machine import cpu_model  # noqa: E402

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


def commit() -> str:
    """The checked-out commit of this tree (short hash, ``+`` when it has local changes)."""
    here = Path(__file__).resolve().parent
    try:
        h = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return h + ("+" if dirty else "")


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
        "iters": res.iterations,
        "status": statuses([first, *cold, *warm_w, *warm_e]),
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


def statuses(results) -> str:
    """Every solve's IPOPT status, counted (``"Solve_Succeeded x10"``)."""
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    return ", ".join(f"{k} x{n}" for k, n in counts.items())


def profile_line(prof: SolveProfile) -> str:
    """The per-iteration split of one solve (IPOPT's wall timers), ms an iteration."""
    per = prof.per_iteration()
    names = {
        "objective": "f",
        "constraints": "g",
        "gradient": "grad f",
        "jacobian": "jac g",
        "hessian": "hess L",
        "rest": "linear solver + rest",
    }
    parts = ", ".join(f"{names[k]} {1e3 * v:.2f}" for k, v in per.items())
    return f"{1e3 * prof.wall.total / max(prof.iterations, 1):.2f} ms/iter = {parts}"


def anchor_block(runs: int) -> None:
    """Anchor, the project's solve of the same NLP and the default landing OCP, timed
    alternately in this run; ratios of medians to the anchor."""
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
    r0 = status_a[0]
    print(
        f"anchor: windshear radau3(N=200) plain CasADi, n_w {a['n_w']}: "
        f"{med_a:.4f} s, {r0['iterations']} it, h_min {r0['h_min_ft']:.5f} ft; "
        + ", ".join(f"{s['status']}" for s in status_a)
    )
    for g, res in t_proj.items():
        med = statistics.median(x.solve_s for x in res)
        print(
            f"  project, same NLP, {g:<3}: {med:.4f} s = {med / med_a:.2f}x anchor, "
            f"{res[0].iterations} it, h_min {res[0].v[0]:.5f} ft; {statuses(res)}"
        )
    med = statistics.median(x.solve_s for x in cold)
    print(
        f"  default landing OCP cold ({ocp.transcription.describe()}, n_w {ocp.nlp.n_z}): "
        f"{med:.4f} s = {med / med_a:.2f}x anchor, {cold[0].iterations} it; {statuses(cold)}"
    )
    mid = sorted(cold, key=lambda x: x.solve_s)[len(cold) // 2]
    print(f"  default OCP cold profile: {profile_line(mid.profile)}")
    a_prof = SolveProfile.from_stats(a["solver"].stats())  # its last solve
    print(f"  anchor profile:           {profile_line(a_prof)}")
    for frac in (0.99, 0.9):
        eps = frac / 0.9 * eps_step(ocp, mid)
        pe = setup.params(objective=Objective.bound(eps))
        warm = [ocp.solve(pe, warm=mid) for _ in range(runs)]
        med_w = statistics.median(x.solve_s for x in warm)
        print(
            f"  warm from it, eps = {frac} acc_max = {eps:.3f} m/s^2: {med_w:.4f} s = "
            f"{med_w / med_a:.2f}x anchor, {warm[0].iterations} it; {statuses(warm)}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=None, help="(25 50 100 200)")
    ap.add_argument(
        "--quick", action="store_true", help="Hermite-Simpson only, N = 100 unless --sizes"
    )
    ap.add_argument(
        "--anchor-only", action="store_true", help="only the anchor block (and the profile)"
    )
    args = ap.parse_args()
    print(
        f"machine: {cpu_model()}, {platform.python_version()}, casadi {ca.__version__}; "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit {commit()}"
    )
    anchor_block(args.runs)
    if args.anchor_only:
        return
    sc = load_scenario()
    trims = {}
    models = {}
    for aero in ("kriging", "analytic"):
        ac = sc.aircraft() if aero == "kriging" else sc.base_aircraft()
        dyn = LongitudinalDynamics(ac, wind=sc.wind())
        models[aero] = (dyn, with_aero_box(LandingOptions(), ac))
        trims[aero] = trim_scenario(sc, dyn)
    print(
        "scenario: default (JSBSim 737, microburst KW = 15 m/s), 60 s horizon; "
        f"median of {args.runs} solves; warm: w 1 -> 0.9 and eps = 0.9 acc_max of the J optimum"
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
