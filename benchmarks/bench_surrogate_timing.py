"""Timing targets that the tests no longer assert (they flake on a loaded machine).

Three measurements, each the median of ``--runs`` repetitions after a warm-up:

* One default ``Kriging()`` fit of one output on 60 of the 3-D points of
  ``tests/surrogate/test_kriging.py`` (``latin_hypercube(70, BOX3, seed=4,
  optimization="random-cd")``, its ``smooth3``), and the prediction with standard
  deviations of a two-output fit on 10,000 Latin-hypercube points (seed 0).  Targets:
  the fit below 0.5 s, the prediction below 2 s.

* ``Kriging(kernel="auto", optimize_nugget="auto")`` against one default ``Kriging()`` fit
  on the same data: 60 Latin-hypercube points in [-1, 1] x [0, 2] (seed 3), two outputs
  (a smooth one and one with a kink, as ``tests/surrogate/test_auto_kernel.py``).  Target:
  ``t_auto < 8 t_one + 0.2 s`` (4 candidate fits with fewer starts; measured 1.7x:
  172 ms and 295 ms on a 2-core Xeon at 2.0 GHz).
* ``ocp.aero.jsbsim_source.JSBSimAeroSource.evaluate`` on 300 points of its default box
  (alpha, Mach, delta_e; seed 2, away from the table kinks, as
  ``tests/ocp/aero/test_jsbsim_source.py``).  Target: below 1 ms per point (measured 100 us on the
  same machine).

Run from the repository root::

    python benchmarks/bench_surrogate_timing.py [--runs 5] [--json-out FILE]

Prints the machine, the problem sizes, every median and PASS/FAIL against the targets;
exit status 0 whatever the verdicts (a benchmark, not a test).  ``--json-out FILE``: the
medians, targets and verdicts with the run's provenance (``_results.save``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

from ocp.aero.jsbsim_source import DEFAULT_BOX, JSBSimAeroSource
from surrogate import Kriging, latin_hypercube

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, median_time, provenance, save  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)

BOX = np.array([[-1.0, 1.0], [0.0, 2.0]])
N_FIT = 60
N_POINTS = 300
AUTO_RATIO_MAX, AUTO_OFFSET_S = 8.0, 0.2  # t_auto < 8 t_one + 0.2 s
PER_POINT_MAX_S = 1e-3
# The 3-D case of tests/surrogate/test_kriging.py: deliberately unscaled units.
BOX3 = np.array([[-10.0, 20.0], [0.1, 0.5], [1e3, 3e3]])
N_FIT3, N_PREDICT = 60, 10_000
FIT3_MAX_S, PREDICT_MAX_S = 0.5, 2.0


def mixed(X: np.ndarray) -> np.ndarray:
    """Output 0 analytic, output 1 with a kink (|x| ridge), shape (n, 2)."""
    return np.c_[np.sin(1.5 * X[:, 0]) + 0.3 * X[:, 1] ** 2, np.abs(X[:, 0] - 0.1) + 0.2 * X[:, 1]]


def smooth3(X: np.ndarray) -> np.ndarray:
    """The smooth two-output function of ``tests/surrogate/test_kriging.py`` on BOX3, (n, 2)."""
    u = (X - BOX3[:, 0]) / (BOX3[:, 1] - BOX3[:, 0])
    return np.c_[
        np.sin(3 * u[:, 0]) * np.cos(2 * u[:, 1]) + u[:, 2] ** 2,
        np.exp(0.5 * u[:, 0] - u[:, 1]) + 0.1 * u[:, 2],
    ]


def source_points(n: int, seed: int) -> np.ndarray:
    """``n`` points of the JSBSim source's box, away from the alpha kinks, (n, 3)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = DEFAULT_BOX.lower + rng.random(3) * (DEFAULT_BOX.upper - DEFAULT_BOX.lower)
        if all(abs(x[0] - k) > 0.04 for k in (0.0, 0.23, 0.26)) and abs(x[2]) > 0.02:
            out.append(x)
    return np.array(out)


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--runs", type=at_least_one, default=5, help="repetitions per median (default 5)"
    )
    add_json_out(ap)
    return ap


def main() -> None:
    args = parser().parse_args()
    threads = os.environ.get("OMP_NUM_THREADS", "unset")
    prov = provenance(PACKAGES)
    pk = prov["packages"]
    print(
        f"machine: {prov['cpu']}, {prov['cores']} cores, Python "
        f"{prov['python']}, numpy {pk['numpy']}, jsbsim {pk['jsbsim']}, "
        f"OMP_NUM_THREADS={threads}"
    )
    print(f"medians of {args.runs} runs after one warm-up")

    X3 = latin_hypercube(70, BOX3, seed=4, optimization="random-cd")[:N_FIT3]
    y3 = smooth3(X3)
    t_fit3 = median_time(lambda: Kriging().fit(X3, y3[:, 0]), args.runs)
    m3 = Kriging().fit(X3, y3)
    Xt = latin_hypercube(N_PREDICT, BOX3, seed=0)
    t_pred = median_time(lambda: m3.predict(Xt, return_std=True), args.runs)
    print(
        f"Kriging, n = {N_FIT3} points, d = 3 inputs: one-output fit {t_fit3 * 1e3:.1f} ms "
        f"(target < {FIT3_MAX_S * 1e3:.0f} ms: {_verdict(t_fit3 < FIT3_MAX_S)}); "
        f"two-output prediction with std of {N_PREDICT} points {t_pred * 1e3:.1f} ms "
        f"(target < {PREDICT_MAX_S * 1e3:.0f} ms: {_verdict(t_pred < PREDICT_MAX_S)})"
    )

    X = latin_hypercube(N_FIT, BOX, seed=3)
    y = mixed(X)
    t_one = median_time(lambda: Kriging().fit(X, y), args.runs)
    t_auto = median_time(
        lambda: Kriging(kernel="auto", optimize_nugget="auto").fit(X, y), args.runs
    )
    limit = AUTO_RATIO_MAX * t_one + AUTO_OFFSET_S
    print(
        f"Kriging fit, n = {N_FIT} points, d = 2 inputs, 2 outputs: one fit "
        f"{t_one * 1e3:.1f} ms, kernel='auto' {t_auto * 1e3:.1f} ms "
        f"({t_auto / t_one:.1f}x); target < {AUTO_RATIO_MAX:g} x one + {AUTO_OFFSET_S:g} s "
        f"= {limit * 1e3:.0f} ms: {_verdict(t_auto < limit)}"
    )

    src = JSBSimAeroSource()
    P = source_points(N_POINTS, 2)
    t_src = median_time(lambda: src.evaluate(P), args.runs)
    per_point = t_src / N_POINTS
    print(
        f"JSBSimAeroSource.evaluate, {N_POINTS} points: {per_point * 1e6:.1f} us per point; "
        f"target < {PER_POINT_MAX_S * 1e6:.0f} us: {_verdict(per_point < PER_POINT_MAX_S)}"
    )
    figures = {
        "runs": args.runs,
        "omp_num_threads": threads,
        "kriging_3d": {
            "n_fit": N_FIT3,
            "inputs": 3,
            "fit_s": t_fit3,
            "fit_target_s": FIT3_MAX_S,
            "fit_verdict": _verdict(t_fit3 < FIT3_MAX_S),
            "n_predict": N_PREDICT,
            "predict_s": t_pred,
            "predict_target_s": PREDICT_MAX_S,
            "predict_verdict": _verdict(t_pred < PREDICT_MAX_S),
        },
        "auto_kernel": {
            "n_fit": N_FIT,
            "inputs": 2,
            "outputs": 2,
            "one_fit_s": t_one,
            "auto_fit_s": t_auto,
            "ratio": t_auto / t_one,
            "target_s": limit,
            "verdict": _verdict(t_auto < limit),
        },
        "jsbsim_source": {
            "points": N_POINTS,
            "evaluate_s": t_src,
            "per_point_s": per_point,
            "target_s": PER_POINT_MAX_S,
            "verdict": _verdict(per_point < PER_POINT_MAX_S),
        },
    }
    save(args.json_out, "bench_surrogate_timing", prov, figures)


if __name__ == "__main__":
    main()
