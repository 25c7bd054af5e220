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


def test_speed_floor_penalty_is_a_wall_below_the_floor() -> None:
    """The airspeed floor mirrors the stall penalty: its slope is negative everywhere (the
    cost rises as the airspeed falls), about ``-weight / width`` one width below the floor
    and negligible a few widths above it; the default floor is 5 kt below V_ref."""
    from ocp.guidance.nmpc import KT, NMPCSettings, speed_floor_penalty

    s = NMPCSettings()
    assert s.speed_floor_mps == pytest.approx(5.0 * KT)
    assert not s.descent_bounds
    floor, w, weight = 70.0, s.speed_floor_width_mps, s.speed_floor_weight
    V = ca.SX.sym("V")
    pen = speed_floor_penalty(V, floor, w, weight)
    slope = ca.Function("d", [V], [ca.gradient(pen, V)])
    value = ca.Function("v", [V], [pen])
    grid = floor + w * np.linspace(-4.0, 8.0, 49)
    d = np.array([float(slope(v)) for v in grid])
    assert np.all(d < 0.0) and np.all(np.diff(d) > 0.0)  # one-sided, convex
    assert float(slope(floor - w)) < -weight / w
    assert float(value(floor - w)) == pytest.approx(weight * math.log1p(math.e) ** 2)
    assert float(value(floor + 5.0 * w)) < 1e-3 * weight
    with pytest.raises(ValueError, match="speed_floor_mps"):
        NMPCSettings(speed_floor_mps=-1.0)
    with pytest.raises(ValueError, match="speed_floor_width_mps"):
        NMPCSettings(speed_floor_width_mps=0.0)


def test_the_nmpc_cost_rises_below_the_speed_floor_and_its_descent_is_unbounded(
    start,
) -> None:
    """In the NMPC's own running cost, slowing the trimmed state (the ground speed, so the
    airspeed, down; the height unchanged) costs little near V_ref and steeply below V_ref
    less the floor; the predicted height and sink rate are not bounded below unless
    ``descent_bounds`` asks for the envelope's bounds."""
    from ocp.guidance.nmpc import (
        NMPC,
        WIND_PARAMS,
        ControllerWind,
        NMPCParams,
        NMPCSettings,
        controller_aircraft,
    )
    from ocp.model.dynamics import OUTPUT_NAMES, LongitudinalDynamics
    from ocp.model.landing_model import AUG_STATE_NAMES

    st, sc = start
    ref = st.reference
    x0 = np.array(st.plan.states[0], float)
    u = np.array([ref.delta_e0_rad, ref.throttle0])
    p = NMPCParams(x0=tuple(x0), delta_e0=ref.delta_e0_rad, throttle0=ref.throttle0).pack()
    pd = np.array([1.0, *p[-len(WIND_PARAMS) :]])

    def problem(s: NMPCSettings):
        ac = controller_aircraft(sc.aircraft(), s.spool_width)
        dyn = LongitudinalDynamics(ac, ControllerWind(), wind_params=WIND_PARAMS)
        return dyn, NMPC._problem(dyn, ac, ref, s)

    def speed_and_cost(dyn, ocp, dv: float) -> tuple[float, float]:
        xs = x0.copy()
        xs[2:4] *= 1.0 + dv / float(np.hypot(x0[2], x0[3]))  # along the flight path
        y = np.asarray(dyn.outputs(xs, u, pd), float).ravel()
        L = float(ocp.lagrange(np.concatenate([xs, u]), np.zeros(2), np.zeros(0), p))
        return float(y[OUTPUT_NAMES.index("V")]), L

    s = NMPCSettings()
    dyn, ocp = problem(s)
    floor = ref.V_ref_mps - s.speed_floor_mps
    V0, L0 = speed_and_cost(dyn, ocp, 0.0)
    assert V0 == pytest.approx(ref.V_ref_mps, abs=0.5)
    below = floor - s.speed_floor_width_mps - V0  # one width below the floor
    V1, L1 = speed_and_cost(dyn, ocp, below)
    assert V1 == pytest.approx(floor - s.speed_floor_width_mps, abs=0.05)
    assert L1 - L0 > 0.9 * s.speed_floor_weight
    _, off = problem(NMPCSettings(speed_floor_mps=None))
    assert speed_and_cost(dyn, off, below)[1] - speed_and_cost(dyn, off, 0.0)[1] < 50.0
    ih, ivh = AUG_STATE_NAMES.index("h"), AUG_STATE_NAMES.index("vh")
    assert ocp.x_bounds.lower[ih] == -np.inf and ocp.x_bounds.lower[ivh] == -np.inf
    _, bounded = problem(NMPCSettings(descent_bounds=True))
    assert bounded.x_bounds.lower[ih] == -50.0 and bounded.x_bounds.lower[ivh] == -60.0


@pytest.mark.slow
def test_the_nmpc_flies_out_a_severe_burst(start) -> None:
    """Draw 3 of seed 0 (a 56 m/s Oseguera-Bowles outflow) with its sensors, turbulence
    and the solve time as latency: without the speed floor the controller held the glide
    path into the downdraft, bled its airspeed and stalled in the tailwind; with it the
    flight survives, and the unbounded descent keeps most solves usable."""
    from ocp.guidance.draws import microburst_draw
    from ocp.guidance.nmpc import NMPC, NMPCSettings, fly_nmpc
    from ocp.guidance.sensing import SensingModel

    st, sc = start
    ap = sc.approach
    draw = microburst_draw(3, 0, ap.x0, st.x_threshold_m)
    assert draw.dV_mps > 50.0
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings())
    f = fly_nmpc(nmpc, st, draw.wind(), sensors=SensingModel().draw(0, 3), latency=True)
    assert not f.outcome.crashed
    assert f.law.fallbacks <= 0.1 * len(f.law.solve_ms)
