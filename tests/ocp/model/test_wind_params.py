"""Wind-model parameters as entries of the dynamics' parameter vector (NLP parameters)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.jsbsim.b737 import load_jsbsim_737
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.wind_models import KWMicroburst, OsegueraBowles


@pytest.fixture(scope="module")
def ac():
    return load_jsbsim_737()


X = np.array([2200.0, 180.0, 66.0, -3.5, 0.03, 0.0, 0.5])
U = np.array([-0.12, 0.5])


def test_symbolic_parameters_reproduce_the_baked_model(ac) -> None:
    wind = KWMicroburst(KW=15.0, X1=1000.0, XL=3000.0)
    baked = LongitudinalDynamics(ac, wind)
    para = LongitudinalDynamics(ac, KWMicroburst(), wind_params=("KW", "X1", "XL"))
    assert para.n_p == 4 and para.param_names == ("wind_scale", "KW", "X1", "XL")
    p = para.param_vector(1.0, KW=15.0, X1=1000.0, XL=3000.0)
    np.testing.assert_allclose(
        np.asarray(para.f(X, U, p)).ravel(), np.asarray(baked.f(X, U, 1.0)).ravel(), rtol=1e-12
    )
    # the model's own values are the defaults
    np.testing.assert_array_equal(para.param_vector(0.5), [0.5, 15.0, 1500.0, 4000.0])
    xdot, out = para.evaluate(X, U, wind_scale=1.0)
    assert np.all(np.isfinite(xdot)) and out["V"] > 0.0
    with pytest.raises(ValueError, match="not among wind_params"):
        para.param_vector(1.0, h_top=500.0)


def test_derivative_with_respect_to_the_strength_matches_finite_differences(ac) -> None:
    para = LongitudinalDynamics(ac, KWMicroburst(X1=1000.0, XL=3000.0), wind_params=("KW",))
    p = ca.SX.sym("p", 2)
    jac = ca.Function("j", [p], [ca.jacobian(para.f(X, U, p), p)])
    d = np.asarray(jac([1.0, 15.0]))[:, 1]
    h = 1e-4
    fd = (
        np.asarray(para.f(X, U, [1.0, 15.0 + h])) - np.asarray(para.f(X, U, [1.0, 15.0 - h]))
    ).ravel() / (2 * h)
    np.testing.assert_allclose(d, fd, rtol=1e-6, atol=1e-9)
    assert abs(d[2]) > 1e-3  # the strength really moves the along-track acceleration


def test_simulation_and_still_air_with_parametric_dynamics(ac) -> None:
    wind = KWMicroburst(KW=15.0, X1=1000.0, XL=3000.0)
    baked = LongitudinalDynamics(ac, wind)
    para = LongitudinalDynamics(ac, wind, wind_params=("KW",))
    t = np.linspace(0.0, 5.0, 51)
    a = Simulator(baked).run(X, t, ControlHistory.constant(U))
    b = Simulator(para).run(X, t, ControlHistory.constant(U))
    np.testing.assert_allclose(b.states, a.states, rtol=1e-9, atol=1e-9)


def test_parameters_that_cannot_be_symbolic_and_bad_names_are_refused(ac) -> None:
    with pytest.raises(ValueError, match="no parameter KV"):
        LongitudinalDynamics(ac, KWMicroburst(), wind_params=("KV",))
    with pytest.raises(ValueError, match="cannot all be symbolic"):
        LongitudinalDynamics(ac, OsegueraBowles(), wind_params=("zstar",))  # math.log of it
    with pytest.raises(ValueError, match="need a wind model"):
        LongitudinalDynamics(ac, None, wind_params=("KW",))
    ob = LongitudinalDynamics(ac, OsegueraBowles(), wind_params=("u_max", "x_core"))
    assert ob.n_p == 3


def test_the_landing_ocp_with_wind_parameters_solves_each_wind_of_the_family(ac) -> None:
    """One NLP with KW, X1, XL as parameters gives, for each parameter value, the optimum
    of the NLP built for that wind (same entry, mesh and options) and re-simulates in
    it as that NLP's optimum does; the default values are the model's."""
    from ocp.landing.problem import PARAM_NAMES, LandingOCP, LandingOptions
    from ocp.landing.solution import make_solution, resimulate
    from ocp.model.objectives import ObjectiveSpec
    from ocp.model.trim import trim_glide
    from ocp.solver.collocation import HermiteSimpson
    from ocp.solver.nlp import SolverOptions

    opts = LandingOptions(duration=40.0)
    sx = SolverOptions(symbolic="SX")
    base = KWMicroburst(KW=15.0, X1=1000.0, XL=3000.0)
    para_dyn = LongitudinalDynamics(ac, base, wind_params=("KW", "X1", "XL"))
    para = LandingOCP(para_dyn, ObjectiveSpec(), opts, HermiteSimpson(20), sx)
    assert para.param_names == (*PARAM_NAMES, "KW", "X1", "XL")
    tr = trim_glide(LongitudinalDynamics(ac), 72.0, -0.0524, 300.0)
    x0 = np.array(tr.state, float)
    for values in ({}, {"KW": 10.0, "X1": 500.0}, {"KW": 20.0, "XL": 2500.0}):
        wind = KWMicroburst(**{"KW": 15.0, "X1": 1000.0, "XL": 3000.0, **values})
        baked = LandingOCP(
            LongitudinalDynamics(ac, wind), ObjectiveSpec(), opts, HermiteSimpson(20), sx
        )
        pb = baked.params(x0, tr.control[0], tr.control[1])
        pp = para.params(x0, tr.control[0], tr.control[1], wind_values=values)
        np.testing.assert_array_equal(pp[: len(PARAM_NAMES)], pb)
        np.testing.assert_array_equal(para.dynamics_params(pp)[1:], [wind.KW, wind.X1, wind.XL])
        rb, rp = baked.solve(pb), para.solve(pp)
        assert rb.success and rp.success, (rb.status, rp.status)
        assert rp.objective == pytest.approx(rb.objective, rel=1e-4)  # IPOPT tol 1e-7
        np.testing.assert_allclose(rp.x_nodes, rb.x_nodes, rtol=1e-3, atol=1e-3)
        # re-simulated in its own wind: the same discretization error as the baked NLP's
        check = resimulate(para, make_solution(para, rp))
        ref = resimulate(baked, make_solution(baked, rb))
        assert check.max_dh_m == pytest.approx(ref.max_dh_m, abs=0.02), values
    with pytest.raises(ValueError, match="not among wind_params"):
        para.params(x0, tr.control[0], tr.control[1], wind_values={"h_top": 100.0})
