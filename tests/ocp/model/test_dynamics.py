"""Physics checks of the 3-DoF equations of motion, trim and simulation."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.model.dynamics import LongitudinalDynamics, state_from_paper_variables
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trim import trim_glide
from tests.conftest import UniformWind

GAMMA = np.radians(-3.0)


@pytest.fixture(scope="module")
def trim(example_dyn):
    return trim_glide(example_dyn, 72.0, GAMMA, 400.0)


def test_trim_is_an_equilibrium(example_dyn, trim):
    xdot, out = example_dyn.evaluate(trim.state, trim.control, wind_scale=0.0)
    assert np.max(np.abs(xdot[2:])) < 1e-10
    assert xdot[0] == pytest.approx(72.0 * np.cos(GAMMA), rel=1e-12)
    assert out["alpha"] == pytest.approx(trim.alpha, abs=1e-12)
    assert out["gamma"] == pytest.approx(GAMMA, abs=1e-12)
    assert out["acc"] < 1e-9
    # In equilibrium the aerodynamic force balances the weight's body-normal part:
    # n = cos(theta) = 0.99696 here (cos(gamma) = 0.99863 and 1 are 100x the tolerance off).
    assert out["load_factor"] == pytest.approx(np.cos(trim.theta), abs=1e-5)


def test_load_factor_is_the_body_normal_specific_force(example_dyn):
    """n = -(a - g) . z_b / g0, with z_b = (sin theta, -cos theta) in (x, h): thrust acts
    along x_b and adds nothing.  Checked in a trimmed climb at theta = 12.1 deg, where
    n = cos(theta) = 0.9776 differs from cos(gamma) = 0.9976, cos(alpha) = 0.9899 and 1 by
    0.012 to 0.022, and at a state far from equilibrium (pitching, sinking, gusty)."""
    climb = trim_glide(example_dyn, 70.0, np.radians(4.0), 400.0)
    assert np.degrees(climb.theta) == pytest.approx(12.15, abs=0.01)
    _, out = example_dyn.evaluate(climb.state, climb.control, wind_scale=0.0)
    assert out["load_factor"] == pytest.approx(np.cos(climb.theta), abs=1e-6)
    for other in (np.cos(climb.gamma), np.cos(climb.alpha), 1.0):
        assert abs(other - np.cos(climb.theta)) > 0.01
    dyn = LongitudinalDynamics(example_dyn.aircraft, wind=UniformWind(-6.0, 2.0))
    x = climb.state + np.array([0.0, -50.0, 4.0, -6.0, 0.05, 0.03, -0.2])
    xdot, out = dyn.evaluate(x, climb.control + np.array([-0.05, 0.2]))
    theta, g0 = x[4], dyn.g0
    n = (-xdot[2] * np.sin(theta) + (xdot[3] + g0) * np.cos(theta)) / g0
    assert abs(n - np.cos(theta)) > 0.05  # not an equilibrium
    assert out["load_factor"] == pytest.approx(n, abs=1e-9)


def test_trimmed_glide_stays_on_glide_path(example_dyn, trim):
    sim = Simulator(example_dyn)
    traj = sim.run(trim.state, np.linspace(0.0, 10.0, 101), ControlHistory.constant(trim.control))
    # Straight line through the initial point at the trim path angle.
    dist = (traj["h"] - 400.0) * np.cos(GAMMA) - traj["x"] * np.sin(GAMMA)
    # Only the density gradient (+0.35 % over this 38 m descent) perturbs the glide: it
    # excites the phugoid slowly, 0.33 m after 10 s.  A sign error anywhere in the
    # equations gives metres within a second.
    assert np.max(np.abs(dist)) < 0.4
    assert np.max(np.abs(traj["V"] - 72.0)) < 0.06
    assert np.max(np.abs(traj["q"])) < 1e-3
    assert abs(dist[10]) < 0.01  # after 1 s


def test_trim_reports_infeasible_limits(example_dyn):
    with pytest.raises(ValueError, match="throttle"):
        trim_glide(example_dyn, 72.0, np.radians(12.0), 400.0)


def test_jacobians_match_central_differences(example_dyn, trim):
    dyn = LongitudinalDynamics(example_dyn.aircraft, wind=UniformWind(-5.0, -2.0))
    x = trim.state + np.array([10.0, 5.0, 1.0, -0.5, 0.01, 0.02, 0.05])
    u = trim.control + np.array([0.01, 0.1])
    xs, us = ca.SX.sym("x", 7), ca.SX.sym("u", 2)
    jac = ca.Function("J", [xs, us], [ca.jacobian(dyn.f(xs, us, 1.0), ca.vertcat(xs, us))])
    J = np.asarray(jac(x, u))
    z = np.concatenate([x, u])
    scale = np.maximum(np.abs(z), 1.0)
    fd = np.zeros_like(J)
    for i in range(z.size):
        step = 1e-6 * scale[i]
        zp, zm = z.copy(), z.copy()
        zp[i] += step
        zm[i] -= step
        fp = np.asarray(dyn.f(zp[:7], zp[7:], 1.0)).ravel()
        fm = np.asarray(dyn.f(zm[:7], zm[7:], 1.0)).ravel()
        fd[:, i] = (fp - fm) / (2 * step)
    np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-7)


def test_headwind_gust_increases_lift_at_fixed_attitude(example_aircraft, trim):
    calm = LongitudinalDynamics(example_aircraft)
    gust = LongitudinalDynamics(example_aircraft, wind=UniformWind(Wx=-8.0))
    _, o_calm = calm.evaluate(trim.state, trim.control)
    xdot, o_gust = gust.evaluate(trim.state, trim.control)
    lift = lambda o: o["qbar"] * o["CL"]  # noqa: E731
    assert o_gust["V"] > o_calm["V"] + 7.0
    assert lift(o_gust) > 1.1 * lift(o_calm)
    assert xdot[3] > 0.5  # the aircraft is pushed upwards


def test_downdraft_lowers_the_path(example_aircraft, trim):
    t = np.linspace(0.0, 15.0, 151)
    u = ControlHistory.constant(trim.control)
    calm = Simulator(LongitudinalDynamics(example_aircraft)).run(trim.state, t, u)
    down = Simulator(LongitudinalDynamics(example_aircraft, wind=UniformWind(Wh=-6.0)))
    x0 = trim.state.copy()
    x0[3] += -6.0  # enters the downdraft already sinking with the air mass
    traj = down.run(x0, t, u)
    assert traj["h"][-1] < calm["h"][-1] - 50.0
    # In a uniform air mass the air-relative motion is the same except for the density
    # seen at the (lower) altitude: alpha histories agree to a few 1e-4 rad.
    np.testing.assert_allclose(traj["alpha"], calm["alpha"], atol=1e-3)
    np.testing.assert_allclose(traj["alpha"][:5], calm["alpha"][:5], atol=2e-5)


def test_wind_scale_zero_is_still_air(example_aircraft, trim):
    windy = LongitudinalDynamics(example_aircraft, wind=UniformWind(-10.0, -3.0))
    calm = LongitudinalDynamics(example_aircraft)
    a, _ = windy.evaluate(trim.state, trim.control, wind_scale=0.0)
    b, _ = calm.evaluate(trim.state, trim.control)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_paper_variables_map_to_a_consistent_state(example_aircraft):
    wind = UniformWind(-7.0, -1.5)
    dyn = LongitudinalDynamics(example_aircraft, wind=wind)
    x0 = state_from_paper_variables(
        alpha0=np.radians(4.0), mach0=0.21, theta0=np.radians(1.0), h0=450.0, wind=wind
    )
    _, out = dyn.evaluate(x0, np.array([-0.05, 0.4]))
    assert out["alpha"] == pytest.approx(np.radians(4.0), abs=1e-12)
    assert out["mach"] == pytest.approx(0.21, abs=1e-12)
    assert x0[4] == pytest.approx(np.radians(1.0))
    with pytest.raises(ValueError, match="mach0"):
        state_from_paper_variables(0.05, 1.5, 0.0, 300.0)


def test_spool_lag_time_constants(example_aircraft, trim):
    dyn = LongitudinalDynamics(example_aircraft)
    sim = Simulator(dyn)
    ac = example_aircraft
    for step, tau in ((+0.3, ac.thrust.tau_up_s), (-0.15, ac.thrust.tau_down_s)):
        u = ControlHistory.constant(trim.control + np.array([0.0, step]))
        traj = sim.run(trim.state, np.array([0.0, tau]), u)
        reached = (traj["power"][-1] - trim.throttle) / step
        assert reached == pytest.approx(1 - np.exp(-1), abs=0.02)


def test_control_history_linear_and_constant():
    h = ControlHistory(np.array([0.0, 1.0, 2.0]), np.array([[0, 0], [1, 2], [1, 2.0]]))
    np.testing.assert_allclose(h(0.5), [0.5, 1.0])
    c = ControlHistory(h.t, h.u, kind="constant")
    np.testing.assert_allclose(c(0.999), [0.0, 0.0])
    np.testing.assert_allclose(c(5.0), [1.0, 2.0])
    with pytest.raises(ValueError, match="increasing"):
        ControlHistory(np.array([0.0, 0.0]), np.zeros((2, 2)))
