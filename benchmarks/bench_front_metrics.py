"""The front metrics on a GA-sized run: non-dominated mask, hypervolume curve, IGD.

    python benchmarks/bench_front_metrics.py [--n 46000] [--front 11000] [--runs 5]
        [--json-out FILE]

A fixed-control GA's seed at a quarter-strength microburst holds about 46 000
evaluations, 11 000 of them non-dominated (its designs crowd one curve of the objective
plane).  This script builds such a set (seeded: ``--front`` points on a convex front,
the rest above it, shuffled) and times, median of ``--runs``:

* ``pareto_mask`` (``moo.metrics.fronts``): once per pass of the GA's re-measurement on
  the ruler, over every record;
* ``hypervolume_history``: the hypervolume after each evaluation (the run's curve);
* ``igd_points``: IGD of the set's front to a reference front of 50 points.

Anchor of the same run: ``numpy.lexsort`` of the same points (the sort every sweep
starts with); each figure is also printed as a ratio to it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from moo.metrics.fronts import Normalization, hypervolume_history, igd_points, pareto_mask

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, median_time, save, start  # noqa: E402


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--n", type=at_least_one, default=46000, help="evaluations (46000)")
    ap.add_argument("--front", type=at_least_one, default=11000, help="of them on the front")
    ap.add_argument("--runs", type=at_least_one, default=5, help="repetitions (default 5)")
    add_json_out(ap)
    return ap


def ga_like_set(n: int, front: int, seed: int = 0) -> np.ndarray:
    """``n`` objective pairs ``(J, acc_max)``, ``front`` of them non-dominated: J from 1e-2
    to 1e4 (log-uniform) with ``acc = 1 + 4 / (1 + log10 J + 2)`` on the front, the others
    up to 50 % worse in acc_max; shuffled."""
    rng = np.random.default_rng(seed)
    J = 10.0 ** rng.uniform(-2.0, 4.0, n)
    acc = 1.0 + 4.0 / (1.0 + np.log10(J) + 2.0)
    worse = np.ones(n)
    worse[front:] += rng.uniform(0.01, 0.5, n - front)
    return np.column_stack([J, acc * worse])[rng.permutation(n)]


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = parser().parse_args(argv)
    prov = start((), None if argv is None else ["benchmarks/bench_front_metrics.py", *argv])
    F = ga_like_set(args.n, args.front)
    norm = Normalization(J_min=1e-3, J_max=1e5, acc_hi=10.0)
    mask = pareto_mask(F)
    ref = F[mask][np.linspace(0, int(mask.sum()) - 1, 50).astype(int)]
    anchor = median_time(lambda: np.lexsort((F[:, 1], F[:, 0])), args.runs, warm_up=False)
    figures: dict[str, Any] = {
        "n": args.n,
        "front": int(mask.sum()),
        "runs": args.runs,
        "anchor_lexsort_s": anchor,
        "pareto_mask_s": median_time(lambda: pareto_mask(F), args.runs, warm_up=False),
        "hypervolume_history_s": median_time(
            lambda: hypervolume_history(F, norm), args.runs, warm_up=False
        ),
        "igd_points_s": median_time(
            lambda: igd_points(norm(F[mask]), norm(ref)), args.runs, warm_up=False
        ),
    }
    print(f"{args.n} evaluations, {figures['front']} non-dominated; median of {args.runs}")
    print(f"{'item':24}{'s':>10}{'/ anchor':>10}")
    for item in ("anchor_lexsort_s", "pareto_mask_s", "hypervolume_history_s", "igd_points_s"):
        print(f"{item[:-2]:24}{figures[item]:10.4f}{figures[item] / anchor:9.1f}x")
    save(args.json_out, "bench_front_metrics", prov, figures)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
