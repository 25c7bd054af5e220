"""The two NLP speed paths give the same numbers as the plain ones: the defects of all
intervals in one vectorized call, and the JIT compilation of the model's derivatives."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.solver.collocation import HermiteSimpson, Radau, Trapezoidal


def _random_points(tr, nx: int = 4, seed: int = 0):
    rng = np.random.default_rng(seed)
    N, ni = tr.n_intervals, tr.n_interior_states
    X, FN = (ca.DM(rng.normal(size=(nx, N + 1))) for _ in range(2))
    XI, FI = (ca.DM(rng.normal(size=(nx, N * ni))) for _ in range(2))
    return X, XI, FN, FI


@pytest.mark.parametrize(
    "tr", [HermiteSimpson(6, np.arange(1, 7) / 21.0), Trapezoidal(5)], ids=["hs", "trapezoidal"]
)
def test_vectorized_defects_equal_the_per_interval_ones(tr):
    assert tr.elementwise_defects
    X, XI, FN, FI = _random_points(tr)
    h_row = ca.DM(12.5 * tr.mesh[None, :])
    fast = np.asarray(tr.all_defects(X, XI, FN, FI, h_row))
    tr.elementwise_defects = False  # the instance falls back to one call per interval
    slow = np.asarray(tr.all_defects(X, XI, FN, FI, h_row))
    assert fast.shape == slow.shape == (tr.n_interior_states * 4 + 4, tr.n_intervals)
    np.testing.assert_array_equal(fast, slow)  # the same operations, bit for bit
    # and both are the method's own formula, interval by interval
    k, ni, h = 2, tr.n_interior_states, float(h_row[0, 2])
    inner = slice(k * ni, (k + 1) * ni)
    ref = tr.defects(X[:, k], X[:, k + 1], XI[:, inner], FN[:, k], FN[:, k + 1], FI[:, inner], h)
    np.testing.assert_array_equal(np.asarray(ref).ravel(), slow[:, k])


def test_vectorized_defects_with_a_symbolic_final_time():
    tr = HermiteSimpson(4)
    X, XI, FN, FI = _random_points(tr, seed=1)
    tf = ca.MX.sym("tf")
    h_row = tf * ca.DM(tr.mesh[None, :])
    f_fast = ca.Function("fast", [tf], [tr.all_defects(X, XI, FN, FI, h_row)])
    tr.elementwise_defects = False
    f_slow = ca.Function("slow", [tf], [tr.all_defects(X, XI, FN, FI, h_row)])
    np.testing.assert_array_equal(np.asarray(f_fast(37.0)), np.asarray(f_slow(37.0)))
    jf, js = (ca.Function("j", [tf], [ca.jacobian(f(tf), tf)]) for f in (f_fast, f_slow))
    np.testing.assert_array_equal(np.asarray(jf(37.0)), np.asarray(js(37.0)))


def test_radau_keeps_the_per_interval_defects():
    tr = Radau(3, degree=3)
    assert not tr.elementwise_defects
    X, XI, FN, FI = _random_points(tr, seed=2)
    D = np.asarray(tr.all_defects(X, XI, FN, FI, ca.DM(9.0 * tr.mesh[None, :])))
    assert D.shape == (3 * 4, 3)


@pytest.mark.parametrize("levels, compiled", [(0, 1), (1, 2), (2, 3)])
def test_jit_derivatives_compile_that_many_levels(tmp_path, monkeypatch, levels, compiled):
    """Each level of derivative Functions that is compiled adds its object to the cache:
    the model (1), its Jacobian (level 1), the Jacobian's Jacobian (level 2)."""
    from ocp.solver.jit_cache import compiler_available, jit_cache_dir, jit_options

    if not compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("LANDING_OPT_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 2)
    f = ca.Function(f"f{levels}", [x], [ca.sin(x[0]) * x[1] ** 3], jit_options(derivatives=levels))
    x0 = np.array([0.3, 1.7])
    J = f.jacobian()
    H = J.jacobian()
    jac = np.asarray(J(x0, 0)).ravel()
    hess = np.asarray(H(x0, 0, 0)[0])
    np.testing.assert_allclose(jac, [np.cos(0.3) * 1.7**3, 3 * np.sin(0.3) * 1.7**2], rtol=1e-12)
    np.testing.assert_allclose(hess[0, 1], 3 * np.cos(0.3) * 1.7**2, rtol=1e-12)
    assert len(list(jit_cache_dir().glob("[0-9a-f]" * 64 + ".o"))) == compiled


@pytest.mark.parametrize("tr", [HermiteSimpson(5), Radau(4, degree=3)], ids=["hs", "radau"])
def test_interior_controls_interpolate_each_interval(tr):
    """The NLP's interior-point controls (built for all intervals at once) are
    ``U_k + t (U_k+1 - U_k)`` of their own interval, in interval-major order."""
    from ocp.solver.nlp import CollocationNLP, SolverOptions
    from ocp.solver.problem import Bounds, OptimalControlProblem

    x, u, p, v = ca.SX.sym("x", 2), ca.SX.sym("u", 2), ca.SX.sym("p", 0), ca.SX.sym("v", 0)
    prob = OptimalControlProblem(
        dynamics=ca.Function("f", [x, u, p], [ca.vertcat(x[1], u[0] - u[1] * x[0])]),
        x_bounds=Bounds.of(-10.0, 10.0, 2, "x"),
        u_bounds=Bounds.of(-1.0, 1.0, 2, "u"),
        x_scale=np.ones(2),
        u_scale=np.array([1.0, 2.0]),
        tf=3.0,
        lagrange=ca.Function("L", [x, u, v, p], [u[0] ** 2 + u[1] ** 2]),
    )
    nlp = CollocationNLP(prob, tr, SolverOptions(symbolic="MX", jit=False))
    z = np.random.default_rng(3).normal(size=nlp.n_z)
    _, UP, _ = nlp._points_fn(z, np.zeros(0))
    UP = np.asarray(UP)
    N = tr.n_intervals
    U = UP[:, : N + 1]
    expected = np.column_stack(
        [U[:, k] + t * (U[:, k + 1] - U[:, k]) for k in range(N) for t in np.asarray(tr.tau)]
    )
    np.testing.assert_array_equal(UP[:, N + 1 :], expected)
