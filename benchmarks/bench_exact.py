"""Exact front benchmark: ``landing-opt pareto --method exact --points N`` on the default
scenario (JSBSim 737, Kriging database, KW/X1/XL microburst, Hermite-Simpson N = 100),
with 1 and 2 workers, warm caches (the database and the compiled model are built by a
first, untimed run).  Prints wall time, points solved, IPOPT iterations per point, and,
as the named anchor measured in the same run, one cold solve of the fixed-design OCP.

    python benchmarks/bench_exact.py [--points 50] [--repeat 1] [--starts 1] [--out DIR]
        [--json-out FILE]

Target: 50 points, at least 45 solved, under 10 s on 2 cores.  ``--json-out FILE``: every
printed figure, the statuses of every run's solves and the run's provenance
(``_results.save``).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)


def _one(scenario, out: Path, workers: int, points: int, starts: int) -> dict:
    from moo.evaluations.run_store import RunStore
    from moo.studies.runs import run_study

    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    s = run_study(
        scenario, "exact", out, workers=workers, plots=False, points=points, exact_starts=starts
    )
    wall = time.perf_counter() - t0
    with RunStore.open(out) as st:
        recs = st.records()
    its = [r.iterations for r in recs if r.success]
    eps_t = [r.time_s for r in recs if r.key.startswith("eps-")]
    return {
        "workers": workers,
        "wall_s": wall,
        "solved": sum(r.success for r in recs),
        "points": len(recs),
        "n_pareto": s["n_pareto"],
        "median_iterations": statistics.median(its) if its else None,
        "median_eps_point_s": statistics.median(eps_t) if eps_t else None,
        "ends_s": sum(r.time_s for r in recs if r.key.startswith("end-")),
        "statuses": status_counts(recs),
    }


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--starts", type=int, default=1)
    ap.add_argument("--out", default="runs/bench_exact")
    add_json_out(ap)
    return ap


def main() -> None:
    from ocp.landing.objective import Objective
    from ocp.landing.recipe import build_landing_ocp
    from ocp.scenario import load_scenario

    a = parser().parse_args()
    scenario = load_scenario(None)
    out = Path(a.out)
    setup = build_landing_ocp(scenario)  # warms the database and the compiled model
    t0 = time.perf_counter()
    anchor = setup.ocp.solve(setup.params(objective=Objective.j_only()))
    anchor_s = time.perf_counter() - t0
    _one(scenario, out / "warmup", 1, 3, 1)  # builds the free-design NLP's code once
    rows = []
    for workers in (1, 2):
        for k in range(a.repeat):
            rows.append(_one(scenario, out / f"w{workers}-{k}", workers, a.points, a.starts))
    prov = provenance(PACKAGES)
    print(f"machine: {prov['cpu']}, {prov['cores']} cores, Python {prov['python']}")
    print(
        f"problem: default scenario, {a.points} points, {a.starts} start(s) per end, "
        f"N = {setup.ocp.transcription.n_intervals}, {setup.ocp.nlp.n_z} NLP variables"
    )
    print(
        f"anchor: one cold fixed-design J-only solve {anchor_s:.2f} s, "
        f"{anchor.iterations} iterations ({anchor_s / max(anchor.iterations, 1) * 1e3:.1f} "
        "ms/iteration)"
    )
    figures: dict[str, Any] = {
        "points": a.points,
        "starts": a.starts,
        "repeat": a.repeat,
        "intervals": setup.ocp.transcription.n_intervals,
        "n_variables": setup.ocp.nlp.n_z,
        "anchor": {
            "solve_s": anchor_s,
            "iterations": anchor.iterations,
            "ms_per_iteration": anchor_s / max(anchor.iterations, 1) * 1e3,
            "status": anchor.status,
        },
        "workers": [],
        "runs": rows,
    }
    for workers in (1, 2):
        rs = [r for r in rows if r["workers"] == workers]
        wall = statistics.median(r["wall_s"] for r in rs)
        r0 = rs[0]
        figures["workers"].append(
            {"workers": workers, "median_wall_s": wall, "anchor_solves": wall / anchor_s}
        )
        print(
            f"{workers} worker(s): median wall {wall:.1f} s over {len(rs)} run(s) "
            f"({wall / anchor_s:.1f} anchor solves); solved {r0['solved']}/{r0['points']}, "
            f"{r0['n_pareto']} non-dominated, median {r0['median_iterations']} iterations "
            f"and {r0['median_eps_point_s']:.2f} s per eps point, ends {r0['ends_s']:.1f} s"
        )
    print(json.dumps({"anchor_solve_s": anchor_s, "runs": rows}))
    save(a.json_out, "bench_exact", prov, figures)


if __name__ == "__main__":
    main()
