"""Smoke checks of benchmarks/bench_kriging.py (no timing is asserted).

Checks the pieces whose silent failure would falsify the benchmark: the value layout of
the CasADi B-spline table, the condition numbers rebuilt from each method's fitted
hyperparameters, and that all methods see the same Latin-hypercube sample.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
DATCOM = Path(__file__).resolve().parents[3] / "shared" / "data" / "datcom" / "B-737.out"

pytestmark = pytest.mark.skipif(not DATCOM.is_file(), reason="DATCOM B-737 data absent")


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location(
        "bench_kriging", REPO / "benchmarks" / "bench_kriging.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_kriging"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def datcom(bench):
    ds = bench._datcom()
    assert ds is not None
    return ds


def test_bspline_table_reproduces_the_source_at_its_nodes(bench, datcom):
    spl, pts = bench.bspline_on_table(datcom)
    assert [a.size for a in datcom.grid_axes] == [13, 7]  # alpha -8..16, delta -30..30 deg
    got = np.asarray(spl(pts.T)).T
    np.testing.assert_allclose(got, datcom.fn(pts), atol=1e-10)


def test_samples_are_seeded_and_replicates_differ(bench, datcom):
    a, b = bench.samples(datcom, 15), bench.samples(datcom, 15)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, bench.samples(datcom, 15, replicate=1))
    assert a.min() >= 0.0 and a.max() <= 1.0


def test_rebuilt_condition_numbers_match_each_library(bench, datcom):
    # scikit-learn and SMT are in the "test" extra (pip install -e ".[test]"): no skip.
    U = bench.samples(datcom, 15)
    y = datcom.fn(datcom.lower + U * (datcom.upper - datcom.lower))[:, 0]
    ours = bench.fit_ours(U, y, {})
    assert ours.cond == pytest.approx(ours.model.condition_number_[0], rel=1e-4)
    skl = bench.fit_sklearn(U, y, {"white": True, "alpha": 1e-10, "restarts": 0})
    assert skl.cond == pytest.approx(np.linalg.cond(skl.model.L_) ** 2, rel=1e-4)
    smt = bench.fit_smt(U, y, {"theta0": 1e-2, "nugget": 1e-10, "n_start": 1, "opt": "TNC"})
    assert smt.cond == pytest.approx(np.linalg.cond(smt.model.optimal_par["C"]) ** 2, rel=1e-3)
