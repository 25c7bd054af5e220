"""Throughput of the survivability atlas: 1 against 2 local workers on the same grid.

Run::

    python benchmarks/bench_atlas.py [--grid "KW=5:25:9,X1=0:3000:4,XL=1000:6000:2"]
        [--runs 3] [--workers 1 2] [--boundary] [--pareto] [--scenario FILE]
        [--save-points FILE] [--json-out FILE]

For each worker count, ``--runs`` fresh atlases of the default scenario (737, Kriging
aerodynamics, Hermite-Simpson N = 100; or ``--scenario``, e.g. a coarser ``[ocp]
intervals`` for a survey) over the grid, without the boundary NLP unless
``--boundary``; prints the median wall time, solves per second (this run's new solves
over the solving wall time, worker start-up and NLP build included), the speed-up
against the first worker count and the time 1000 solves would take at that rate.
``--save-points``: the last atlas's points as JSON (to compare meshes point by point).
``--json-out FILE``: every printed figure, each atlas's and study's solve statuses and
the run's provenance (``_results.save``).
Anchor of the same run: one cold solve of the default landing OCP (median of 3).
Targets: 2 workers at least 1.7x the throughput of 1; 1000 solves in at most
5 min on 2 cores.

``--pareto``: also the default Pareto study (``landing-opt pareto``'s defaults: OCP-NSGA-II
on the default scenario) on the same executors, once per worker count: its wall time and
speed-up (the generational barrier stays: NSGA-II needs a whole generation before the
next; within a generation the tasks are streamed to the persistent workers).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from moo.studies.atlas import run_atlas
from ocp.landing.recipe import build_landing_ocp
from ocp.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)
#: The figures of one atlas recorded for each run (``AtlasResult.to_json``).
ATLAS_FIGURES = (
    "wall_s",
    "solves_per_s",
    "solves",
    "solves_new",
    "failed",
    "skipped",
    "infeasible",
    "solver_failed",
    "survivable_fraction",
)


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--grid", default="KW=5:25:9,X1=0:3000:4,XL=1000:6000:2")
    ap.add_argument("--runs", type=at_least_one, default=3)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--boundary", action="store_true", help="include the boundary NLP")
    ap.add_argument("--pareto", action="store_true", help="also the default Pareto study")
    ap.add_argument("--scenario", default=None, help="scenario TOML (default: built-in)")
    ap.add_argument("--save-points", default=None, help="write the last atlas's points")
    add_json_out(ap)
    return ap


def main() -> None:
    args = parser().parse_args()
    sc = load_scenario(args.scenario)
    setup = build_landing_ocp(sc)
    cold, cold_status = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        cold_status.append(setup.solve().status)
        cold.append(time.perf_counter() - t0)
    prov = provenance(PACKAGES)
    print(f"machine: {prov['cpu']}; grid {args.grid}; scenario {args.scenario or 'default'}")
    print(
        "anchor: cold solve of the default landing OCP, median of 3: "
        f"{statistics.median(cold):.2f} s; machine anchor (a fixed CasADi workload, "
        f"benchmarks/_machine.py): {prov['machine_anchor_ms']:.1f} ms"
    )
    figures: dict[str, Any] = {
        "grid": args.grid,
        "scenario": args.scenario,
        "boundary": args.boundary,
        "runs": args.runs,
        "cold_solve": {
            "solve_s": statistics.median(cold),
            "times_s": cold,
            "statuses": cold_status,
        },
        "atlas": [],
        "pareto": [] if args.pareto else None,
    }
    print(
        f"{'workers':>7}{'points':>8}{'wall_s':>9}{'solves/s':>10}{'speed-up':>10}"
        f"{'1000 solves':>13}"
    )
    base = None
    for w in args.workers:
        walls, rates, runs = [], [], []
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory() as tmp:
                res = run_atlas(
                    sc, Path(tmp) / "run", grid=args.grid, workers=w, with_boundary=args.boundary
                )
            j = res.to_json()
            if args.save_points:
                pts = [p.to_json() for p in res.points]
                Path(args.save_points).write_text(json.dumps(pts, indent=1))
            walls.append(j["wall_s"])
            rates.append(j["solves_per_s"])
            runs.append({k: j[k] for k in ATLAS_FIGURES} | {"statuses": status_counts(res.points)})
        rate = statistics.median(rates)
        base = base or rate
        figures["atlas"].append(
            {
                "workers": w,
                "points": j["points"],
                "wall_s": statistics.median(walls),
                "solves_per_s": rate,
                "speed_up": rate / base,
                "min_per_1000_solves": 1000.0 / rate / 60.0,
                "runs": runs,
            }
        )
        print(
            f"{w:7d}{j['points']:8d}{statistics.median(walls):9.1f}{rate:10.2f}"
            f"{rate / base:10.2f}{1000.0 / rate / 60.0:11.1f} min",
            flush=True,
        )
    if args.pareto:
        from moo.studies.runs import run_study

        print(f"\n{'pareto':>7}{'evals':>8}{'wall_s':>9}{'evals/s':>10}{'speed-up':>10}  hv")
        base = None
        for w in args.workers:
            with tempfile.TemporaryDirectory() as tmp:
                s = run_study(sc, "ocp-nsga2", Path(tmp) / "run", workers=w, plots=False)
            rate = s["evaluations_new"] / s["wall_s"]
            base = base or rate
            figures["pareto"].append(
                {
                    "workers": w,
                    "evaluations": s["evaluations_new"],
                    "wall_s": s["wall_s"],
                    "evaluations_per_s": rate,
                    "speed_up": rate / base,
                    "hypervolume": s["hypervolume"],
                    "failed": s["failed"],
                    "statuses": status_counts(s.records),
                }
            )
            print(
                f"{w:7d}{s['evaluations_new']:8d}{s['wall_s']:9.1f}{rate:10.2f}"
                f"{rate / base:10.2f}  {s['hypervolume']:.4f}",
                flush=True,
            )
    save(args.json_out, "bench_atlas", prov, figures)


if __name__ == "__main__":
    main()
