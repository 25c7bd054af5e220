"""Sobol indices by scipy, with bootstrap intervals: known answers (Ishigami, additive,
interaction), intervals that contain the estimate and shrink with n, reproducibility."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import sobol_indices as scipy_sobol_indices
from scipy.stats import uniform

from moo.metrics.sensitivity import SobolIndices, sobol_analysis, sobol_indices

# Ishigami, a = 7, b = 0.1, on [-pi, pi]^3 (Saltelli et al. 2008): analytic indices.
ISHIGAMI_FIRST = np.array([0.3139, 0.4424, 0.0])
ISHIGAMI_TOTAL = np.array([0.5576, 0.4424, 0.2437])
ISHIGAMI_VARIANCE = 49 / 8 + 0.1 * np.pi**4 / 5 + 0.01 * np.pi**8 / 18 + 0.5
BOX = (-np.pi * np.ones(3), np.pi * np.ones(3))


def ishigami(X: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """Rows of X (m, 3) -> (m,)."""
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])


@pytest.fixture(scope="module")
def ish() -> dict[int, SobolIndices]:
    return {n: sobol_indices(ishigami, *BOX, n=n, seed=1) for n in (512, 4096)}


def test_ishigami_indices_are_recovered_within_their_intervals(ish):
    s = ish[4096]
    np.testing.assert_allclose(s.first, ISHIGAMI_FIRST, atol=0.03)
    np.testing.assert_allclose(s.total, ISHIGAMI_TOTAL, atol=0.03)
    for est, ci, exact in (
        (s.first, s.first_order_ci, ISHIGAMI_FIRST),
        (s.total, s.total_order_ci, ISHIGAMI_TOTAL),
    ):
        assert ci.shape == (3, 2)
        assert np.all(ci[:, 0] <= exact) and np.all(exact <= ci[:, 1])  # the analytic value
        assert np.all(ci[:, 0] <= est) and np.all(est <= ci[:, 1])  # and the estimate
    assert s.variance == pytest.approx(ISHIGAMI_VARIANCE, rel=0.02)
    assert s.level == 0.95 and s.names == ("x0", "x1", "x2")


def test_intervals_contain_the_estimate_and_shrink_with_n(ish):
    for n, s in ish.items():
        for est, ci in ((s.first, s.first_order_ci), (s.total, s.total_order_ci)):
            assert np.all(ci[:, 0] <= est) and np.all(est <= ci[:, 1]), n
    # Monte Carlo error ~ 1 / sqrt(n): 8x the points, about sqrt(8) = 2.8x narrower
    for attr in ("first_order_ci", "total_order_ci"):
        w_small = np.diff(getattr(ish[512], attr), axis=1).ravel()
        w_large = np.diff(getattr(ish[4096], attr), axis=1).ravel()
        assert np.all(w_large < 0.6 * w_small), (attr, w_small, w_large)


def test_the_indices_are_scipys_and_reproducible():
    # the same call to scipy.stats.sobol_indices (layout (d, m)) gives the same numbers:
    # no second estimator
    lo, hi = BOX
    ref = scipy_sobol_indices(
        func=lambda x: ishigami(x.T),
        n=256,
        dists=[uniform(loc=a, scale=b - a) for a, b in zip(lo, hi, strict=True)],
        rng=3,
    )
    np.random.seed(11)  # noqa: NPY002
    before = np.random.random()  # noqa: NPY002
    np.random.seed(11)  # noqa: NPY002
    a = sobol_indices(ishigami, lo, hi, n=256, seed=3, n_resamples=99)
    assert np.random.random() == before  # noqa: NPY002  (the caller's generator untouched)
    np.testing.assert_allclose(a.first, ref.first_order, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.total, ref.total_order, rtol=0, atol=1e-12)
    b = sobol_indices(ishigami, lo, hi, n=256, seed=3, n_resamples=99)
    np.testing.assert_array_equal(a.first_order_ci, b.first_order_ci)
    np.testing.assert_array_equal(a.total_order_ci, b.total_order_ci)
    c = sobol_indices(ishigami, lo, hi, n=256, seed=4, n_resamples=99)
    assert not np.array_equal(a.first, c.first)


def test_sobol_indices_of_an_additive_function():
    # f = x0 + 2 x1 (+ 0 x2) on [0, 1]^3: V_i = c_i^2 / 12 -> S = (0.2, 0.8, 0) = ST.
    s = sobol_indices(
        lambda X: X[:, 0] + 2.0 * X[:, 1],
        np.zeros(3),
        np.ones(3),
        n=1024,
        seed=1,
        names=("a", "b", "c"),
    )
    np.testing.assert_allclose(s.first, [0.2, 0.8, 0.0], atol=0.03)
    np.testing.assert_allclose(s.total, [0.2, 0.8, 0.0], atol=0.03)
    d = s.as_dict()
    assert d["total"]["b"] == pytest.approx(s.total[1])
    assert d["first_ci"]["a"] == pytest.approx(list(s.first_order_ci[0]))
    assert set(d) == {"output", "variance", "first", "total", "first_ci", "total_ci", "level"}


def test_two_outputs_share_the_evaluations_and_a_constant_output_is_zero():
    # x0 * x1 on [-1, 1]^2: no first-order effects, all in the interaction; a constant
    # output has no variance, so indices 0 with a point interval
    sp, sc = sobol_analysis(
        lambda X: np.column_stack([X[:, 0] * X[:, 1], np.ones(len(X))]),
        -np.ones(2),
        np.ones(2),
        ("product", "constant"),
        n=1024,
        seed=2,
        n_resamples=199,
    )
    np.testing.assert_allclose(sp.first, [0.0, 0.0], atol=0.05)
    np.testing.assert_allclose(sp.total, [1.0, 1.0], atol=0.08)
    assert sp.output == "product" and sc.output == "constant" and sc.variance == 0.0
    np.testing.assert_array_equal(sc.first, 0.0)
    np.testing.assert_array_equal(sc.total_order_ci, 0.0)


def test_n_must_be_a_power_of_two():
    with pytest.raises(ValueError, match="power of 2"):
        sobol_indices(ishigami, *BOX, n=1000)
    with pytest.raises(ValueError, match="names"):
        sobol_indices(ishigami, *BOX, n=64, names=("a", "b"))


def test_a_large_run_is_fitted_on_a_seeded_subset():
    from moo.metrics.sensitivity import SENSITIVITY_MAX_SAMPLES, fit_sample

    recs = list(range(5 * SENSITIVITY_MAX_SAMPLES))
    a, b = (
        fit_sample(recs, SENSITIVITY_MAX_SAMPLES, 3),
        fit_sample(recs, SENSITIVITY_MAX_SAMPLES, 3),
    )
    assert a == b and len(a) == SENSITIVITY_MAX_SAMPLES == len(set(a))
    assert a == sorted(a)  # in the records' order
    assert fit_sample(recs, SENSITIVITY_MAX_SAMPLES, 4) != a
    assert fit_sample(recs[:10], SENSITIVITY_MAX_SAMPLES, 3) == recs[:10]
    with pytest.raises(ValueError, match="max_samples"):
        fit_sample(recs, 0, 3)


# scipy warns of the indices equal in every resample (the second output's in x2)
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_the_intervals_are_scipys_bca_on_the_same_resamples(monkeypatch):
    # every resample and leave-one-out sample is a weighting of the rows: the indices on
    # them, and the BCa interval, are scipy's SobolResult.bootstrap given the same draw
    from scipy.stats._sensitivity_analysis import saltelli_2010

    from moo.metrics import sensitivity as sens

    def direct(f_A, f_B, f_AB):  # scipy's estimator: (first, total), each (s, d)
        return np.stack(saltelli_2010(f_A, f_B, f_AB))

    lo, hi = BOX
    res = scipy_sobol_indices(
        func=lambda x: np.vstack([ishigami(x.T), x[0] * x[1] + 3.0]),
        n=256,
        dists=[uniform(loc=a, scale=b - a) for a, b in zip(lo, hi, strict=True)],
        rng=3,
    )
    f_A, f_B, f_AB, n = res._f_A, res._f_B, res._f_AB, 256
    jack = sens._weighted_indices(f_A, f_B, f_AB, 1.0 - np.eye(n))
    monkeypatch.setattr(sens, "JACKKNIFE_BLOCK", 100)  # blocks of 100, 100 and 56 samples
    np.testing.assert_allclose(
        sens._leave_one_out_indices(f_A, f_B, f_AB), jack, rtol=0, atol=1e-12
    )
    for i in (0, 17, 255):
        keep = np.delete(np.arange(n), i)
        left_out = direct(f_A[:, keep], f_B[:, keep], f_AB[:, :, keep])
        np.testing.assert_allclose(jack[..., i], left_out, rtol=0, atol=1e-12)
    rows = np.random.RandomState(7).randint(0, n, (499, n))  # noqa: NPY002  (scipy's draw)
    counts = np.array([np.bincount(r, minlength=n) for r in rows])
    boot = sens._weighted_indices(f_A, f_B, f_AB, counts)
    est = direct(f_A, f_B, f_AB)
    np.testing.assert_allclose(est, [res.first_order, res.total_order], atol=1e-15)
    unit = sens._weighted_indices(f_A, f_B, f_AB, np.ones((1, n)))[..., 0]
    np.testing.assert_allclose(unit, est, rtol=0, atol=1e-12)  # every row once: the estimate
    low, high = sens.bca_interval(est, boot, jack, 0.95)
    np.random.seed(7)  # noqa: NPY002
    ref = res.bootstrap(0.95, 499)
    for k, order in enumerate((ref.first_order, ref.total_order)):
        np.testing.assert_allclose(boot[k], order.bootstrap_distribution, atol=1e-12)
        np.testing.assert_allclose(low[k], order.confidence_interval.low, atol=1e-12)
        np.testing.assert_allclose(high[k], order.confidence_interval.high, atol=1e-12)
