"""The NMPC under real sensing: its stall penalty, taken from the plant's stall angle, and
its warm solves through turbulence and noisy air data (``ocp.guidance.nmpc``)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest


@pytest.fixture(scope="module")
def start():
    pytest.importorskip("jsbsim")
    from ocp.guidance.flight import approach_start
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario

    sc = load_scenario()
    return approach_start(sc.approach, LongitudinalDynamics(sc.aircraft())), sc


def test_stall_penalty_starts_at_the_plant_stall_less_the_margin() -> None:
    """The penalty's limit is the JSBSim 737's CLmax angle (13.2 deg) less the margin;
    its slope is positive everywhere, about ``weight / width`` past the limit and
    negligible well below it."""
    from ocp.guidance.nmpc import NMPC, NMPCSettings, plant_stall_alpha_rad, stall_penalty

    pytest.importorskip("jsbsim")
    stall = plant_stall_alpha_rad()
    assert math.degrees(stall) == pytest.approx(13.2, abs=0.2)
    s = NMPCSettings()
    limit = NMPC.alpha_limit_rad(s)
    assert limit == pytest.approx(stall - s.stall_margin_rad)
    assert NMPC.alpha_limit_rad(NMPCSettings(alpha_stall_rad=0.25, stall_margin_rad=0.02)) == (
        pytest.approx(0.23)
    )
    a = ca.SX.sym("a")
    pen = stall_penalty(a, limit, s.stall_width_rad, s.stall_weight)
    slope = ca.Function("d", [a], [ca.gradient(pen, a)])
    value = ca.Function("v", [a], [pen])
    w = s.stall_width_rad
    grid = limit + w * np.linspace(-8.0, 4.0, 49)
    d = np.array([float(slope(v)) for v in grid])
    assert np.all(d > 0.0) and np.all(np.diff(d) > 0.0)  # one-sided, convex
    assert float(slope(limit + w)) > s.stall_weight / w  # a wall past the limit
    assert float(value(limit - 5.0 * w)) < 1e-3 * s.stall_weight  # quiet below it
    with pytest.raises(ValueError, match="stall_margin_rad"):
        NMPCSettings(stall_margin_rad=-0.01)
    with pytest.raises(ValueError, match="spool_width"):
        NMPCSettings(spool_width=0.0)


def test_the_nmpc_cost_rises_with_alpha_past_the_plant_limit(start) -> None:
    """In the NMPC's own running cost, pitching up the trimmed state (alpha up, nothing
    else the cost sees changes) costs nothing at the approach's alpha and steeply once
    alpha passes the plant's stall less the margin."""
    from ocp.guidance.nmpc import (
        NMPC,
        WIND_PARAMS,
        ControllerWind,
        NMPCParams,
        NMPCSettings,
        controller_aircraft,
    )
    from ocp.model.dynamics import OUTPUT_NAMES, LongitudinalDynamics

    st, sc = start
    s = NMPCSettings()
    ac = controller_aircraft(sc.aircraft(), s.spool_width)
    dyn = LongitudinalDynamics(ac, ControllerWind(), wind_params=WIND_PARAMS)
    ocp = NMPC._problem(dyn, ac, st.reference, s)
    ref = st.reference
    x0 = np.array(st.plan.states[0], float)
    p = NMPCParams(x0=tuple(x0), delta_e0=ref.delta_e0_rad, throttle0=ref.throttle0).pack()
    u = np.array([ref.delta_e0_rad, ref.throttle0])
    pd = np.array([1.0, *p[-len(WIND_PARAMS) :]])

    def alpha_and_cost(theta: float) -> tuple[float, float]:
        xs = x0.copy()
        xs[4] = theta
        y = np.asarray(dyn.outputs(xs, u, pd), float).ravel()
        L = float(ocp.lagrange(np.concatenate([xs, u]), np.zeros(2), np.zeros(0), p))
        return float(y[OUTPUT_NAMES.index("alpha")]), L

    def slope(theta: float) -> float:
        return (alpha_and_cost(theta + 1e-4)[1] - alpha_and_cost(theta - 1e-4)[1]) / 2e-4

    limit = NMPC.alpha_limit_rad(s)
    a_trim, _ = alpha_and_cost(x0[4])
    assert a_trim < limit - 0.05
    past = x0[4] + (limit + s.stall_width_rad - a_trim)  # alpha one width past the limit
    assert alpha_and_cost(past)[0] == pytest.approx(limit + s.stall_width_rad, abs=1e-6)
    assert abs(slope(x0[4])) < 1.0
    assert slope(past) > s.stall_weight / s.stall_width_rad


@pytest.mark.slow
def test_a_sensed_nmpc_flight_keeps_its_plans(start) -> None:
    """Draw 0 of seed 0 with its sensors and turbulence, plans delayed by the solve time:
    the warm solves converge (with the plant's spool switch in the controller's model a
    third of the samples hit the iteration cap and kept the previous plan)."""
    from ocp.guidance.draws import microburst_draw
    from ocp.guidance.nmpc import NMPC, NMPCSettings, fly_nmpc
    from ocp.guidance.sensing import SensingModel

    st, sc = start
    ap = sc.approach
    wind = microburst_draw(0, 0, ap.x0, st.x_threshold_m).wind()
    sensors = SensingModel().draw(0, 0)
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings())
    f = fly_nmpc(nmpc, st, wind, sensors=sensors, latency=True)
    law = f.law
    assert not f.outcome.crashed and f.outcome.stabilized
    assert law.fallbacks <= 0.02 * len(law.solve_ms)
    assert np.median(law.iterations) <= 5
