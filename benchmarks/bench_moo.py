"""Multiobjective benchmark: hypervolume versus wall time and versus model evaluations of
OCP-NSGA-II, the epsilon-constraint sweep, the paper's plain GA and its Kriging-assisted
GA, on one small scenario (same reference point, same machine), with and without the
microburst; and the parallel speed-up of OCP-NSGA-II from 1 to 2 workers.

    python benchmarks/bench_moo.py [--out runs/bench_moo] [--figures docs/figures]
        [--json-out FILE]

Scenario (written to OUT/bench.toml): the JSBSim 737 with its analytic aerodynamics,
40 s horizon, Hermite-Simpson with 20 intervals, the KW/X1/XL microburst (KW 15 m/s,
X1 1 km, XL 3 km).  Budgets: GA methods pop 12 x 5 generations (60 evaluations), the
Kriging GA 12 LHS + 8 rounds of 6, the sweep 12 points.  The runs stay in OUT (each
comparison's ``comparison.json`` in ``OUT/wind`` and ``OUT/still``); ``--json-out FILE``
writes the printed figures (the comparisons, the speed-up runs with the statuses of their
evaluations) with the run's provenance (``_results.save``).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim", "pymoo")

SCENARIO = """
[scenario]
name = "bench: 737 analytic aero, 40 s, N=20"
[approach]
airspeed = "140 kt"
glide_slope = "3 deg"
h0 = "300 m"
duration = "40 s"
dt = "0.2 s"
[aero]
model = "analytic"
[wind]
model = "microburst"
KW = "15 m/s"
X1 = "1000 m"
XL = "3000 m"
[ocp]
intervals = 20
[moo]
pop = 12
generations = 5
kriging_infill = 6
sweep_points = 12
"""


#: The four methods of the paper's study (the full comparison: ``landing-opt compare``).
METHODS = ("ocp-nsga2", "eps-sweep", "ga-baseline", "ga-kriging")


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="runs/bench_moo")
    ap.add_argument("--figures", default=None, help="copy figures as moo_*.png here")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=1, help="seeds of the stochastic methods")
    add_json_out(ap)
    return ap


def main() -> None:
    from moo.studies.compare import run_comparison
    from moo.studies.runs import run_study
    from ocp.scenario import load_scenario

    args = parser().parse_args()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    (out / "bench.toml").write_text(SCENARIO)
    sc = load_scenario(out / "bench.toml")
    prov = provenance(PACKAGES)
    print(f"machine: {prov['cpu']}, Python {prov['python']}")
    results: dict[str, Any] = {
        "scenario": SCENARIO,
        "workers": args.workers,
        "seeds": args.seeds,
        "methods": list(METHODS),
    }
    for label, kw in (("wind", {}), ("still", {"wind_scale": 0.0})):
        t0 = time.perf_counter()
        c = run_comparison(
            sc, out / label, workers=args.workers, seeds=args.seeds, methods=METHODS, **kw
        )
        wall = time.perf_counter() - t0
        results[label] = {"wall_s": wall, **c}
        print(
            f"\n{label}: ({wall:.0f} s) reference point "
            f"(J, acc_max) = {tuple(c['reference_point'])}"
        )
        print(
            f"{'method':<12}{'HV':>8}{'IGD':>8}{'evals':>7}{'failed':>7}{'wall_s':>8}"
            f"{'n_pareto':>9}"
        )
        for m, d in c["methods"].items():
            igd = "-" if d["igd"] is None else f"{d['igd']:.4f}"  # None: no feasible point
            print(
                f"{m:<12}{d['hypervolume']:>8.4f}{igd:>8}{d['evaluations']:>7.0f}"
                f"{d['failed']:>7.0f}{d['wall_s']:>8.1f}{d['n_pareto']:>9.0f}"
            )
    speed, runs = {}, {}
    for w in (1, 2):
        s = run_study(sc, "ocp-nsga2", out / f"speedup_{w}", workers=w, plots=False, generations=3)
        speed[w] = s["wall_s"]
        runs[str(w)] = {
            "evaluations": s["evaluations_new"],
            "wall_s": s["wall_s"],
            "statuses": status_counts(s.records),
        }
    print(
        f"\nOCP-NSGA-II, 36 evaluations: 1 worker {speed[1]:.1f} s, 2 workers "
        f"{speed[2]:.1f} s, speed-up {speed[1] / speed[2]:.2f}"
    )
    results["speedup"] = {"workers": runs, "speed_up": speed[1] / speed[2]}
    save(args.json_out, "bench_moo", prov, results)
    if args.figures:
        fig = Path(args.figures)
        fig.mkdir(parents=True, exist_ok=True)
        for label in ("wind", "still"):
            for name in ("fronts", "hv_evaluations", "hv_wall_time"):
                shutil.copy(out / label / f"{name}.png", fig / f"moo_{name}_{label}.png")
        seed0 = out / "wind" / "ocp-nsga2" / "seed-0"
        shutil.copy(seed0 / "parallel.png", fig / "moo_parallel_wind.png")
        for m in ("ocp-nsga2", "ga-kriging"):
            src = out / "wind" / m / "seed-0" / "sensitivity.png"
            if src.exists():
                shutil.copy(src, fig / f"moo_sensitivity_{m}.png")


if __name__ == "__main__":
    main()
