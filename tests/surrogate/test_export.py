"""Tests of surrogate.export (CasADi export, smoothness check, persistence)."""

import pickle

import casadi as ca
import numpy as np
import pytest

from surrogate import (
    GaussianKernel,
    Kriging,
    NotSmoothError,
    check_smoothness,
    latin_hypercube,
    load_function,
    load_model,
    save_model,
    to_casadi,
)

BOX = np.array([[-5.0, 15.0], [0.2, 0.6], [-0.3, 0.3]])  # e.g. deg, Mach, rad


def source(X):
    u = (X - BOX[:, 0]) / (BOX[:, 1] - BOX[:, 0])
    return np.c_[
        0.1 + np.sin(2.5 * u[:, 0]) * (1 + 0.3 * u[:, 1]),
        0.02 + 0.05 * u[:, 0] ** 2 + 0.01 * u[:, 2],
        -0.1 * u[:, 0] + 0.2 * np.cos(3 * u[:, 2]),
    ]


@pytest.fixture(scope="module", params=["gaussian", "matern52"])
def model(request):
    X = latin_hypercube(45, BOX, seed=3, optimization="random-cd")
    return Kriging(kernel=request.param, bounds=BOX).fit(X, source(X))


@pytest.fixture(scope="module")
def points():
    return latin_hypercube(40, BOX, seed=21)


def test_export_matches_predict(model, points):
    f = to_casadi(model, with_std=True)
    mean, std = f.map(points.shape[0])(points.T)
    pm, ps = model.predict(points, return_std=True)
    rng_y = np.ptp(model.y_train_, axis=0)
    assert np.max(np.abs(np.asarray(mean).T - pm) / rng_y) < 1e-10
    assert np.max(np.abs(np.asarray(std).T - ps) / rng_y) < 1e-8
    assert f.size1_out(0) == 3 and f.size1_in(0) == 3
    assert f.name_in() == ["x"] and f.name_out() == ["mean", "std"]
    # method form gives the same function values
    np.testing.assert_allclose(np.asarray(model.to_casadi()(points[0])).ravel(), pm[0], atol=1e-12)


def test_graph_is_small(model):
    f = to_casadi(model)
    n, d, m = 45, 3, 3
    per_sample = 5 if model.kernel_.name == "gaussian" else 25  # kernel profile ops
    # O(n d) shared + per output: O(n d) matrix-vector product and the kernel profile
    assert f.n_instructions() < 4 * n * d + m * (3 * n * d + per_sample * n) + 100


def test_jacobian_matches_fd(model, points):
    f = to_casadi(model)
    x = ca.SX.sym("x", 3)
    jac = ca.Function("J", [x], [ca.jacobian(f(x), x)])
    width = BOX[:, 1] - BOX[:, 0]
    for p in points[:6]:
        J = np.asarray(jac(p))
        fd = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-4 * width[j]  # rounding noise of f (~1e-11 at cond 1e10) / h
            fd[:, j] = (np.asarray(f(p + e)) - np.asarray(f(p - e))).ravel() / (2 * e[j])
        np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-6 * np.abs(J).max())
        np.testing.assert_allclose(J, model.predict_gradient(p[None])[0], rtol=1e-9, atol=1e-12)


def test_hessian_symmetric_and_matches_fd_of_jacobian(model, points):
    f = to_casadi(model)
    x = ca.SX.sym("x", 3)
    y0 = f(x)[0]
    hess = ca.Function("H", [x], [ca.hessian(y0, x)[0]])
    grad = ca.Function("g", [x], [ca.gradient(y0, x)])
    width = BOX[:, 1] - BOX[:, 0]
    for p in np.vstack([points[:4], model.X_train_[:2]]):  # also exactly at samples
        H = np.asarray(hess(p))
        assert np.all(np.isfinite(H))
        np.testing.assert_allclose(H, H.T, rtol=1e-10, atol=1e-12 * np.abs(H).max())
        fd = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-4 * width[j]
            fd[:, j] = (np.asarray(grad(p + e)) - np.asarray(grad(p - e))).ravel() / (2 * e[j])
        np.testing.assert_allclose(H, fd, rtol=1e-4, atol=1e-5 * np.abs(H).max())


def test_smoothness_check_passes_for_good_model(model):
    rep = check_smoothness(model)
    assert rep.ok and np.all(rep.max_error < 1e-10)


def _no_conditioning(k, floor, max_condition):
    """Stand-in for raise_nugget that keeps the floor (what an unguarded fit would do)."""
    from scipy.linalg import cho_factor

    r = k + floor * np.eye(k.shape[0])
    c = float(np.linalg.cond(r))
    return floor, c, c, 0, cho_factor(r, lower=True)


def test_ill_conditioned_model_is_not_exportable(monkeypatch):
    # the fit itself cannot produce cond(R) > ~1/(4 n eps) (eigenvalue error margin of
    # raise_nugget), so the guard is bypassed to build the ill-conditioned model
    import surrogate.kriging as kriging_module

    monkeypatch.setattr(kriging_module, "raise_nugget", _no_conditioning)
    X = np.linspace(0.0, 1.0, 40)[:, None]
    y = np.sin(5 * X[:, 0])
    bad = Kriging(
        kernel=GaussianKernel(length_scale=1.0), optimizer=None, nugget=1e-15, max_condition=1e18
    ).fit(X, y)
    assert bad.condition_number_[0] > 1e15
    rep = check_smoothness(bad)
    assert not rep.ok and rep.max_error[0] > 1e-8
    with pytest.raises(NotSmoothError, match="not exportable.*not smooth.*cond\\(R\\)"):
        to_casadi(bad)
    with pytest.raises(ValueError):  # NotSmoothError is a ValueError
        bad.to_casadi()
    f = to_casadi(bad, check_smoothness=False)  # explicit opt-out still possible
    assert f.n_instructions() > 0


def test_save_load_model_and_function(model, points, tmp_path):
    p = save_model(model, tmp_path / "aero", with_function=True, with_std=True)
    assert p.suffix == ".npz" and p.with_suffix(".casadi").exists()
    m2 = load_model(p)
    np.testing.assert_array_equal(m2.predict(points), model.predict(points))
    np.testing.assert_array_equal(
        m2.predict(points, return_std=True)[1], model.predict(points, return_std=True)[1]
    )
    assert m2.fit_report_ == model.fit_report_
    m3 = m2.with_data(m2.X_train_[:-1], m2.y_train_[:-1])  # hyperparameters reused
    np.testing.assert_array_equal(m3.length_scale_, model.length_scale_)
    f = load_function(p)
    mean, std = f(points[0])
    np.testing.assert_allclose(np.asarray(mean).ravel(), model.predict(points[:1])[0], atol=1e-12)
    g = ca.Function.load(str(p.with_suffix(".casadi")))
    assert g.n_instructions() == f.n_instructions()


def test_pickle_model_and_function(model, points):
    m2 = pickle.loads(pickle.dumps(model))
    np.testing.assert_array_equal(m2.predict(points), model.predict(points))
    f2 = pickle.loads(pickle.dumps(to_casadi(m2)))
    np.testing.assert_allclose(
        np.asarray(f2(points[0])).ravel(), model.predict(points[:1])[0], atol=1e-12
    )


def test_single_output_function_is_scalar():
    X = latin_hypercube(20, BOX, seed=1)
    m = Kriging().fit(X, source(X)[:, 0])
    f = to_casadi(m)
    assert f.size_out(0) == (1, 1)
    assert float(f(X[3])) == pytest.approx(float(m.predict(X[3:4])[0]), abs=1e-10)


def _analytic_hessian(model, x, k=0):
    """Hessian of output k of the mean from the closed forms f'(s), f''(s) (raw inputs)."""
    u = (x - model.input_lower_) / model.input_width_
    kern = model.kernels_[k]
    ls2 = model.length_scale_[k] ** 2
    diff = u - model.X_unit_
    s = np.sum(diff**2 / ls2, axis=1)
    a = np.sqrt(5.0 * s + 1e-10)
    if kern.name == "matern52":
        f1, f2 = -(5.0 / 6.0) * (1.0 + a) * np.exp(-a), (25.0 / 12.0) * np.exp(-a)
    else:
        f1, f2 = -0.5 * np.exp(-0.5 * s), 0.25 * np.exp(-0.5 * s)
    ds = 2.0 * diff / ls2
    H = np.einsum("i,i,ij,il->jl", model.gamma_[k], f2, ds, ds)
    H += np.diag(2.0 / ls2) * float(model.gamma_[k] @ f1)
    return model.y_scale_[k] * H / np.outer(model.input_width_, model.input_width_)


def test_matern_hessian_exact_at_and_near_samples():
    """No Taylor branch: the AD Hessian equals the analytic one at samples to ~1e-8."""
    X = latin_hypercube(30, BOX, seed=3, optimization="random-cd")
    model = Kriging(kernel="matern52", bounds=BOX).fit(X, source(X))
    f = to_casadi(model)
    x = ca.SX.sym("x", 3)
    hess = ca.Function("H", [x], [ca.hessian(f(x)[0], x)[0]])
    rng = np.random.default_rng(0)
    width = BOX[:, 1] - BOX[:, 0]
    pts = [model.X_train_[i] for i in range(5)]
    pts += [
        model.X_train_[i] + 10.0**-e * width * rng.standard_normal(3)
        for i, e in zip(range(5), (3, 6, 9, 12, 15), strict=True)
    ]
    for p in pts:
        H, Ha = np.asarray(hess(p)), _analytic_hessian(model, p)
        np.testing.assert_allclose(H, Ha, rtol=0, atol=3e-8 * np.abs(Ha).max())


def test_matern_export_has_no_branch():
    X = latin_hypercube(20, BOX, seed=3)
    model = Kriging(kernel="matern52", bounds=BOX).fit(X, source(X))
    gauss = Kriging(kernel="gaussian", bounds=BOX).fit(X, source(X))
    f, g = to_casadi(model), to_casadi(gauss)
    assert "if_else" not in str(f.expand()) and "?" not in str(f)
    assert f.n_instructions() < 1.6 * g.n_instructions()
