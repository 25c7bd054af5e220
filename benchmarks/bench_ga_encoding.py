"""Which control encoding for ``ga-control``?  Hypervolume of NSGA-II over the design and
the elevator/throttle knots, for each encoding (``values``, ``increments``) and knot count,
same scenario, seeds and budget (simulations, not wall time).

    python benchmarks/bench_ga_encoding.py [--seeds 2] [--pop 100] [--generations 50]
        [--knots 8,16] [--encodings values,increments] [--out DIR] [--json-out FILE]

Prints, per variant, the median and range over the seeds of the normalized hypervolume
(the runs' own, on the ruler), the feasible fraction of the evaluations and the wall time.
``--json-out FILE``: those figures per seed, with each run's evaluation statuses and the
run's provenance (``_results.save``); ``render_results.py`` renders its table
(:func:`encoding_table`) into ``docs/reference/ga_simulation.md``.
"""

from __future__ import annotations

import argparse
import platform
import shutil
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim", "pymoo")
#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/bench_ga_encoding.json"


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--knots", default="8,16")
    ap.add_argument("--encodings", default="values,increments")
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--out", default="runs/bench_ga_encoding")
    add_json_out(ap)
    return ap


def main() -> None:
    from moo.studies.runs import run_study
    from ocp.scenario import load_scenario

    args = parser().parse_args()
    sc = load_scenario(args.scenario)
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    prov = provenance(PACKAGES)
    print(
        f"# ga-control encodings: scenario {sc.name}, pop {args.pop} x {args.generations} "
        f"generations, {args.seeds} seeds; {platform.node()}, {prov['cpu']}, "
        f"{prov['cores']} cores"
    )
    figures: dict[str, Any] = {
        "scenario": sc.name,
        "pop": args.pop,
        "generations": args.generations,
        "seeds": args.seeds,
        "variants": [],
    }
    print(
        f"{'encoding':<12}{'knots':>6}{'HV median':>11}{'HV range':>20}"
        f"{'feasible':>10}{'wall_s':>8}"
    )
    for enc in args.encodings.split(","):
        for k in (int(v) for v in args.knots.split(",")):
            hv, feas, wall, statuses = [], [], [], []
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
                statuses.append(status_counts(s.records))
            print(
                f"{enc:<12}{k:>6}{statistics.median(hv):>11.4f}"
                f"{f'[{min(hv):.4f}, {max(hv):.4f}]':>20}{statistics.median(feas):>10.2f}"
                f"{statistics.median(wall):>8.1f}",
                flush=True,
            )
            figures["variants"].append(
                {
                    "encoding": enc,
                    "knots": k,
                    "hypervolume_median": statistics.median(hv),
                    "hypervolume_range": [min(hv), max(hv)],
                    "feasible_median": statistics.median(feas),
                    "wall_s_median": statistics.median(wall),
                    "hypervolume": hv,
                    "feasible": feas,
                    "wall_s": wall,
                    "statuses": statuses,
                }
            )
    save(args.json_out, "bench_ga_encoding", prov, figures)


def encoding_table(result: dict[str, Any]) -> list[str]:
    """Per encoding and knot count: the normalized hypervolume (median [range] over the
    seeds) and the median feasible fraction of the evaluations (a Markdown table)."""
    lines = [
        f"Population {result['pop']} x {result['generations']} generations, "
        f"{result['seeds']} seeds, scenario {result['scenario']}:",
        "",
        "| encoding | knots | hypervolume | feasible evaluations |",
        "| --- | --- | --- | --- |",
    ]
    for v in result["variants"]:
        lo, hi = v["hypervolume_range"]
        lines.append(
            f"| {v['encoding']} | {v['knots']} | {v['hypervolume_median']:.3f} "
            f"[{lo:.3f}, {hi:.3f}] | {100 * v['feasible_median']:.0f} % |"
        )
    return lines


def _with_moo(scenario, keys: dict):  # noqa: ANN001, ANN202
    """The scenario with ``keys`` added to its ``[moo]`` table."""
    from ocp.scenario import scenario_from_dict

    doc = dict(scenario.raw)
    doc["moo"] = {**dict(doc.get("moo") or {}), **keys}
    return scenario_from_dict(doc, source=scenario.source)


if __name__ == "__main__":
    main()
