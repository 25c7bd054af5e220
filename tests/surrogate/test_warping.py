"""surrogate.HingeWarp and Kriging on warped inputs (kinks at known breakpoints)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from surrogate import HingeWarp, Kriging, load_model, save_model, to_casadi
from surrogate.sampling import latin_hypercube

WARP = HingeWarp(columns=(0, 1), breakpoints=(0.1, 0.0), widths=(0.002, 0.001))


def _kinked(X: np.ndarray) -> np.ndarray:
    """Two outputs with corners at x0 = 0.1 and x1 = 0 (like CD0(alpha), |delta_e|)."""
    x0, x1 = X[:, 0], X[:, 1]
    y1 = 0.5 * x0 + 2.0 * np.maximum(x0 - 0.1, 0.0) + 0.3 * np.abs(x1) + 0.2 * x0 * x1
    y2 = np.sin(2.0 * x0) + 0.8 * np.abs(x1)
    return np.column_stack([y1, y2])


BOUNDS = np.array([[-0.3, 0.4], [-0.3, 0.3]])


@pytest.fixture(scope="module")
def data() -> tuple[np.ndarray, np.ndarray]:
    X = latin_hypercube(30, BOUNDS, seed=3)
    return X, _kinked(X)


@pytest.fixture(scope="module")
def warped(data) -> Kriging:
    X, Y = data
    return Kriging(kernel="matern52", bounds=BOUNDS, warp=WARP).fit(X, Y)


def test_hinge_values_and_jacobian():
    x = np.array([[-0.5, 0.2], [0.1, 0.0], [0.7, -0.2]])
    z = WARP.apply(x)
    assert z.shape == (3, 4)
    np.testing.assert_array_equal(z[:, :2], x)
    # far from the corner: the exact ramp; at the corner: w ln 2
    assert z[0, 2] == pytest.approx(0.0, abs=1e-12) and z[2, 2] == pytest.approx(0.6, abs=1e-12)
    assert z[1, 2] == pytest.approx(0.002 * np.log(2.0), rel=1e-12)
    assert z[1, 3] == pytest.approx(0.001 * np.log(2.0), rel=1e-12)
    xs = ca.SX.sym("x", 2)
    f = ca.Function("w", [xs], [WARP.apply_casadi(xs)])
    jf = ca.Function("j", [xs], [ca.jacobian(WARP.apply_casadi(xs), xs)])
    pts = np.array([[0.0995, 0.0004], [0.3, -0.01], [-0.2, 0.2]])
    jac = WARP.jacobian(pts)
    for i, p in enumerate(pts):
        np.testing.assert_allclose(np.asarray(f(p)).ravel(), WARP.apply(p[None])[0], atol=1e-15)
        np.testing.assert_allclose(np.asarray(jf(p)), jac[i], atol=1e-12)
        h = 1e-7
        fd = np.column_stack(
            [
                (WARP.apply((p + h * e)[None])[0] - WARP.apply((p - h * e)[None])[0]) / (2 * h)
                for e in np.eye(2)
            ]
        )
        np.testing.assert_allclose(jac[i], fd, atol=1e-6)


def test_bad_warps_are_refused():
    with pytest.raises(ValueError, match="same length"):
        HingeWarp((0,), (0.0, 1.0), (0.1,))
    with pytest.raises(ValueError, match="w > 0"):
        HingeWarp((0,), (0.0,), (0.0,))
    with pytest.raises(ValueError, match="do not exist"):
        X = np.random.default_rng(0).uniform(size=(5, 2))
        Kriging(warp=HingeWarp((3,), (0.0,), (0.1,))).fit(X, np.ones(5))
    with pytest.raises(ValueError, match="HingeWarp or None"):
        Kriging(warp="hinge").fit(np.random.default_rng(0).uniform(size=(5, 2)), np.ones(5))


def test_warp_captures_the_kinks(data, warped):
    """Same samples, same kernel: the warp cuts the grid error by more than 5x."""
    X, Y = data
    plain = Kriging(kernel="matern52", bounds=BOUNDS).fit(X, Y)
    g = np.stack(np.meshgrid(np.linspace(-0.3, 0.4, 41), np.linspace(-0.3, 0.3, 41)), -1)
    G = g.reshape(-1, 2)
    exact = _kinked(G)
    rng = np.ptp(exact, axis=0)
    e_warp = np.sqrt(np.mean((warped.predict(G) - exact) ** 2, axis=0)) / rng
    e_plain = np.sqrt(np.mean((plain.predict(G) - exact) ** 2, axis=0)) / rng
    assert np.all(e_warp < e_plain / 5.0), (e_warp, e_plain)
    assert np.all(e_warp < 2e-3)
    assert warped.length_scale_.shape == (2, 4)  # one length scale per warped feature
    # still an interpolant of the raw samples
    np.testing.assert_allclose(warped.predict(X), Y, atol=1e-4)  # nugget for cond(R) < 1e10


def test_gradient_and_export_through_the_warp(warped):
    pts = np.array([[0.05, 0.12], [0.2, -0.1], [0.1004, 0.0003]])
    grad = warped.predict_gradient(pts)  # (3, 2 outputs, 2 inputs)
    h = 1e-6
    for j, e in enumerate(np.eye(2)):
        fd = (warped.predict(pts + h * e) - warped.predict(pts - h * e)) / (2 * h)
        np.testing.assert_allclose(grad[:, :, j], fd, rtol=1e-4, atol=1e-6)
    f = to_casadi(warped)  # the smoothness check passes through the warp
    xs = ca.SX.sym("x", 2)
    jf = ca.Function("j", [xs], [ca.jacobian(f(xs), xs)])
    for i, p in enumerate(pts):
        np.testing.assert_allclose(np.asarray(f(p)).ravel(), warped.predict(p[None])[0], atol=1e-12)
        np.testing.assert_allclose(np.asarray(jf(p)), grad[i], rtol=1e-8, atol=1e-10)


def test_with_data_and_persistence_keep_the_warp(data, warped, tmp_path):
    X, Y = data
    again = warped.with_data(X[:-1], Y[:-1])
    assert again.warp == WARP
    np.testing.assert_allclose(again.length_scale_, warped.length_scale_)
    path = save_model(warped, tmp_path / "m")
    loaded = load_model(path)
    assert loaded.warp == WARP and loaded.n_features_in_ == 2
    pts = latin_hypercube(20, BOUNDS, seed=9)
    np.testing.assert_array_equal(loaded.predict(pts), warped.predict(pts))
    np.testing.assert_array_equal(loaded.X_raw_unit_, warped.X_raw_unit_)
