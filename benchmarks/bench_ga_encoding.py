"""Which control encoding for ``ga-control``?  Hypervolume of NSGA-II over the design and
the elevator/throttle knots, for each encoding (``values``, ``increments``) and knot count,
same scenario, seeds and budget (simulations, not wall time).

    python benchmarks/bench_ga_encoding.py [--seeds 2] [--pop 100] [--generations 50]
        [--knots 8,16] [--encodings values,increments] [--out DIR]

Prints, per variant, the median and range over the seeds of the normalized hypervolume
(the runs' own, on the ruler), the feasible fraction of the evaluations and the wall time.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model  # noqa: E402


def main() -> None:
    from moo.studies.runs import run_study
    from ocp.scenario import load_scenario

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--knots", default="8,16")
    ap.add_argument("--encodings", default="values,increments")
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--out", default="runs/bench_ga_encoding")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    print(
        f"# ga-control encodings: scenario {sc.name}, pop {args.pop} x {args.generations} "
        f"generations, {args.seeds} seeds; {platform.node()}, {cpu_model()}, "
        f"{os.cpu_count()} cores"
    )
    print(
        f"{'encoding':<12}{'knots':>6}{'HV median':>11}{'HV range':>20}"
        f"{'feasible':>10}{'wall_s':>8}"
    )
    for enc in args.encodings.split(","):
        for k in (int(v) for v in args.knots.split(",")):
            hv, feas, wall = [], [], []
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                s = run_study(
                    _with_moo(sc, {"ga_knots": k}),
                    "ga-control",
                    out / f"{enc}-{k}-s{seed}",
                    plots=False,
                    pop=args.pop,
                    generations=args.generations,
                    seed=seed,
                    ga_encoding=enc,
                )
                wall.append(time.perf_counter() - t0)
                hv.append(s["hypervolume"])
                feas.append(1.0 - s["failed"] / s["evaluations_total"])
            print(
                f"{enc:<12}{k:>6}{statistics.median(hv):>11.4f}"
                f"{f'[{min(hv):.4f}, {max(hv):.4f}]':>20}{statistics.median(feas):>10.2f}"
                f"{statistics.median(wall):>8.1f}",
                flush=True,
            )


def _with_moo(scenario, keys: dict):  # noqa: ANN001, ANN202
    """The scenario with ``keys`` added to its ``[moo]`` table."""
    from ocp.scenario import scenario_from_dict

    doc = dict(scenario.raw)
    doc["moo"] = {**dict(doc.get("moo") or {}), **keys}
    return scenario_from_dict(doc, source=scenario.source)


if __name__ == "__main__":
    main()
