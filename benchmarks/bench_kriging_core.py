"""Quick fit-time / accuracy comparison of surrogate.Kriging with scikit-learn's GPR.

Run: ``python benchmarks/bench_kriging_core.py [--json-out FILE]``. Prints one line per
n: for ``surrogate.Kriging`` and scikit-learn's GPR the median fit time of 5 repeats
and the RMSE on 2000 test points in percent of the output range, and the condition number
of our correlation matrix. (The full benchmark against SMT and scikit-learn:
``bench_kriging.py``.)  ``--json-out FILE``: those figures with the run's provenance
(``_results.save``).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from surrogate import Kriging, latin_hypercube

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("scikit-learn",)

BOX = np.array([[0.0, 1.0]] * 3)
#: Fits timed per median.
REPEATS = 5


def func(X: np.ndarray) -> np.ndarray:
    """Smooth 3-D test function."""
    return np.sin(3 * X[:, 0]) * np.cos(2 * X[:, 1]) + X[:, 2] ** 2 + 0.5 * X[:, 0] * X[:, 2]


def _time(fit, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fit()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    add_json_out(ap)
    return ap


def main() -> None:
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel

    args = parser().parse_args()
    prov = provenance(PACKAGES)
    rows = []
    Xt = latin_hypercube(2000, BOX, seed=99)
    yt = func(Xt)
    for n in (30, 60, 100):
        X = latin_hypercube(n, BOX, seed=1)
        y = func(X)
        ours = Kriging(seed=0)
        t_ours = _time(lambda ours=ours, X=X, y=y: ours.fit(X, y))
        e_ours = np.sqrt(np.mean((ours.predict(Xt) - yt) ** 2)) / np.ptp(yt) * 100
        kern = ConstantKernel(1.0, (1e-3, 1e3)) * RBF([0.5] * 3, (1e-2, 1e2))
        gpr = GaussianProcessRegressor(kern, alpha=1e-10, normalize_y=True, random_state=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t_sk = _time(lambda gpr=gpr, X=X, y=y: gpr.fit(X, y))
        e_sk = np.sqrt(np.mean((gpr.predict(Xt) - yt) ** 2)) / np.ptp(yt) * 100
        print(
            f"n={n:4d}  surrogate.Kriging {t_ours * 1e3:7.1f} ms  RMSE {e_ours:.2e} %  "
            f"cond {ours.condition_number_[0]:.1e} | sklearn GPR {t_sk * 1e3:7.1f} ms  "
            f"RMSE {e_sk:.2e} %"
        )
        rows.append(
            {
                "n": n,
                "kriging_fit_s": t_ours,
                "kriging_rmse_pct": e_ours,
                "kriging_condition_number": float(ours.condition_number_[0]),
                "sklearn_fit_s": t_sk,
                "sklearn_rmse_pct": e_sk,
            }
        )
    save(
        args.json_out,
        "bench_kriging_core",
        prov,
        {"repeats": REPEATS, "test_points": len(Xt), "fits": rows},
    )


if __name__ == "__main__":
    main()
