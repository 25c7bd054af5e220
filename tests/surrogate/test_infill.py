"""Tests of surrogate.infill."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import norm

from surrogate import (
    Kriging,
    expected_improvement,
    expected_improvement_criterion,
    latin_hypercube,
    loo_weighted_variance,
    max_variance,
)


def test_ei_hand_case():
    mu, s, fmin = 1.0, 0.5, 0.8
    z = (fmin - mu) / s  # -0.4
    closed = (fmin - mu) * norm.cdf(z) + s * norm.pdf(z)
    # independent: E[max(fmin - Y, 0)] for Y ~ N(mu, s^2) by quadrature
    integral, _ = quad(lambda t: (fmin - t) * norm.pdf(t, mu, s), -np.inf, fmin)
    ei = expected_improvement(mu, s, fmin)
    assert ei == pytest.approx(closed, rel=1e-12)
    assert ei == pytest.approx(integral, rel=1e-8)
    assert ei == pytest.approx(0.11521, abs=1e-5)  # -0.2*0.344578 + 0.5*0.368270


def test_ei_zero_std_and_vectorized():
    ei = expected_improvement(np.array([0.5, 1.0, 0.7]), np.array([0.0, 0.0, 0.2]), 0.8)
    assert ei[0] == pytest.approx(0.3)
    assert ei[1] == 0.0
    assert ei[2] > 0.1
    with pytest.raises(ValueError, match="std"):
        expected_improvement(1.0, -0.1, 0.0)


@pytest.fixture(scope="module")
def model():
    X = latin_hypercube(20, [[0.0, 1.0], [0.0, 1.0]], seed=2)
    y = np.c_[np.sin(8 * X[:, 0]) * np.cos(6 * X[:, 1]), 100.0 * np.exp(X[:, 0] * X[:, 1])]
    return Kriging().fit(X, y)


def test_variance_criteria_vanish_at_samples(model):
    Xs = model.X_train_[:5]
    Xf = latin_hypercube(50, [[0.0, 1.0], [0.0, 1.0]], seed=11)
    # at a sample the normalized variance is at most the nugget (nugget acts as noise)
    at_sample = np.max(model.nugget_ * model.sigma2_ * model.y_scale_**2 / model.y_range_**2)
    assert np.all(max_variance(model, Xs) <= 1.01 * at_sample)
    mv, lw = max_variance(model, Xf), loo_weighted_variance(model, Xf)
    assert np.all(lw >= mv * (1 - 1e-12))  # weight >= 1
    assert np.max(mv) > 1e3 * at_sample
    assert np.max(loo_weighted_variance(model, Xs)) < 1e-3 * np.max(lw)


def test_ei_criterion_at_best_sample(model):
    i = int(np.argmin(model.y_train_[:, 0]))
    x = model.X_train_[i : i + 1]
    mean, std = model.predict(x, return_std=True)
    bound = std[0, 0] * norm.pdf(0.0) + abs(mean[0, 0] - model.y_train_[i, 0])
    assert expected_improvement_criterion(model, x)[0] <= 1.01 * bound
    far = expected_improvement_criterion(model, np.array([[0.01, 0.99], [0.5, 0.5]]))
    assert far.shape == (2,) and np.all(far >= 0.0)
    assert expected_improvement_criterion(model, x)[0] < 1e-2 * np.max(
        expected_improvement_criterion(model, latin_hypercube(200, [[0, 1], [0, 1]], seed=1))
    )
