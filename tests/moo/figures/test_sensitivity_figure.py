"""The Sobol figure of a run: indices of Kriging models of the evaluations, drawn with
their bootstrap intervals as error bars, and their JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from moo.figures.runs import plot_sensitivity
from moo.metrics.sensitivity import design_sensitivity
from ocp.landing.design import DESIGN_NAMES


@dataclass(frozen=True)
class Rec:
    key: str
    x: np.ndarray
    J: float
    acc_max: float
    success: bool = True


def test_design_sensitivity_figure_draws_the_intervals(tmp_path):
    # log10 J = alpha0 (rad) + 0.1 mach0, acc_max = 3 theta0 (rad): J is alpha0's, with
    # a little mach0; acc_max theta0's alone; delta_e0 moves nothing
    lo = np.array([0.0, 0.15, -0.05, -0.1])
    hi = np.array([0.1, 0.25, 0.05, 0.1])
    X = lo + np.random.default_rng(0).random((30, 4)) * (hi - lo)
    recs = [
        Rec(f"r{i:02d}", x, 10.0 ** (20.0 * x[0] + x[1]), 3.0 * x[2] + 1.0) for i, x in enumerate(X)
    ]
    sJ, sa = design_sensitivity(recs, DESIGN_NAMES, lo, hi, n=256, seed=0, n_resamples=199)
    assert sJ.output == "log10 J" and sa.output == "acc_max" and sJ.names == DESIGN_NAMES
    assert int(np.argmax(sJ.first)) == 0 and int(np.argmax(sa.total)) == 2
    assert sJ.first_order_ci.shape == sa.total_order_ci.shape == (4, 2)
    # the two main effects are told apart from the rest by their intervals
    assert sJ.first_order_ci[0, 0] > sJ.first_order_ci[1:, 1].max()
    assert sa.total_order_ci[2, 0] > np.delete(sa.total_order_ci[:, 1], 2).max()
    path = plot_sensitivity([sJ, sa], tmp_path / "sensitivity.png", "Sobol indices")
    assert path.exists() and path.stat().st_size > 10_000
    d = json.loads(json.dumps([sJ.as_dict(), sa.as_dict()]))
    assert d[1]["total_ci"]["theta0"][0] <= d[1]["total"]["theta0"] <= d[1]["total_ci"]["theta0"][1]
