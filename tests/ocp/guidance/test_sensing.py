"""Real sensing in the guidance flights: air-data errors, JSBSim turbulence, NMPC latency."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ocp.guidance.estimator import measured_wind
from ocp.guidance.sensing import KT, SensedLaw, SensingModel, SensorDraw
from ocp.validate.replay import Measurement

M0 = Measurement(
    t=0.0, x=0.0, h=300.0, vx=70.0, vh=-3.6, theta=0.02, q=0.0, V=72.0, alpha=0.07, power=0.5
)


def test_draws_are_per_flight_reproducible_and_follow_the_model() -> None:
    model = SensingModel()
    assert model.draw(3, 11) == model.draw(3, 11)
    assert model.draw(3, 11) != model.draw(3, 12) != model.draw(4, 11)
    draws = [model.draw(0, i) for i in range(4000)]
    V_bias = np.array([d.V_bias_mps for d in draws])
    a_bias = np.array([d.alpha_bias_rad for d in draws])
    w20 = np.array([d.turbulence_w20_mps for d in draws]) / KT
    # sample std of 4000 normals within 5 % of sigma (its standard error is 1.1 %)
    assert V_bias.std() == pytest.approx(0.5, rel=0.05) and abs(V_bias.mean()) < 0.05
    assert a_bias.std() == pytest.approx(math.radians(0.3), rel=0.05)
    assert w20.min() >= 15.0 and w20.max() <= 30.0 and w20.mean() == pytest.approx(22.5, abs=0.3)
    ideal = SensingModel.ideal_sensors().draw(0, 5)
    assert ideal.ideal and ideal.turbulence_w20_mps == 0.0
    with pytest.raises(ValueError, match="turbulence_w20_kt"):
        SensingModel(turbulence_w20_kt=(30.0, 15.0))
    with pytest.raises(ValueError, match="V_noise_sigma_mps"):
        SensingModel(V_noise_sigma_mps=-1.0)


def test_the_law_sees_biased_noisy_air_data() -> None:
    seen: list[Measurement] = []

    def law(t: float, m: Measurement, u: np.ndarray) -> tuple[float, float]:
        seen.append(m)
        return 0.0, 0.5

    s = SensorDraw(
        V_bias_mps=1.5, alpha_bias_rad=0.01, V_noise_mps=0.3, alpha_noise_rad=0.003, noise_seed=9
    )
    sensed = SensedLaw(law, s)
    for k in range(4000):
        sensed(k / 120.0, replace(M0, t=k / 120.0), np.zeros(2))
    V = np.array([m.V for m in seen])
    alpha = np.array([m.alpha for m in seen])
    assert V.mean() == pytest.approx(72.0 + 1.5, abs=0.02) and V.std() == pytest.approx(
        0.3, rel=0.05
    )
    assert alpha.mean() == pytest.approx(0.08, abs=2e-4)
    assert all(m.x == 0.0 and m.h == 300.0 and m.power == 0.5 for m in seen)  # untouched
    # a biased airspeed is a biased wind estimate: Wx = vx - V cos(theta - alpha)
    wx_true = measured_wind(M0)[0]
    wx_seen = np.mean([measured_wind(m)[0] for m in seen])
    assert wx_seen == pytest.approx(wx_true - 1.5 * math.cos(0.02 - 0.08), abs=0.05)


@pytest.fixture(scope="module")
def start():
    pytest.importorskip("jsbsim")
    from ocp.guidance.flight import approach_start
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario

    sc = load_scenario()
    return approach_start(sc.approach, LongitudinalDynamics(sc.aircraft())), sc


def test_jsbsim_turbulence_is_reproducible_and_of_the_drawn_intensity(start) -> None:
    from ocp.guidance.flight import fly_law

    st, sc = start
    smooth = fly_law("altitude-guidance", st, sc.wind(), wind_scale=0.0, margin_s=-60.0)
    ideal = fly_law(
        "altitude-guidance",
        st,
        sc.wind(),
        wind_scale=0.0,
        margin_s=-60.0,
        sensors=SensingModel.ideal_sensors().draw(0, 0),
    )
    assert np.array_equal(smooth.trajectory.states, ideal.trajectory.states)  # ideal = none
    rough = SensorDraw(turbulence_w20_mps=30.0 * KT, jsbsim_seed=123)
    a = fly_law("altitude-guidance", st, sc.wind(), wind_scale=0.0, margin_s=-60.0, sensors=rough)
    b = fly_law("altitude-guidance", st, sc.wind(), wind_scale=0.0, margin_s=-60.0, sensors=rough)
    assert np.array_equal(a.trajectory.states, b.trajectory.states)
    other = replace(rough, jsbsim_seed=124)
    c = fly_law("altitude-guidance", st, sc.wind(), wind_scale=0.0, margin_s=-60.0, sensors=other)
    assert not np.array_equal(a.trajectory.states, c.trajectory.states)

    def gust_std(f) -> float:
        tr = f.trajectory
        gamma_a = np.asarray(tr["theta"]) - np.asarray(tr["alpha"])
        wh = np.asarray(tr["vh"]) - np.asarray(tr["V"]) * np.sin(gamma_a)
        return float(np.std(wh))

    # Dryden below 1000 ft: sigma_w = 0.1 W20 = 1.5 m/s for 30 kt; the aircraft's own
    # response takes some of it out of the sampled vertical air velocity
    assert gust_std(smooth) < 0.2
    assert 0.5 < gust_std(a) < 2.5


@pytest.mark.slow
def test_nmpc_plans_take_effect_after_the_solve_time(start) -> None:
    from ocp.guidance.nmpc import NMPC, NMPCLaw, NMPCSettings

    st, sc = start
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings())
    x0 = st.plan.states[0]
    m = Measurement(0.0, *x0[:6], st.reference.V_ref_mps, 0.05, x0[6])
    trim = (st.reference.delta_e0_rad, st.reference.throttle0)
    late, now = NMPCLaw(nmpc, latency=True), NMPCLaw(nmpc)
    now(0.0, m, np.zeros(2))
    assert late(0.0, m, np.zeros(2)) == pytest.approx(trim)  # solved, not yet in effect
    assert late.solve_ms and late._plan is None
    dt = 1.0 / 120.0
    k_on = math.ceil(max(late.solve_ms[0] * 1e-3, 0.1) / dt - 1e-6)
    for k in range(1, k_on):
        late(k * dt, replace(m, t=k * dt), np.zeros(2))
        assert late._plan is None, k
    late(k_on * dt, replace(m, t=k_on * dt), np.zeros(2))
    assert late._plan is not None and late._t_plan == 0.0
    assert now._plan is not None and now._t_plan == 0.0  # without latency: at once
