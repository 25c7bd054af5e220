"""Which fifth NSGA-II variable, the weight ``w`` (normalized by the anchors) or the
acceleration bound ``eps``?  Hypervolume against model evaluations of ``ocp-nsga2`` with
``[moo] fifth = "w"`` and ``"eps"``, same scenario, seeds and budget.

    python benchmarks/bench_fifth.py [--seeds 3] [--pop 12] [--generations 4] [--out DIR]
        [--json-out FILE]

Hypervolume in the anchors' linear normalization: ``((J - J_utopia) / J_range,
(acc - acc_utopia) / acc_range)`` with the reference point (1.1, 1.1), so both variants
are measured in the same box (the anchors are the same solves in both).  Prints the
median and range over seeds at a quarter, half and all of the budget.  ``--json-out
FILE``: those figures, every run's hypervolume curve, wall time and evaluation statuses,
with the run's provenance (``_results.save``).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim", "pymoo")


def _hv_curve(recs, anchors) -> tuple[list[int], list[float]]:
    from moo.metrics.fronts import hypervolume_2d

    a = anchors
    J_range = a["J_nadir"] - a["J_utopia"]
    acc_range = a["acc_nadir"] - a["acc_utopia"]
    rows = sorted((r for r in recs if not r.key.startswith("anchor")), key=lambda r: r.key)
    F = np.array([r.objectives if r.success else (np.nan, np.nan) for r in rows], float)
    Z = np.column_stack(
        [(F[:, 0] - a["J_utopia"]) / J_range, (F[:, 1] - a["acc_utopia"]) / acc_range]
    )
    counts = list(range(1, len(rows) + 1))
    hv = []
    for k in counts:
        z = Z[:k]
        z = z[np.all(np.isfinite(z), axis=1)]
        hv.append(hypervolume_2d(z, (1.1, 1.1)) if z.size else 0.0)
    return counts, hv


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--pop", type=int, default=12)
    ap.add_argument("--generations", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="runs/bench_fifth")
    add_json_out(ap)
    return ap


def main() -> None:
    from moo.evaluations.run_store import RunStore
    from moo.studies.runs import run_study
    from ocp.scenario import load_scenario, scenario_from_dict

    a = parser().parse_args()
    base = load_scenario(None)
    out = Path(a.out)
    curves: dict[str, list[list[float]]] = {"w": [], "eps": []}
    walls: dict[str, list[float]] = {"w": [], "eps": []}
    statuses: dict[str, list[dict[str, int]]] = {"w": [], "eps": []}
    for seed in range(a.first_seed, a.first_seed + a.seeds):
        for fifth in ("w", "eps"):
            doc = dict(base.raw)
            doc["moo"] = {**doc.get("moo", {}), "fifth": fifth, "exact_front": False}
            sc = scenario_from_dict(doc, source=base.source)
            folder = out / f"{fifth}-seed{seed}"
            shutil.rmtree(folder, ignore_errors=True)
            t0 = time.perf_counter()
            s = run_study(
                sc,
                "ocp-nsga2",
                folder,
                workers=a.workers,
                plots=False,
                pop=a.pop,
                generations=a.generations,
                seed=seed,
            )
            walls[fifth].append(time.perf_counter() - t0)
            with RunStore.open(folder) as st:
                _, hv = _hv_curve(st.records(), s["anchors"])
            curves[fifth].append(hv)
            statuses[fifth].append(status_counts(s.records))
    n = a.pop * a.generations
    prov = provenance(PACKAGES)
    print(f"machine: {prov['cpu']}, {prov['cores']} cores, Python {prov['python']}")
    print(
        f"problem: default scenario, ocp-nsga2 pop {a.pop} x {a.generations} generations "
        f"({n} evaluations + 3 anchors), {a.seeds} seeds, {a.workers} workers"
    )
    result = {}
    for fifth in ("w", "eps"):
        row = {}
        for k in (n // 4, n // 2, n):
            vals = [c[k - 1] for c in curves[fifth]]
            row[k] = (statistics.median(vals), min(vals), max(vals))
        result[fifth] = {str(k): v for k, v in row.items()}
        cells = ", ".join(
            f"{k} evals {m:.4f} [{lo:.4f}, {hi:.4f}]" for k, (m, lo, hi) in row.items()
        )
        print(
            f"fifth = {fifth:<3}: hypervolume median [range] at {cells}; "
            f"median wall {statistics.median(walls[fifth]):.0f} s"
        )
    print(json.dumps({"hypervolume": result, "wall_s": walls}))
    figures = {
        "seeds": list(range(a.first_seed, a.first_seed + a.seeds)),
        "pop": a.pop,
        "generations": a.generations,
        "workers": a.workers,
        "evaluations": n,
        "hypervolume": result,
        "median_wall_s": {f: statistics.median(ws) for f, ws in walls.items()},
        "wall_s": walls,
        "hypervolume_curves": curves,
        "statuses": statuses,
    }
    save(a.json_out, "bench_fifth", prov, figures)


if __name__ == "__main__":
    main()
