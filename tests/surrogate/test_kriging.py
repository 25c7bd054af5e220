"""Tests of surrogate.kriging, surrogate.likelihood and surrogate.validation."""

import pickle

import numpy as np
import pytest

from surrogate import (
    GaussianKernel,
    Kriging,
    Matern52Kernel,
    concentrated_nll,
    latin_hypercube,
    loo_errors,
    loo_report,
)
from surrogate.likelihood import LikelihoodData

BOX3 = np.array([[-10.0, 20.0], [0.1, 0.5], [1e3, 3e3]])  # deliberately unscaled units


def smooth3(X):
    """Smooth 3-D test function on BOX3 (two outputs)."""
    u = (X - BOX3[:, 0]) / (BOX3[:, 1] - BOX3[:, 0])
    return np.c_[
        np.sin(3 * u[:, 0]) * np.cos(2 * u[:, 1]) + u[:, 2] ** 2,
        np.exp(0.5 * u[:, 0] - u[:, 1]) + 0.1 * u[:, 2],
    ]


@pytest.fixture(scope="module")
def data3():
    X = latin_hypercube(70, BOX3, seed=4, optimization="random-cd")
    return X, smooth3(X)


@pytest.fixture(scope="module")
def model3(data3):
    return Kriging(seed=1).fit(*data3)


def test_init_only_stores_and_fit_validates():
    m = Kriging(nugget=-1.0, n_starts=0)
    assert m.nugget == -1.0 and not hasattr(m, "gamma_")
    X = np.random.default_rng(0).uniform(size=(5, 2))
    with pytest.raises(ValueError, match="nugget=-1.0"):
        m.fit(X, X[:, 0])
    with pytest.raises(ValueError, match="n_starts=0"):
        Kriging(n_starts=0).fit(X, X[:, 0])
    with pytest.raises(ValueError, match="kernel='cubic'"):
        Kriging(kernel="cubic").fit(X, X[:, 0])


def test_fit_returns_self_and_shapes(model3, data3):
    X, y = data3
    assert isinstance(model3, Kriging)
    Xt = latin_hypercube(11, BOX3, seed=9)
    assert model3.predict(Xt).shape == (11, 2)
    assert model3.predict_gradient(Xt).shape == (11, 2, 3)
    assert model3.predict_variance(Xt).shape == (11, 2)
    m1 = Kriging().fit(X, y[:, 0])
    mean, std = m1.predict(Xt, return_std=True)
    assert mean.shape == (11,) and std.shape == (11,)
    assert m1.predict_gradient(Xt).shape == (11, 3)
    # the 1-D model equals the first output of the 2-D model (same seed per output start)
    np.testing.assert_allclose(m1.length_scale_[0], Kriging().fit(X, y).length_scale_[0])


def test_accuracy_on_smooth_function(model3):
    Xt = latin_hypercube(500, BOX3, seed=8)
    err = np.abs(model3.predict(Xt) - smooth3(Xt)).max(axis=0) / np.ptp(smooth3(Xt), axis=0)
    assert np.all(err < 1e-2)


def test_interpolation_within_nugget(model3, data3):
    X, y = data3
    pred = model3.predict(X)
    # exact identity of the nugget model: y_i - yhat(x_i) = nugget * gamma_i (standardized)
    expected = model3.nugget_ * model3.gamma_.T * model3.y_scale_
    # atol: roundoff of the prediction (cond(R) up to 1e10 times machine epsilon bounds it
    # by ~1e-6 of the range; measured 2e-11 on a residual of 1.7e-8 with NumPy 2.x's BLAS)
    np.testing.assert_allclose(y - pred, expected, rtol=1e-3, atol=1e-10 * np.ptp(y))
    # with cond(R) < 1e10 the nugget (here 1e-8) costs ~1e-4 of the range at the samples,
    # less than the leave-one-out error
    assert np.all(np.abs(y - pred) <= 5e-4 * np.ptp(y, axis=0))
    assert np.all(np.abs(y - pred).max(axis=0) < np.abs(loo_errors(model3).residuals).max(axis=0))


def test_condition_bounded_with_many_points(model3):
    assert model3.X_train_.shape[0] >= 60
    assert np.all(model3.condition_number_ < 1e10)
    for out in model3.fit_report_.outputs:
        assert out.condition_number < 1e10
        if out.nugget_steps:
            assert out.condition_at_floor >= 1e10
            assert any("nugget raised from 1.0e-10" in msg for msg in out.messages)


def test_nugget_raised_on_dense_1d_data():
    X = np.linspace(0.0, 1.0, 120)[:, None]
    m = Kriging(kernel=GaussianKernel(length_scale=0.5), optimizer=None).fit(X, np.sin(3 * X[:, 0]))
    rep = m.fit_report_.outputs[0]
    assert rep.condition_at_floor > 1e10 > rep.condition_number
    assert rep.nugget > rep.nugget_floor and rep.nugget_steps >= 1
    assert f"{rep.condition_at_floor:.2e}" in rep.messages[0]
    # check against a direct eigenvalue computation
    d = X - X.T
    R = np.exp(-0.5 * (d / 0.5) ** 2) + rep.nugget * np.eye(120)
    assert np.linalg.cond(R) == pytest.approx(rep.condition_number, rel=1e-3)


def test_predictions_smooth_at_1e_minus_6(model3):
    rng = np.random.default_rng(3)
    width = BOX3[:, 1] - BOX3[:, 0]
    U = rng.uniform(size=(40, 3))
    X = BOX3[:, 0] + U * width
    h = 1e-6 * rng.standard_normal((40, 3))
    h /= np.linalg.norm(h, axis=1, keepdims=True) * 1e6  # |h| = 1e-6 in unit box
    f0, f1 = model3.predict(X), model3.predict(X + h * width)
    g = model3.predict_gradient(X)
    lin = np.einsum("pkd,pd->pk", g, h * width)
    err = np.abs(f1 - f0 - lin) / np.ptp(model3.y_train_, axis=0)
    assert err.max() < 1e-9


@pytest.mark.parametrize("kernel", ["gaussian", "matern52"])
def test_gradient_matches_fd(kernel, data3):
    X, y = data3
    m = Kriging(kernel=kernel).fit(X[:40], y[:40])
    Xt = latin_hypercube(5, BOX3, seed=2)
    g = m.predict_gradient(Xt)
    width = BOX3[:, 1] - BOX3[:, 0]
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-4 * width[j]  # truncation ~1e-8, rounding noise ~1e-11 / 1e-4
        fd = (m.predict(Xt + e) - m.predict(Xt - e)) / (2 * e[j])
        np.testing.assert_allclose(g[:, :, j], fd, rtol=1e-5, atol=1e-6 * np.abs(g).max())


@pytest.mark.parametrize("kernel", [GaussianKernel(), Matern52Kernel()])
@pytest.mark.parametrize("opt_nugget", [False, True])
def test_likelihood_gradient_matches_fd(kernel, opt_nugget):
    rng = np.random.default_rng(1)
    u = rng.uniform(size=(25, 3))
    y = np.sin(4 * u[:, 0]) + u[:, 1] * u[:, 2] + 0.01 * rng.standard_normal(25)
    y = (y - y.mean()) / y.std()
    data = LikelihoodData.from_inputs(u)
    p = np.log(np.array([0.3, 0.6, 1.2]))
    if opt_nugget:
        p = np.append(p, np.log(1e-3))
    f, g = concentrated_nll(p, data, y, kernel, 1e-6, opt_nugget)
    h = 1e-6
    fd = np.array(
        [
            (
                concentrated_nll(p + h * e, data, y, kernel, 1e-6, opt_nugget)[0]
                - concentrated_nll(p - h * e, data, y, kernel, 1e-6, opt_nugget)[0]
            )
            / (2 * h)
            for e in np.eye(p.size)
        ]
    )
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-6)


def test_loo_closed_form_equals_refits(data3):
    X, y = data3[0][:30], data3[1][:30]
    m = Kriging().fit(X, y)
    loo = loo_errors(m)
    for i in range(30):
        keep = np.arange(30) != i
        mi = m.with_data(X[keep], y[keep])
        np.testing.assert_array_equal(mi.length_scale_, m.length_scale_)
        np.testing.assert_array_equal(mi.nugget_, m.nugget_)
        pred = mi.predict(X[i : i + 1])[0]
        np.testing.assert_allclose(loo.predictions[i], pred, rtol=0, atol=1e-9 * np.ptp(y))
    # and equals the bordered-matrix form [[R, 1], [1^T, 0]]^-1 for output 0
    L = m.chol_[0]
    R = L @ L.T
    B = np.block([[R, np.ones((30, 1))], [np.ones((1, 30)), np.zeros((1, 1))]])
    Q = np.linalg.inv(B)[:30, :30]
    yn = (y[:, 0] - m.y_mean_[0]) / m.y_scale_[0]
    e = (Q @ yn) / np.diag(Q) * m.y_scale_[0]
    np.testing.assert_allclose(loo.residuals[:, 0], e, rtol=1e-6, atol=1e-12)


def test_loo_report_percent(model3):
    rep = loo_report(model3)
    res = loo_errors(model3).residuals
    rng_y = np.ptp(model3.y_train_, axis=0)
    np.testing.assert_allclose(rep.rmse_pct, 100 * np.sqrt(np.mean(res**2, axis=0)) / rng_y)
    np.testing.assert_allclose(rep.max_pct, 100 * np.abs(res).max(axis=0) / rng_y)
    assert np.all(rep.rmse_pct < 1.0) and "LOO RMSE" in rep.summary()


def test_variance_zero_at_samples_and_growing(model3):
    X = model3.X_train_
    _, std = model3.predict(X, return_std=True)
    sigma = np.sqrt(model3.sigma2_) * model3.y_scale_
    assert np.all(std <= 1.01 * np.sqrt(model3.nugget_) * sigma + 1e-6 * sigma)
    # walk away from a sample in the unit box: std increases monotonically at first
    width = BOX3[:, 1] - BOX3[:, 0]
    direction = np.array([1.0, -1.0, 1.0]) / np.sqrt(3)
    steps = np.linspace(0.0, 0.03, 7)[:, None]
    x0 = X[np.argmin(np.abs(model3.X_unit_ - 0.5).sum(axis=1))]
    _, s = model3.predict(x0 + steps * direction * width, return_std=True)
    assert np.all(np.diff(s, axis=0) > 0)


def test_duplicate_and_nan_messages():
    X = np.random.default_rng(0).uniform(size=(8, 2))
    y = X.sum(axis=1)
    Xd = X.copy()
    Xd[5] = Xd[2]
    with pytest.raises(ValueError, match=r"duplicate rows.*\(2, 5\)"):
        Kriging().fit(Xd, y)
    Xc = X.copy()
    Xc[6] = Xc[1] + 1e-12
    with pytest.raises(ValueError, match=r"\(1, 6\)"):
        Kriging().fit(Xc, y)
    Xn = X.copy()
    Xn[3, 1] = np.nan
    with pytest.raises(ValueError, match=r"X contains NaN or inf in row\(s\) \[3\]"):
        Kriging().fit(Xn, y)
    yn = y.copy()
    yn[[0, 7]] = np.inf
    with pytest.raises(ValueError, match=r"y contains NaN or inf in row\(s\) \[0, 7\]"):
        Kriging().fit(X, yn)


def test_seed_determinism(data3):
    X, y = data3
    a = Kriging(seed=7, n_starts=4).fit(X[:40], y[:40])
    b = Kriging(seed=7, n_starts=4).fit(X[:40], y[:40])
    np.testing.assert_array_equal(a.length_scale_, b.length_scale_)
    np.testing.assert_array_equal(a.predict(X[:5]), b.predict(X[:5]))


def test_kernel_argument_not_mutated(data3):
    k = GaussianKernel(length_scale=0.4)
    m = Kriging(kernel=k).fit(*data3)
    assert k.length_scale == (0.4,)
    assert m.kernel is k and not np.allclose(m.length_scale_, 0.4)


def test_optimized_nugget_regresses_noise():
    rng = np.random.default_rng(5)
    X = rng.uniform(size=(50, 1))
    y = np.sin(6 * X[:, 0]) + 0.05 * rng.standard_normal(50)
    m = Kriging(optimize_nugget=True).fit(X, y)
    noise_var = m.nugget_[0] * m.sigma2_[0] * m.y_scale_[0] ** 2  # true 0.05**2
    assert 0.001 < noise_var < 0.006
    resid = y - m.predict(X)
    assert 0.02 < resid.std() < 0.06


def test_pickle_round_trip(model3):
    m2 = pickle.loads(pickle.dumps(model3))
    Xt = latin_hypercube(20, BOX3, seed=1)
    np.testing.assert_array_equal(m2.predict(Xt), model3.predict(Xt))


def test_fit_on_60_points_and_predict_10000(data3):
    """The 60-point fit and the 10,000-point prediction whose wall times
    ``benchmarks/bench_surrogate_timing.py`` measures: the fit interpolates its data (a
    nugget of the conditioning bound's size only), the batch prediction is that of a few
    of its points alone (to rounding) and accurate to 0.5 % RMSE of the output range
    (measured 0.08 % and 0.01 %), its standard deviation finite and positive."""
    X, y = data3
    m1 = Kriging().fit(X[:60], y[:60, 0])
    mu1, sd1 = m1.predict(X[:60], return_std=True)
    assert np.max(np.abs(mu1 - y[:60, 0])) < 1e-3 * np.ptp(y[:60, 0])  # measured 1.2e-4
    assert np.max(sd1) < 1e-3
    m = Kriging().fit(X[:60], y[:60])
    Xt = latin_hypercube(10_000, BOX3, seed=0)
    mu, sd = m.predict(Xt, return_std=True)
    assert mu.shape == sd.shape == (10_000, 2)
    assert np.all(np.isfinite(sd)) and np.all(sd > 0.0)
    mu_few, sd_few = m.predict(Xt[[0, 4321, 9999]], return_std=True)
    np.testing.assert_allclose(mu_few, mu[[0, 4321, 9999]], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(sd_few, sd[[0, 4321, 9999]], rtol=1e-6, atol=1e-12)
    truth = smooth3(Xt)
    rmse = np.sqrt(np.mean((mu - truth) ** 2, axis=0))
    assert np.all(rmse < 5e-3 * np.ptp(truth, axis=0))


def test_final_nugget_is_smallest_meeting_the_bound():
    """Closed-form nugget: cond(R) just below the target, and any smaller nugget fails."""
    X = np.linspace(0.0, 1.0, 40)[:, None]
    m = Kriging(kernel=GaussianKernel(length_scale=0.4), optimizer=None).fit(X, np.sin(3 * X[:, 0]))
    rep = m.fit_report_.outputs[0]
    assert rep.nugget_steps == 1 and rep.nugget > 1e-10
    d = X - X.T
    K = np.exp(-0.5 * (d / 0.4) ** 2)
    cond = np.linalg.cond(K + rep.nugget * np.eye(40))
    assert cond < 1e10
    assert cond > 0.999 * 1e10  # not a power-of-ten overshoot
    assert np.linalg.cond(K + 0.99 * rep.nugget * np.eye(40)) > 1e10 * 0.999


def test_final_nugget_not_above_mle_nugget(model3):
    """The predictor's nugget never exceeds the nugget used while maximizing the likelihood."""
    for out in model3.fit_report_.outputs:
        assert out.nugget <= out.nugget_mle * (1 + 1e-12)
        assert out.nugget >= out.nugget_floor


@pytest.mark.parametrize("kernel", ["gaussian", "matern52"])
def test_predict_matches_explicit_correlation(kernel, data3):
    """cdist-based prediction equals the textbook formula with an explicit difference tensor."""
    X, y = data3
    m = Kriging(kernel=kernel).fit(X[:30], y[:30])
    Xt = latin_hypercube(7, BOX3, seed=5)
    u = (Xt - m.input_lower_) / m.input_width_
    diff = u[:, None, :] - m.X_unit_[None, :, :]
    for k in range(2):
        kern = m.kernels_[k]
        r = kern.corr(diff, m.length_scale_[k])
        mean = m.y_mean_[k] + m.y_scale_[k] * (m.mu_[k] + r @ m.gamma_[k])
        # (u - X) / ell vs u / ell - X / ell: rounding amplified by |gamma| (cond up to 1e10)
        np.testing.assert_allclose(m.predict(Xt)[:, k], mean, rtol=0, atol=1e-10 * np.ptp(y[:, k]))
        g = np.einsum("ind,n->id", kern.grad_x(diff, m.length_scale_[k]), m.gamma_[k])
        g *= m.y_scale_[k] / m.input_width_
        np.testing.assert_allclose(
            m.predict_gradient(Xt)[:, k], g, rtol=1e-9, atol=1e-12 * np.abs(g).max()
        )


def test_huge_max_condition_still_factorizes():
    X = np.linspace(0.0, 1.0, 40)[:, None]
    m = Kriging(
        kernel=GaussianKernel(length_scale=1.0), optimizer=None, nugget=0.0, max_condition=1e30
    ).fit(X, np.sin(5 * X[:, 0]))
    assert np.isfinite(m.condition_number_[0]) and m.nugget_[0] > 0.0
    assert np.all(np.isfinite(m.predict(X)))
