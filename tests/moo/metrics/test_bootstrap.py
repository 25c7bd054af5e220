"""The BCa interval from given estimates is scipy's (``scipy.stats.bootstrap``,
``method="BCa"``) on the same resamples."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import bootstrap

from moo.metrics.bootstrap import bca_interval


def test_the_interval_is_scipys_on_the_same_resamples():
    x = np.random.default_rng(0).gamma(2.0, size=(3, 40))  # three skewed samples
    n, b = x.shape[1], 999
    for level in (0.9, 0.95):
        np.random.seed(5)  # noqa: NPY002  (scipy draws from NumPy's global generator)
        ref = bootstrap((x,), np.mean, axis=-1, method="BCa", n_resamples=b, confidence_level=level)
        rows = np.random.RandomState(5).randint(0, n, (b, n))  # noqa: NPY002  (its draw)
        resampled = x[:, rows].mean(axis=-1)
        np.testing.assert_array_equal(resampled, ref.bootstrap_distribution)
        jackknife = (x.sum(axis=-1, keepdims=True) - x) / (n - 1)
        low, high = bca_interval(x.mean(axis=-1), resampled, jackknife, level)
        np.testing.assert_allclose(low, ref.confidence_interval.low, rtol=0, atol=1e-12)
        np.testing.assert_allclose(high, ref.confidence_interval.high, rtol=0, atol=1e-12)
        # skewed data: the interval is not the percentile interval
        percentile = np.quantile(resampled, (1 - level) / 2, axis=-1)
        assert np.all(np.abs(low - percentile) > 1e-6)


def test_a_degenerate_statistic_has_no_interval_and_bad_levels_are_refused():
    low, high = bca_interval(np.array([1.0]), np.ones((1, 50)), np.ones((1, 10)))
    assert np.isnan(low).all() and np.isnan(high).all()
    for level in (0.0, 1.0, 1.5):
        with pytest.raises(ValueError, match="level"):
            bca_interval(np.zeros(1), np.zeros((1, 5)), np.zeros((1, 5)), level)
