"""The constraint Jacobian and Lagrangian Hessian assembled from the per-point model's
derivatives (``ocp.solver.structured``) equal CasADi's automatic differentiation of the
whole NLP graph, pattern and values, and IPOPT finds the same optimum with them."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from ocp.solver.collocation import HermiteSimpson, Radau, Trapezoidal
from ocp.solver.nlp import CollocationNLP, Guess, SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem
from tests.conftest import TINY


def _ad_derivatives(nlp: CollocationNLP) -> tuple[ca.Function, ca.Function]:
    """CasADi's own Jacobian and upper-triangular Lagrangian Hessian of the NLP graph."""
    z, p, f, g = (nlp._nlp[k] for k in ("x", "p", "f", "g"))
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", nlp.n_g)
    jac = ca.Function("ad_jac", [z, p], [ca.jacobian(g, z)])
    lag = lf * f + ca.dot(lg, g)
    hess = ca.Function("ad_hess", [z, p, lf, lg], [ca.triu(ca.hessian(lag, z)[0])])
    return jac, hess


def _assert_equal_to_ad(nlp: CollocationNLP, params: np.ndarray, seed: int = 0) -> None:
    S = nlp._structured
    assert S is not None
    jac, hess = _ad_derivatives(nlp)
    assert S.jac_g.sparsity_out(1) == jac.sparsity_out(0)
    assert S.hess_lag.sparsity_out(0) == hess.sparsity_out(0)
    rng = np.random.default_rng(seed)
    lo, hi = np.nan_to_num(nlp._lbz, neginf=-2.0), np.nan_to_num(nlp._ubz, posinf=2.0)
    for _ in range(2):
        z = lo + (hi - lo) * rng.uniform(0.2, 0.8, nlp.n_z)
        lam = rng.normal(size=nlp.n_g)
        sigma = float(rng.uniform(0.5, 2.0))
        a, b = (np.asarray(ca.densify(m)) for m in (jac(z, params), S.jac_g(z, params)[1]))
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())
        g_ad = np.asarray(nlp._g_fn(z, params)).ravel()
        np.testing.assert_allclose(np.asarray(S.jac_g(z, params)[0]).ravel(), g_ad, rtol=1e-12)
        a = np.asarray(ca.densify(hess(z, params, sigma, lam)))
        b = np.asarray(ca.densify(S.hess_lag(z, params, sigma, lam)))
        assert np.abs(a).max() > 0.0
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())


def _min_time_problem() -> OptimalControlProblem:
    """Steer a point with nonlinear drag to a target in minimum time plus control effort:
    a free final time (the outer graph's cross terms tf x F), a path constraint, a running
    cost, boundary conditions and an interior gate."""
    x, u, v, p = ca.SX.sym("x", 3), ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    vel, th = x[1], x[2]
    dyn = ca.vertcat(vel * ca.cos(th), p[0] * ca.cos(u[0]) - 0.1 * vel**2, u[0] - 0.2 * th)
    x0, xf = ca.SX.sym("x0", 3), ca.SX.sym("xf", 3)
    u0, uf = ca.SX.sym("u0", 1), ca.SX.sym("uf", 1)
    return OptimalControlProblem(
        dynamics=ca.Function("f", [x, u, p], [dyn]),
        x_bounds=Bounds.of([-1.0, 0.0, -1.5], [20.0, 10.0, 1.5], 3, "x"),
        u_bounds=Bounds.of(-1.0, 1.0, 1, "u"),
        x_scale=np.array([10.0, 2.0, 1.0]),
        u_scale=np.array([1.0]),
        tf="T",
        v_bounds=Bounds.of(0.5, 50.0, 1, "v"),
        v_scale=np.array([5.0]),
        path=ca.Function("c", [x, u, v, p], [ca.vertcat(vel * ca.sin(th) + 0.5 * u[0] ** 2)]),
        path_bounds=Bounds.of(-2.0, 2.0, 1, "c"),
        lagrange=ca.Function("L", [x, u, v, p], [0.01 * u[0] ** 2 + 0.001 * vel**2 * th**2]),
        mayer=ca.Function("m", [x0, xf, v, p], [v[0]]),
        boundary=ca.Function(
            "b", [x0, xf, u0, uf, v, p], [ca.vertcat(x0, xf[0] - 10.0, uf[0] * xf[2])]
        ),
        boundary_bounds=Bounds.of([0.0, 0.0, 0.0, 0.0, -0.5], [0.0, 0.0, 0.0, 0.0, 0.5], 5, "b"),
        interior=ca.Function("i", [x0, v, p], [ca.vertcat(x0[1] * x0[2])]),
        interior_bounds=Bounds.of(-5.0, 5.0, 1, "i"),
        interior_fraction=0.5,
        static_names=("T",),
    )


@pytest.mark.parametrize(
    "tr",
    [HermiteSimpson(8), Trapezoidal(8), Radau(4, degree=3)],
    ids=["hermite-simpson", "trapezoidal", "radau"],
)
def test_free_final_time_problem_matches_casadi_ad_and_its_optimum(tr) -> None:
    pr = _min_time_problem()
    fast = CollocationNLP(pr, tr)
    plain = CollocationNLP(pr, tr, SolverOptions(structured_derivatives=False))
    assert plain._structured is None
    params = np.array([1.5])
    _assert_equal_to_ad(fast, params)
    guess = Guess(np.array([0.0, 1.0]), np.array([[0, 0, 0], [10, 2, 0]]), np.zeros((2, 1)), [8.0])
    a, b = fast.solve(params, guess), plain.solve(params, guess)
    assert a.success and b.success, (a.status, b.status)
    assert a.objective == pytest.approx(b.objective, rel=1e-6)
    np.testing.assert_allclose(a.v, b.v, rtol=1e-5)


def test_landing_ocp_with_wind_parameters_matches_casadi_ad(tmp_path) -> None:
    from ocp.landing.objective import Objective
    from ocp.landing.recipe import build_landing_ocp
    from ocp.scenario import load_scenario

    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    setup = build_landing_ocp(load_scenario(path), wind_params=("KW", "X1"))
    p = setup.params(objective=Objective.weighted(0.7), wind_values={"KW": 18.0, "X1": 600.0})
    _assert_equal_to_ad(setup.ocp.nlp, p, seed=3)
    res = setup.ocp.solve(p)
    assert res.success, res.status
    # the same optimum with CasADi's own derivatives (rounding apart)
    plain = CollocationNLP(
        setup.ocp.nlp.problem,
        setup.ocp.nlp.transcription,
        replace(setup.ocp.nlp.options, structured_derivatives=False),
    )
    ref = plain.solve(p, setup.ocp.default_guess(p))
    assert ref.success
    assert res.objective == pytest.approx(ref.objective, rel=1e-5, abs=1e-9)
