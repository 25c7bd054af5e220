"""Throughput of the survivability atlas: 1 against 2 local workers on the same grid.

Run::

    python benchmarks/bench_atlas.py [--grid "KW=5:25:9,X1=0:3000:4,XL=1000:6000:2"]
        [--runs 3] [--workers 1 2] [--boundary] [--pareto] [--scenario FILE]
        [--save-points FILE]

For each worker count, ``--runs`` fresh atlases of the default scenario (737, Kriging
aerodynamics, Hermite-Simpson N = 100; or ``--scenario``, e.g. a coarser ``[ocp]
intervals`` for a survey) over the grid, without the boundary NLP unless
``--boundary``; prints the median wall time, solves per second (this run's new solves
over the solving wall time, worker start-up and NLP build included), the speed-up
against the first worker count and the time 1000 solves would take at that rate.
``--save-points``: the last atlas's points as JSON (to compare meshes point by point).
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

from moo.studies.atlas import run_atlas
from ocp.landing.recipe import build_landing_ocp
from ocp.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model, machine_anchor_ms  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--grid", default="KW=5:25:9,X1=0:3000:4,XL=1000:6000:2")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--boundary", action="store_true", help="include the boundary NLP")
    ap.add_argument("--pareto", action="store_true", help="also the default Pareto study")
    ap.add_argument("--scenario", default=None, help="scenario TOML (default: built-in)")
    ap.add_argument("--save-points", default=None, help="write the last atlas's points")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    setup = build_landing_ocp(sc)
    cold = []
    for _ in range(3):
        t0 = time.perf_counter()
        setup.solve()
        cold.append(time.perf_counter() - t0)
    print(f"machine: {cpu_model()}; grid {args.grid}; scenario {args.scenario or 'default'}")
    print(
        "anchor: cold solve of the default landing OCP, median of 3: "
        f"{statistics.median(cold):.2f} s; machine anchor (a fixed CasADi workload, "
        f"benchmarks/_machine.py): {machine_anchor_ms():.1f} ms"
    )
    print(
        f"{'workers':>7}{'points':>8}{'wall_s':>9}{'solves/s':>10}{'speed-up':>10}"
        f"{'1000 solves':>13}"
    )
    base = None
    for w in args.workers:
        walls, rates = [], []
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
        rate = statistics.median(rates)
        base = base or rate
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
            print(
                f"{w:7d}{s['evaluations_new']:8d}{s['wall_s']:9.1f}{rate:10.2f}"
                f"{rate / base:10.2f}  {s['hypervolume']:.4f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
