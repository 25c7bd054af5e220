"""Gradient-enhanced Kriging (surrogate.GradientKriging): covariance, interpolation of
values and gradients, block leave-one-out, CasADi export, and its gain over Kriging."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from surrogate import GradientKriging, Kriging, latin_hypercube
from surrogate.kernels import GaussianKernel, Matern52Kernel

BOX = [[-1.0, 2.0], [0.0, 3.0]]


def _f(X: np.ndarray) -> np.ndarray:
    return np.sin(2.0 * X[:, 0]) + 0.3 * X[:, 1] ** 2 + 0.2 * X[:, 0] * X[:, 1]


def _df(X: np.ndarray) -> np.ndarray:
    return np.column_stack(
        [2.0 * np.cos(2.0 * X[:, 0]) + 0.2 * X[:, 1], 0.6 * X[:, 1] + 0.2 * X[:, 0]]
    )


@pytest.fixture(scope="module")
def data():
    X = latin_hypercube(12, BOX, seed=3)
    return X, _f(X), _df(X)


@pytest.mark.parametrize("kernel", [GaussianKernel(), Matern52Kernel()])
def test_covariance_blocks_are_the_kernels_derivatives(kernel) -> None:
    gk = GradientKriging()
    rng = np.random.default_rng(0)
    u, v = rng.uniform(size=(3, 2)), rng.uniform(size=(4, 2))
    ls = np.array([0.4, 0.7])
    C = gk._cov(kernel, ls, u, v, grad_v=True)  # rows (3 + 3*2), cols (4 + 4*2)

    def k(a: np.ndarray, b: np.ndarray) -> float:
        s = float(np.sum((a - b) ** 2 / ls**2))
        return float(kernel.profile(np.array(s)))

    h = 1e-5
    e = np.eye(2)
    for i in range(3):
        for j in range(4):
            assert C[i, j] == pytest.approx(k(u[i], v[j]), rel=1e-12)
            for m in range(2):  # cov(y(u), dy(v)/dv_m)
                fd = (k(u[i], v[j] + h * e[m]) - k(u[i], v[j] - h * e[m])) / (2 * h)
                assert C[i, 4 + 2 * j + m] == pytest.approx(fd, rel=1e-5, abs=1e-8)
                fd = (k(u[i] + h * e[m], v[j]) - k(u[i] - h * e[m], v[j])) / (2 * h)
                assert C[3 + 2 * i + m, j] == pytest.approx(fd, rel=1e-5, abs=1e-8)
                for n in range(2):  # cov(dy(u)/du_m, dy(v)/dv_n): mixed second difference
                    fd = (
                        k(u[i] + h * e[m], v[j] + h * e[n])
                        - k(u[i] + h * e[m], v[j] - h * e[n])
                        - k(u[i] - h * e[m], v[j] + h * e[n])
                        + k(u[i] - h * e[m], v[j] - h * e[n])
                    ) / (4 * h * h)
                    assert C[3 + 2 * i + m, 4 + 2 * j + n] == pytest.approx(fd, rel=1e-4, abs=1e-5)
    S = gk._cov(kernel, ls, u, u, grad_v=True)
    np.testing.assert_allclose(S, S.T, atol=1e-12)
    assert np.linalg.eigvalsh(S).min() > -1e-10


@pytest.mark.parametrize("kernel", ["gaussian", "matern52"])
def test_interpolates_values_and_gradients(data, kernel) -> None:
    X, y, dy = data
    m = GradientKriging(kernel=kernel, bounds=BOX).fit(X, y, dy)
    assert m.condition_number_[0] < 1e10
    np.testing.assert_allclose(m.predict(X), y, atol=1e-4 * np.ptp(y))
    f = m.to_casadi()
    x = ca.MX.sym("x", 2)
    jac = ca.Function("j", [x], [ca.jacobian(f(x), x)])
    for i in range(len(X)):
        g = np.asarray(jac(X[i])).ravel()
        np.testing.assert_allclose(g, dy[i], atol=2e-3 * np.abs(dy).max())


@pytest.mark.parametrize("trend", ["constant", "linear"])
def test_export_matches_predict_and_std_vanishes_at_samples(data, trend) -> None:
    X, y, dy = data
    m = GradientKriging(bounds=BOX, trend=trend).fit(X, y, dy)
    Xt = latin_hypercube(50, BOX, seed=9)
    f = m.to_casadi()
    got = np.asarray(f(Xt.T)).ravel()
    np.testing.assert_allclose(got, m.predict(Xt), rtol=0.0, atol=1e-8 * np.ptp(y))
    _, std = m.predict(X, return_std=True)
    _, std_far = m.predict(Xt, return_std=True)
    # at a sample only the nugget's share of the variance is left (lambda sigma^2)
    floor = m.y_scale_[0] * np.sqrt(m.sigma2_[0] * m.nugget_[0])
    assert std.max() < 3.0 * floor < std_far.max()


@pytest.mark.parametrize("trend", ["constant", "linear"])
def test_block_loo_equals_refitting_without_the_sample(data, trend) -> None:
    X, y, dy = data
    m = GradientKriging(kernel="gaussian", trend=trend, bounds=BOX).fit(X, y, dy)
    s = m._sols[0]
    n, d = X.shape
    yk = m._data(0)
    R = m._cov(s["kernel"], s["length_scale"], m.X_unit_, m.X_unit_, grad_v=True)
    Rs = R / np.outer(s["scale"], s["scale"]) + s["nugget"] * np.eye(R.shape[0])
    K = Rs * np.outer(s["scale"], s["scale"])  # the covariance the model inverts
    F = np.zeros((n * (d + 1), 1 if trend == "constant" else 1 + d))
    F[:n, 0] = 1.0
    if trend == "linear":
        F[:n, 1:] = m.X_unit_
        for i in range(n):
            F[n + i * d + np.arange(d), 1 + np.arange(d)] = 1.0
    for i in (0, 5, 11):
        block = np.r_[i, n + i * d + np.arange(d)]
        keep = np.setdiff1d(np.arange(yk.size), block)
        Kk, Fk, yk_ = K[np.ix_(keep, keep)], F[keep], yk[keep]
        ki = np.linalg.solve(Kk, Fk)
        beta = np.linalg.solve(Fk.T @ ki, ki.T @ yk_)
        pred = F[i] @ beta + K[i, keep] @ np.linalg.solve(Kk, yk_ - Fk @ beta)
        expected = (yk[i] - pred) * m.y_scale_[0]
        assert m.loo_residuals_[i, 0] == pytest.approx(expected, rel=1e-6, abs=1e-10)


def test_linear_trend_reproduces_a_plane_from_three_samples() -> None:
    X = np.array([[0.0, 0.5], [1.5, 2.5], [-0.5, 1.0]])
    plane = lambda X: 2.0 + 3.0 * X[:, 0] - 1.5 * X[:, 1]  # noqa: E731
    dy = np.tile([3.0, -1.5], (3, 1))
    m = GradientKriging(kernel="matern52", trend="linear", bounds=BOX).fit(X, plane(X), dy)
    Xt = latin_hypercube(30, BOX, seed=1)
    np.testing.assert_allclose(m.predict(Xt), plane(Xt), atol=1e-8)
    np.testing.assert_allclose(np.asarray(m.to_casadi()(Xt.T)).ravel(), plane(Xt), atol=1e-8)
    c = GradientKriging(kernel="matern52", trend="constant", bounds=BOX).fit(X, plane(X), dy)
    assert np.abs(c.predict(Xt) - plane(Xt)).max() > 1e-3  # the constant trend cannot
    a = GradientKriging(kernel="matern52", trend="auto", bounds=BOX).fit(X, plane(X), dy)
    assert a.trends_ == ("linear",)


def test_gradients_make_a_small_sample_accurate(data) -> None:
    X, y, dy = data
    Xt = latin_hypercube(400, BOX, seed=11)
    yt = _f(Xt)
    rmse_gek = np.sqrt(np.mean((GradientKriging(bounds=BOX).fit(X, y, dy).predict(Xt) - yt) ** 2))
    rmse_ok = np.sqrt(np.mean((Kriging(bounds=BOX).fit(X, y).predict(Xt) - yt) ** 2))
    assert rmse_gek < 0.2 * rmse_ok


def test_several_outputs_fit_separately(data) -> None:
    X, y, dy = data
    Y = np.column_stack([y, 2.0 * y + 1.0])
    DY = np.stack([dy, 2.0 * dy], axis=1)
    m = GradientKriging(kernel="gaussian", bounds=BOX).fit(X, Y, DY)
    Xt = latin_hypercube(20, BOX, seed=2)
    p = m.predict(Xt)
    assert p.shape == (20, 2)
    # same standardized data; the random extra starts differ per output
    np.testing.assert_allclose(p[:, 1], 2.0 * p[:, 0] + 1.0, atol=1e-3 * np.ptp(Y))
    assert np.asarray(m.to_casadi()(Xt.T)).shape == (2, 20)
    assert m.loo_rmse_pct().shape == (2,)


def test_bad_input_is_refused(data) -> None:
    X, y, dy = data
    with pytest.raises(ValueError, match="dy must have shape"):
        GradientKriging().fit(X, y, dy[:, :1])
    bad = dy.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="dy contains NaN"):
        GradientKriging().fit(X, y, bad)
    with pytest.raises(ValueError, match="trend='quadratic'"):
        GradientKriging(trend="quadratic").fit(X, y, dy)
    with pytest.raises(ValueError, match="kernel='rbf'"):
        GradientKriging(kernel="rbf").fit(X, y, dy)
    with pytest.raises(RuntimeError, match="not fitted"):
        GradientKriging().predict(X)
    with pytest.raises(ValueError, match="X must have shape"):
        GradientKriging(bounds=BOX).fit(X, y, dy).predict(X[:, :1])
