"""The sensitivity figure's Sobol analysis against scipy's own bootstrap of it.

    python benchmarks/bench_sensitivity.py [--n 2048] [--resamples 999] [--runs 5]
        [--json-out FILE]

Every ``landing-opt pareto`` run draws ``sensitivity.png``: Sobol indices of two outputs
to five design variables, ``n = 2048`` points per matrix, BCa intervals from 999
resamples (:func:`moo.metrics.sensitivity.sobol_analysis`).  This script times, median of
``--runs``, on a cheap vectorized function of the same shape (two outputs, five
variables, so that the model's cost stays out of the figure):

* ``sobol_analysis_s``: the toolkit's analysis, indices and intervals;
* anchor ``scipy_bootstrap_s``: the same indices by :func:`scipy.stats.sobol_indices` and
  their intervals by its ``SobolResult.bootstrap`` (one estimate per resample and per
  leave-one-out sample), which the toolkit's intervals equal on the same resamples.

The ratio of the two is printed beside them.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import sobol_indices, uniform

from moo.metrics.sensitivity import sobol_analysis

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, median_time, save, start  # noqa: E402

D = 5  # design variables of the default NSGA-II run (4 + the weight)


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--n", type=at_least_one, default=2048, help="points per matrix (2048)")
    ap.add_argument("--resamples", type=at_least_one, default=999, help="bootstrap (999)")
    ap.add_argument("--runs", type=at_least_one, default=5, help="repetitions (default 5)")
    add_json_out(ap)
    return ap


def outputs(X: np.ndarray) -> np.ndarray:
    """Two outputs of the five variables (rows of ``X``, (m, 5) -> (m, 2)), with
    first-order effects and interactions."""
    return np.column_stack(
        [np.sin(X[:, 0]) + X[:, 1] ** 2 + 0.3 * X[:, 0] * X[:, 2], X[:, 2] * X[:, 3] + X[:, 4]]
    )


def scipy_analysis(n: int, resamples: int) -> object:
    """The anchor: scipy's indices and its own bootstrap of them."""
    res = sobol_indices(func=lambda x: outputs(x.T).T, n=n, dists=[uniform()] * D, rng=0)
    with np.errstate(divide="ignore", invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return res.bootstrap(confidence_level=0.95, n_resamples=resamples)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = parser().parse_args(argv)
    prov = start((), None if argv is None else ["benchmarks/bench_sensitivity.py", *argv])
    lo, hi = np.zeros(D), np.ones(D)

    def ours() -> object:
        return sobol_analysis(outputs, lo, hi, ("a", "b"), n=args.n, n_resamples=args.resamples)

    anchor = median_time(lambda: scipy_analysis(args.n, args.resamples), args.runs)
    figures: dict[str, Any] = {
        "n": args.n,
        "variables": D,
        "outputs": 2,
        "resamples": args.resamples,
        "runs": args.runs,
        "scipy_bootstrap_s": anchor,
        "sobol_analysis_s": median_time(ours, args.runs),
    }
    figures["ratio"] = figures["sobol_analysis_s"] / anchor
    print(
        f"{D} variables, 2 outputs, n = {args.n}, {args.resamples} resamples; median of {args.runs}"
    )
    print(f"{'item':24}{'s':>10}{'/ anchor':>10}")
    for item in ("scipy_bootstrap_s", "sobol_analysis_s"):
        print(f"{item[:-2]:24}{figures[item]:10.4f}{figures[item] / anchor:9.2f}x")
    save(args.json_out, "bench_sensitivity", prov, figures)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
