"""NSGA-II's warm starts against cold starts, on the same solves of one ocp-nsga2 run.

    python benchmarks/bench_warm_policy.py [--run RUN] [--limit N] [--json-out FILE]

Each OCP evaluation of ``ocp-nsga2`` starts from the stored solution of the nearest design
evaluated before it (``moo.methods.nsga2``; a weight step keeps only the primal point,
``ocp.landing.problem.LandingOCP.solve``) and falls back to the default guess when that
start fails or passes ``WARM_MAX_ITER`` iterations (``ocp.landing.warm_start``).  This
script re-solves every evaluation of one run both ways with the parameters the run gave
it (its design, its weight, the anchors' normalizations): warm from the very solution the
run started it from, and cold from the default guess.  It prints per policy the IPOPT
iterations (machine-independent), the solves that converged, the warm starts abandoned,
the solve wall time (median, and the total as a ratio to the cold total measured in the
same run) and how often the two reach different optima (relative objective difference
above 1e-4).

Without ``--run`` it first runs the main job's NSGA-II (the built-in default scenario, the
``[moo]`` settings, no exact front) into a temporary folder.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.problems import OCPEvaluator
from moo.evaluations.run_store import RunStore
from moo.methods.anchors import ANCHOR_KEYS, Anchors
from moo.studies.runs import run_study
from moo.studies.settings import load_settings, problem_spec
from ocp.landing.warm_start import WARM_MAX_ITER, solve_warm_or_cold
from ocp.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, save, start  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("pymoo",)
#: Relative difference of the NLP objectives above which two solves reached different optima.
SAME_OPTIMUM_RTOL = 1e-4


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--run", type=Path, default=None, help="an ocp-nsga2 run folder")
    ap.add_argument(
        "--limit", type=at_least_one, default=None, help="re-solve the first N evaluations"
    )
    add_json_out(ap)
    return ap


def _main_job_run(folder: Path) -> Path:
    """The main job's NSGA-II on the default scenario, written to ``folder/run``."""
    out = folder / "run"
    run_study(load_scenario(None), "ocp-nsga2", out, workers=1, plots=False, exact_front=False)
    return out


def replay(run: Path, limit: int | None) -> list[dict[str, Any]]:
    """Both solves of every warm-started evaluation of ``run`` (the anchors aside)."""
    settings = load_settings(run)
    ev = OCPEvaluator(problem_spec(settings))
    with RunStore.open(run, read_only=True) as store:
        recs = store.records()
        by_key = {r.key: r for r in recs}
        a = [by_key.get(k) for k in ANCHOR_KEYS]
        anchors = Anchors(a[0].J, a[0].acc_max, a[1].acc_max, a[2].J) if all(a) else None
        todo = [r for r in recs if r.key not in ANCHOR_KEYS and r.warm_key is not None]
        warm_of = {r.key: store.warm_data(r.warm_key) for r in todo[:limit]}
    rows = []
    for r in todo[:limit]:
        J_ref, acc_ref = (anchors.J_range, anchors.acc_range) if anchors else (None, None)
        p = ev.params(np.asarray(r.x, float), None, J_ref, acc_ref)
        warm = ev._warm_start(warm_of[r.key], p) if warm_of[r.key] is not None else None
        t0 = time.perf_counter()
        ws = solve_warm_or_cold(ev.ocp, p, warm, WARM_MAX_ITER)
        t_warm = time.perf_counter() - t0
        t0 = time.perf_counter()
        cold = ev.ocp.solve(p)
        t_cold = time.perf_counter() - t0
        res = ws.result
        warm_its = int(res.iterations) + int(ws.lost_iterations)
        same = (
            res.success
            and cold.success
            and abs(res.objective - cold.objective)
            <= SAME_OPTIMUM_RTOL * max(abs(cold.objective), 1e-12)
        )
        rows.append(
            {
                "key": r.key,
                "warm": {
                    "iterations": warm_its,
                    "success": bool(res.success),
                    "status": res.status,
                    "abandoned": ws.abandoned is not None,
                    "wall_s": t_warm,
                    "objective": float(res.objective),
                },
                "cold": {
                    "iterations": int(cold.iterations),
                    "success": bool(cold.success),
                    "status": cold.status,
                    "wall_s": t_cold,
                    "objective": float(cold.objective),
                },
                "same_optimum": bool(same),
                "warm_better": bool(
                    res.success and cold.success and res.objective < cold.objective and not same
                ),
            }
        )
    return rows


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The per-policy totals of :func:`replay`'s rows."""
    out: dict[str, Any] = {"solves": len(rows)}
    for policy in ("warm", "cold"):
        s = [row[policy] for row in rows]
        out[policy] = {
            "iterations": sum(x["iterations"] for x in s),
            "converged": sum(x["success"] for x in s),
            "wall_s_total": sum(x["wall_s"] for x in s),
            "wall_s_median": statistics.median(x["wall_s"] for x in s) if s else None,
            "statuses": dict(Counter(x["status"] for x in s)),
        }
    out["warm"]["abandoned"] = sum(row["warm"]["abandoned"] for row in rows)
    cold_its, cold_wall = out["cold"]["iterations"], out["cold"]["wall_s_total"]
    out["iterations_warm_per_cold"] = out["warm"]["iterations"] / cold_its if cold_its else None
    out["wall_warm_per_cold"] = out["warm"]["wall_s_total"] / cold_wall if cold_wall else None
    both = [row for row in rows if row["warm"]["success"] and row["cold"]["success"]]
    out["both_converged"] = len(both)
    out["same_optimum"] = sum(row["same_optimum"] for row in both)
    out["warm_lower_objective"] = sum(row["warm_better"] for row in both)
    out["cold_lower_objective"] = len(both) - out["same_optimum"] - out["warm_lower_objective"]
    return out


def table(result: dict[str, Any]) -> list[str]:
    """The Markdown table of a run's two policies (the same solves, warm and cold)."""
    cold = result["cold"]
    lines = [
        "| start | IPOPT iterations | / cold | converged | warm starts abandoned "
        "| median solve s | total time / cold |",
        "|---|---|---|---|---|---|---|",
    ]
    for policy in ("warm", "cold"):
        s = result[policy]
        lines.append(
            f"| {policy} | {s['iterations']} | {s['iterations'] / cold['iterations']:.2f}x "
            f"| {s['converged']} of {result['solves']} | {s.get('abandoned', '-')} "
            f"| {s['wall_s_median']:.2f} | {s['wall_s_total'] / cold['wall_s_total']:.2f}x |"
        )
    lines += [
        "",
        f"Both converged in {result['both_converged']}: the same optimum (objectives within "
        f"{SAME_OPTIMUM_RTOL:g} relative) in {result['same_optimum']}, the warm start lower "
        f"in {result['warm_lower_objective']}, the cold start lower in "
        f"{result['cold_lower_objective']}.",
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = parser().parse_args(argv)
    prov = start(PACKAGES, None if argv is None else ["benchmarks/bench_warm_policy.py", *argv])
    with tempfile.TemporaryDirectory() as tmp:
        run = args.run if args.run is not None else _main_job_run(Path(tmp))
        rows = replay(run, args.limit)
        summary = summarize(rows)
        source = str(args.run) if args.run is not None else "the main job's NSGA-II"
    print(f"{summary['solves']} evaluations of {source}, each solved warm (as the run) and cold")
    print("policy  iterations  converged  abandoned  median solve s  total / cold")
    for policy in ("warm", "cold"):
        s = summary[policy]
        ratio = s["wall_s_total"] / summary["cold"]["wall_s_total"]
        print(
            f"{policy:6s}  {s['iterations']:10d}  {s['converged']:9d}  "
            f"{s.get('abandoned', 0):9d}  {s['wall_s_median']:14.3f}  {ratio:11.2f}x"
        )
    print(
        f"iterations warm / cold: {summary['iterations_warm_per_cold']:.2f}x; both converged "
        f"{summary['both_converged']}: same optimum {summary['same_optimum']}, warm lower "
        f"{summary['warm_lower_objective']}, cold lower {summary['cold_lower_objective']}"
    )
    save(args.json_out, "bench_warm_policy", prov, {"source": source, **summary, "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
