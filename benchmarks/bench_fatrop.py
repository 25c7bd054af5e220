"""FATROP against IPOPT on the landing OCP, both in the same run (``[solver] nlp``).

1. The default OCP's cold solve, what ``landing-opt solve`` solves on the built-in default
   scenario (Hermite-Simpson N = 100, Kriging aerodynamics, MX+JIT, J only): each solver
   on its own build of the same scenario, the solves alternating, median of ``--runs``;
   problem sizes (IPOPT: the NLP; FATROP: its stage layout, ``ocp.solver.stage_layout``),
   iterations, status, J, the per-iteration split (evaluations + the solver's rest),
   ratio to IPOPT.
2. The same NLPs in the other objective modes: a weighted solve (w = 0.5) from the
   default guess, and the warm steps of ``bench_ocp.py`` from each solver's J optimum:
   an epsilon bound of 0.9 times the acceleration it flies (IPOPT: primal and dual start;
   FATROP takes no multipliers, a primal start) and a weight step w 1 -> 0.9 (primal start
   for both, ``LandingOCP.solve``).
3. The exact front (``landing-opt pareto --method exact``, ``--exact-points`` points, one
   worker; 0 skips it): wall time, points solved, statuses of the failures, iterations.
   The free-design NLPs are built and their compiled code cached first, untimed.
4. The NMPC's NLP (``ocp.guidance.nmpc``, trapezoidal N = 20, at most 25 iterations a
   sample): its cold solve from the trimmed approach, then ``--nmpc-samples`` warm
   solves along the receding horizon (each start 0.1 s down the previous plan), as the
   NMPC solves (IPOPT with multipliers, FATROP primal).

    python benchmarks/bench_fatrop.py [--runs 3] [--exact-points 10] [--nmpc-samples 20]
        [--json-out FILE]

``--json-out FILE`` writes every printed figure with the run's provenance
(``_results.provenance``); ``render_results.py`` renders it into
``docs/results/benchmarks_ocp.md``.
"""

from __future__ import annotations

import argparse
import atexit
import shutil
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ocp.landing.config import ocp_config
from ocp.landing.design import design_box_from_config
from ocp.landing.objective import Objective
from ocp.landing.recipe import LandingSetup, build_landing_ocp
from ocp.landing.solution import make_solution
from ocp.scenario import default_scenario_path, load_scenario
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ocp_tables  # noqa: E402
from _results import add_json_out, at_least_one, provenance, provenance_line, save  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)
SOLVERS = ("ipopt", "fatrop")


#: Where the scenario files of the run go (a temporary folder, removed at exit).
_FILES = Path(tempfile.mkdtemp(prefix="bench_fatrop_"))
atexit.register(shutil.rmtree, _FILES, True)


def _scenario(nlp: str):
    """The built-in default scenario with ``[solver] nlp`` (as a file: a run folder keeps
    its scenario's text)."""
    text = default_scenario_path().read_text()
    if "[solver]" in text:
        raise SystemExit("bench_fatrop: the default scenario has a [solver] table already")
    path = _FILES / f"default_{nlp}.toml"
    path.write_text(f"{text}\n[solver]\nnlp = {nlp!r}\n")
    return load_scenario(path)


def _setup(nlp: str, free_design: bool = False) -> LandingSetup:
    """The default OCP (or its free-design variant) with its compiled code ready."""
    sc = _scenario(nlp)
    cfg = ocp_config(sc)
    cfg = replace(cfg, solver=replace(cfg.solver, jit_background=False))
    if free_design:
        box = design_box_from_config(sc.raw.get("design"))
        opts = replace(cfg.options, design_lower=box.lower, design_upper=box.upper)
        cfg = replace(cfg, options=replace(opts, free_design=True))
    return build_landing_ocp(sc, config=cfg)


def _solve_row(res: list[NLPResult], ocp=None) -> dict[str, Any]:
    """Median time, iterations, statuses and the per-iteration split of solves."""
    mid = sorted(res, key=lambda r: r.solve_s)[len(res) // 2]
    split = mid.profile.per_iteration() if mid.profile is not None else {}
    ev = sum(v for k, v in split.items() if k != "rest")
    row = {
        "solve_s": statistics.median(r.solve_s for r in res),
        "solve_times_s": [r.solve_s for r in res],
        "iterations": mid.iterations,
        "objective": mid.objective,
        "max_violation": mid.max_violation,
        "eval_ms_per_it": 1e3 * ev,
        "rest_ms_per_it": 1e3 * split.get("rest", 0.0),
        "statuses": [r.status for r in res],
    }
    if ocp is not None:
        sol = make_solution(ocp, mid)
        row.update(J=sol.J, acc_max=sol.acc_max)
    return row


def _sizes(setup: LandingSetup) -> dict[str, Any]:
    nlp = setup.ocp.nlp
    out: dict[str, Any] = {"n_z": nlp.n_z, "n_g": nlp.n_g}
    if nlp.stage is not None:
        N, nx, nu, nv, ni = nlp.stage.layout.shape
        out.update(
            n_w=nlp.stage.n_w,
            n_gs=nlp.stage.n_gs,
            stages=N + 1,
            stage_state=nx + nu + nv,
            stage_control=nu + nx * ni + nx,
        )
    return out


def default_ocp(runs: int) -> dict[str, Any]:
    """Section 1 and 2: the default OCP's cold solves, alternating; the other modes."""
    setups = {s: _setup(s) for s in SOLVERS}
    for st in setups.values():
        st.ocp.solve(st.params())  # untimed: first-call set-up
    cold: dict[str, list[NLPResult]] = {s: [] for s in SOLVERS}
    for _ in range(runs):
        for s, st in setups.items():
            cold[s].append(st.ocp.solve(st.params()))
    rows = {}
    for s, st in setups.items():
        rows[s] = {
            "method": st.ocp.transcription.describe(),
            "build_s": st.ocp.nlp.build_s,
            **_sizes(st),
            **_solve_row(cold[s], st.ocp),
        }
    modes: dict[str, dict[str, Any]] = {}
    for s, st in setups.items():
        ocp, best = st.ocp, min(cold[s], key=lambda r: r.solve_s)
        eps = 0.9 * make_solution(ocp, best).acc_max
        pw = st.params(objective=Objective.weighted(0.5))
        pe = st.params(objective=Objective.bound(eps))
        p9 = st.params(objective=Objective.weighted(0.9))
        modes[s] = {
            "weighted 0.5 cold": _solve_row([ocp.solve(pw) for _ in range(runs)]),
            "eps 0.9 acc_max warm": _solve_row([ocp.solve(pe, warm=best) for _ in range(runs)]),
            "w 1 -> 0.9 warm": _solve_row([ocp.solve(p9, warm=best) for _ in range(runs)]),
        }
    for s in SOLVERS:
        rows[s]["ratio"] = rows[s]["solve_s"] / rows["ipopt"]["solve_s"]
        for name, r in modes[s].items():
            r["ratio"] = r["solve_s"] / modes["ipopt"][name]["solve_s"]
    return {"cold": rows, "modes": modes}


def exact_front(points: int) -> dict[str, Any]:
    """Section 3: ``landing-opt pareto --method exact`` per solver, one worker."""
    from moo.evaluations.run_store import RunStore
    from moo.studies.runs import run_study

    for s in SOLVERS:  # untimed: the free-design models compiled and cached
        _setup(s, free_design=True).ocp.nlp.finish_compilation()
    out: dict[str, Any] = {"points": points, "solvers": {}}
    for s in SOLVERS:
        folder = _FILES / f"exact_{s}"
        t0 = time.perf_counter()
        run_study(_scenario(s), "exact", folder, workers=1, plots=False, points=points)
        wall = time.perf_counter() - t0
        with RunStore.open(folder) as store:
            recs = store.records()
        failed = [r for r in recs if not r.success]
        out["solvers"][s] = {
            "wall_s": wall,
            "solved": sum(r.success for r in recs),
            "solves": len(recs),
            "iterations": sum(r.iterations for r in recs),
            "statuses": [r.status for r in recs],
            "failed": [f"{r.key}: {r.status}, {r.iterations} it" for r in failed],
        }
    for r in out["solvers"].values():
        r["ratio"] = r["wall_s"] / out["solvers"]["ipopt"]["wall_s"]
    return out


def nmpc(runs: int, samples: int) -> dict[str, Any]:
    """Section 4: the NMPC's NLP, cold from the trim, then warm along the horizon."""
    from ocp.guidance.flight import approach_start
    from ocp.guidance.nmpc import NMPC, NMPCSettings
    from ocp.model.dynamics import LongitudinalDynamics

    sc = load_scenario()
    ac = sc.aircraft()
    start = approach_start(sc.approach, LongitudinalDynamics(ac))
    ref = start.reference
    ip = NMPC(ac, ref, NMPCSettings()).nlp
    fat = CollocationNLP(ip.problem, ip.transcription, replace(ip.options, nlp="fatrop"))
    nlps = {"ipopt": ip, "fatrop": fat}
    p0 = np.concatenate([start.plan.states[0], [ref.delta_e0_rad, ref.throttle0], [0.0] * 4])
    p0 = np.append(p0, start.plan.states[0][0])  # x_ref
    out: dict[str, Any] = {"method": ip.transcription.describe(), "n_z": ip.n_z, "solvers": {}}
    for s, nlp in nlps.items():
        cold = [_nmpc_cold(nlp, p0) for _ in range(runs + 1)][1:]
        prev, warm = cold[-1], []
        for _ in range(samples):
            p = p0.copy()
            p[:9] = [np.interp(0.1, prev.t_points, prev.x_points[:, j]) for j in range(9)]
            prev = nlp.solve(p, prev, warm_start=True)
            warm.append(prev)
        out["solvers"][s] = {
            "cold_ms": 1e3 * statistics.median(r.solve_s for r in cold),
            "cold_iterations": cold[-1].iterations,
            "warm_median_ms": 1e3 * statistics.median(r.solve_s for r in warm),
            "warm_max_ms": 1e3 * max(r.solve_s for r in warm),
            "warm_median_iterations": statistics.median(r.iterations for r in warm),
            "statuses": [r.status for r in (*cold, *warm)],
        }
    for r in out["solvers"].values():
        r["cold_ratio"] = r["cold_ms"] / out["solvers"]["ipopt"]["cold_ms"]
        r["warm_ratio"] = r["warm_median_ms"] / out["solvers"]["ipopt"]["warm_median_ms"]
    return out


def _nmpc_cold(nlp: CollocationNLP, p0: np.ndarray) -> NLPResult:
    """The NMPC's cold solve (its constant guess at the start state)."""
    return nlp.solve(p0, Guess(np.array([0.0]), p0[None, :9], np.zeros((1, 2)), np.zeros(0)))


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=at_least_one, default=3, help="solves of each (default 3)")
    ap.add_argument(
        "--exact-points", type=int, default=10, help="points of the exact front (0: skip it)"
    )
    ap.add_argument(
        "--nmpc-samples", type=int, default=20, help="warm NMPC samples (0: skip the NMPC)"
    )
    add_json_out(ap)
    return ap


def main() -> None:
    ap = parser()
    args = ap.parse_args()
    if args.exact_points != 0 and args.exact_points < 3:
        ap.error(f"--exact-points must be 0 or at least 3, not {args.exact_points}")
    if args.nmpc_samples < 0:
        ap.error(f"--nmpc-samples must not be negative, not {args.nmpc_samples}")
    prov = provenance(PACKAGES)
    print(f"machine: {provenance_line(prov)}", flush=True)
    result: dict[str, Any] = {"runs": args.runs, "default": default_ocp(args.runs)}
    if args.exact_points:
        result["exact"] = exact_front(args.exact_points)
    if args.nmpc_samples:
        result["nmpc"] = nmpc(args.runs, args.nmpc_samples)
    print("\n".join(ocp_tables.landing_fatrop_lines(result)))
    save(args.json_out, "bench_fatrop", prov, result)


if __name__ == "__main__":
    main()
