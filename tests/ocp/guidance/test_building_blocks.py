"""Guidance building blocks: the wind estimator (air data vs inertial) and flight outcomes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ocp.guidance.estimator import WindEstimator, measured_wind
from ocp.guidance.outcome import StabilizedCriteria, assess_flight, threshold_x_m
from ocp.jsbsim.contacts import ContactPoints
from ocp.model.dynamics import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
from ocp.model.trajectory import Trajectory
from ocp.validate.replay import Measurement

V_REF = 140.0 * 1852.0 / 3600.0


def _meas(t: float, wx: float, wh: float, V: float = 70.0, gamma_a: float = -0.05) -> Measurement:
    """A measurement of an aircraft flying at air path angle ``gamma_a`` in wind (wx, wh)."""
    alpha = 0.07
    return Measurement(
        t=t,
        x=0.0,
        h=300.0,
        vx=V * math.cos(gamma_a) + wx,
        vh=V * math.sin(gamma_a) + wh,
        theta=gamma_a + alpha,
        q=0.0,
        V=V,
        alpha=alpha,
        power=0.5,
    )


def test_measured_wind_is_ground_minus_air_velocity() -> None:
    for wx, wh in ((0.0, 0.0), (-12.0, 3.0), (15.0, -8.5)):
        got = measured_wind(_meas(0.0, wx, wh, gamma_a=-0.12))
        assert got == pytest.approx((wx, wh), abs=1e-12)


def test_estimator_settles_on_a_constant_wind_and_follows_a_ramp() -> None:
    est = WindEstimator(tau_s=0.5, tau_rate_s=1.0)
    dt = 1.0 / 120.0
    for k in range(int(5.0 / dt)):  # constant wind after a start at 0 m/s
        e = est.update(_meas(k * dt, -10.0, 2.0))
    assert (e.Wx, e.Wh) == pytest.approx((-10.0, 2.0), abs=1e-12)
    assert abs(e.dWx_dt) < 1e-6
    est.reset()
    rate = 1.5  # m/s^2: a strong shear (the default microburst's peak is about 1.1)
    for k in range(int(10.0 / dt)):
        t = k * dt
        e = est.update(_meas(t, rate * t, -0.2 * rate * t))
    # the discrete first-order filter lags a ramp by dt q / (1 - q), q = exp(-dt/tau)
    # (= tau - dt/2 to first order)
    q = math.exp(-dt / 0.5)
    assert e.Wx == pytest.approx(rate * (e.t - dt * q / (1.0 - q)), abs=1e-6)
    assert e.dWx_dt == pytest.approx(rate, rel=1e-3)
    assert e.dWh_dt == pytest.approx(-0.2 * rate, rel=1e-3)
    assert e.at(2.0, "hold") == (e.Wx, e.Wh)
    wx2, _ = e.at(2.0, "extrapolate")
    assert wx2 == pytest.approx(e.Wx + 2.0 * e.dWx_dt, rel=1e-12)
    assert e.at(50.0, "extrapolate", extrapolate_max_s=5.0)[0] == pytest.approx(
        e.Wx + 5.0 * e.dWx_dt
    )


def test_estimator_refuses_bad_settings_and_time_going_back() -> None:
    with pytest.raises(ValueError, match="tau_s"):
        WindEstimator(tau_s=0.0)
    est = WindEstimator()
    est.update(_meas(1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="not after"):
        est.update(_meas(1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="mode"):
        est.estimate.at(1.0, "guess")


def test_estimator_recovers_the_wind_jsbsim_flies_through() -> None:
    """Trimmed 737 flown in JSBSim through the default microburst with trim controls held:
    the raw air-data wind equals the wind set in JSBSim; the filtered one lags by ~tau."""
    pytest.importorskip("jsbsim")
    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import ControlHistory, Simulator
    from ocp.model.trim import trim_glide
    from ocp.scenario import load_scenario
    from ocp.validate import replay

    sc = load_scenario()
    dyn = LongitudinalDynamics(load_jsbsim_737())
    tr = trim_glide(dyn, V_REF, -np.radians(3.0), 300.0)
    t = np.linspace(0.0, 40.0, 401)
    plan = Simulator(dyn).run(tr.state, t, ControlHistory.constant(tr.control), wind_scale=0.0)
    est = WindEstimator(tau_s=0.5)
    raw, filt = [], []

    def law(tk: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        raw.append((m.t, *measured_wind(m)))
        e = est.update(m)
        filt.append((e.t, e.Wx, e.Wh))
        return float(u_ff[0]), float(u_ff[1])

    jsb = replay(plan, sc.wind(), law=law, duration=40.0).trajectory
    raw_a, filt_a = np.array(raw), np.array(filt)
    true_wx = np.interp(raw_a[:, 0], jsb.t, jsb["Wx"])
    true_wh = np.interp(raw_a[:, 0], jsb.t, jsb["Wh"])
    assert np.ptp(true_wx) > 15.0  # it really flew through the headwind-to-tailwind shear
    assert np.max(np.abs(raw_a[:, 1] - true_wx)) < 0.05
    assert np.max(np.abs(raw_a[:, 2] - true_wh)) < 0.05
    # the filtered estimate is the true wind through the same filter (JSBSim rate 120 Hz)
    ref, a = [true_wx[0]], 1.0 - np.exp(-np.diff(raw_a[:, 0]) / 0.5)
    for k in range(1, true_wx.size):
        ref.append(ref[-1] + a[k - 1] * (true_wx[k] - ref[-1]))
    assert np.max(np.abs(filt_a[:, 1] - np.array(ref))) < 0.05
    rate_max = np.max(np.abs(np.gradient(true_wx, raw_a[:, 0])))
    assert np.max(np.abs(filt_a[:, 1] - true_wx)) < 0.5 * rate_max + 0.05  # lag <= tau


def _traj(x: np.ndarray, h: np.ndarray, V: np.ndarray, alpha: np.ndarray, dt: float = 0.1):
    n = x.size
    t = dt * np.arange(n)
    states = np.zeros((n, len(STATE_NAMES)))
    states[:, 0], states[:, 1] = x, h
    states[:, 3] = np.gradient(h, t)
    outputs = np.zeros((n, len(OUTPUT_NAMES)))
    outputs[:, OUTPUT_NAMES.index("V")] = V
    outputs[:, OUTPUT_NAMES.index("alpha")] = alpha
    return Trajectory(t, states, np.zeros((n, len(CONTROL_NAMES))), outputs)


X_THR = threshold_x_m(0.0, 300.0, math.radians(3.0))


def test_threshold_is_where_the_glide_path_crosses_15_m() -> None:
    assert X_THR == pytest.approx(285.0 / math.tan(math.radians(3.0)))
    assert X_THR == pytest.approx(5438.1, abs=0.1)
    with pytest.raises(ValueError, match="glide_slope"):
        threshold_x_m(0.0, 300.0, 0.0)


def test_on_path_arrival_is_stabilized() -> None:
    x = np.linspace(0.0, 6000.0, 861)
    h = 300.0 - x * math.tan(math.radians(3.0))
    V = np.full(x.size, V_REF)
    out = assess_flight(_traj(x, h, V, np.full(x.size, 0.07)), X_THR, V_REF, 0.24)
    assert not out.crashed and out.crash_reason == ""
    assert out.reached_threshold and out.stabilized
    assert out.threshold["h_m"] == pytest.approx(15.0, abs=0.1)
    assert out.h_margin_m == pytest.approx(15.0, abs=0.5)


def test_ground_contact_short_of_the_threshold_is_a_crash() -> None:
    x = np.linspace(0.0, 6000.0, 861)
    h = 300.0 - x * math.tan(math.radians(4.0))  # too steep: hits at x = 4290 m
    V = np.full(x.size, V_REF)
    out = assess_flight(_traj(x, h, V, np.full(x.size, 0.07)), X_THR, V_REF, 0.24)
    assert out.crashed and "ground contact short of the threshold" in out.crash_reason
    assert not out.reached_threshold and not out.stabilized
    assert out.h_margin_m <= 0.0
    assert math.isfinite(out.crash_t_s)


def _wheels(below_cg_m: float = 1.2, nose_ahead_m: float = 11.5) -> ContactPoints:
    """Three wheels like a 737's: a nose gear ahead of the CG, two mains just aft of it."""
    return ContactPoints(
        ("nose", "left main", "right main"),
        (nose_ahead_m, -0.9, -0.9),
        (below_cg_m, below_cg_m, below_cg_m),
    )


def test_contact_heights_follow_the_pitch_attitude() -> None:
    c = _wheels()
    level = c.heights_m(np.array([10.0]), np.array([0.0]))[0]
    assert level == pytest.approx([8.8, 8.8, 8.8])
    nose_up = c.heights_m(np.array([10.0]), np.array([0.1]))[0]
    assert nose_up[0] == pytest.approx(10.0 + 11.5 * math.sin(0.1) - 1.2 * math.cos(0.1))
    assert nose_up[1] == pytest.approx(10.0 - 0.9 * math.sin(0.1) - 1.2 * math.cos(0.1))
    assert c.lowest_m(np.array([10.0]), np.array([-0.1]))[0] == pytest.approx(
        10.0 - 11.5 * math.sin(0.1) - 1.2 * math.cos(0.1)
    )


def test_wheels_on_the_ground_short_of_the_threshold_are_a_crash() -> None:
    """A flight that settles with its CG 1.1 m above the runway 2 km short of the
    threshold: its CG never reaches the ground, its wheels do."""
    x = np.linspace(0.0, 6000.0, 861)
    h = np.maximum(300.0 - x * math.tan(math.radians(4.5)), 1.1)
    traj = _traj(x, h, np.full(x.size, V_REF), np.full(x.size, 0.07))
    cg_only = assess_flight(traj, X_THR, V_REF, 0.24)
    assert not cg_only.crashed and cg_only.h_cg_min_m == pytest.approx(1.1)
    out = assess_flight(traj, X_THR, V_REF, 0.24, contacts=_wheels())
    assert out.crashed and "ground contact (wheels) short of the threshold" in out.crash_reason
    assert not out.reached_threshold and not out.stabilized
    assert out.h_cg_min_m == pytest.approx(1.1)
    assert out.h_contact_min_m == pytest.approx(1.1 - 1.2)
    assert out.h_margin_m == out.h_contact_min_m
    # the same descent with the wheels 1.0 m below the CG stays above the ground
    assert not assess_flight(traj, X_THR, V_REF, 0.24, contacts=_wheels(1.0)).crashed


def test_the_737_file_puts_its_wheels_below_and_around_the_cg() -> None:
    pytest.importorskip("jsbsim")
    from ocp.jsbsim.contacts import read_contact_points
    from ocp.jsbsim.tables import model_xml

    c = read_contact_points("737")
    assert c.names == ("Nose Gear", "Left Main Gear", "Right Main Gear")
    _, xml = model_xml("737", None)
    gear_z = {e.get("name"): float(e.findtext("location/z")) for e in xml.iter("contact")}
    mains = np.array(c.dz_m[1:])
    # the file's CG sits 44 in above the wheels; the fuel moves the live CG a little
    assert (-40.0 - gear_z["Left Main Gear"]) * 0.0254 == pytest.approx(1.1176)
    assert np.all((mains > 1.0) & (mains < 1.4))
    assert 10.0 < c.dx_m[0] < 13.0 and all(-2.0 < d < 0.0 for d in c.dx_m[1:])


def test_stall_counts_only_when_held_longer_than_the_limit() -> None:
    x = np.linspace(0.0, 6000.0, 861)
    h = 300.0 - x * math.tan(math.radians(3.0))
    V = np.full(x.size, V_REF)
    for held_s, crash in ((0.8, False), (1.3, True)):
        alpha = np.full(x.size, 0.07)
        alpha[100 : 100 + int(round(held_s / 0.1)) + 1] = 0.30
        out = assess_flight(_traj(x, h, V, alpha), X_THR, V_REF, 0.24)
        assert out.crashed is crash
        assert ("stall" in out.crash_reason) is crash


def test_fast_high_or_unfinished_arrivals_are_not_stabilized() -> None:
    x = np.linspace(0.0, 6000.0, 861)
    h = 300.0 - x * math.tan(math.radians(3.0))
    fast = assess_flight(
        _traj(x, h, np.full(x.size, V_REF + 20 * 0.5144), np.full(x.size, 0.07)),
        X_THR,
        V_REF,
        0.24,
    )
    assert fast.reached_threshold and not fast.stabilized and not fast.crashed
    high = assess_flight(
        _traj(x, h + 20.0, np.full(x.size, V_REF), np.zeros(x.size)), X_THR, V_REF, 0.24
    )
    assert not high.stabilized
    loose = StabilizedCriteria(height_tol_m=25.0)
    assert assess_flight(
        _traj(x, h + 20.0, np.full(x.size, V_REF), np.zeros(x.size)),
        X_THR,
        V_REF,
        0.24,
        criteria=loose,
    ).stabilized
    short = assess_flight(
        _traj(x[:400], h[:400], np.full(400, V_REF), np.zeros(400)), X_THR, V_REF, 0.24
    )
    assert not short.reached_threshold and not short.stabilized and not short.crashed
    assert math.isnan(short.threshold["h_m"])


# ------------------------------------------------------------------ classic laws in JSBSim
@pytest.fixture(scope="module")
def start():
    pytest.importorskip("jsbsim")
    from ocp.guidance.flight import approach_start
    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario

    sc = load_scenario()
    return approach_start(sc.approach, LongitudinalDynamics(load_jsbsim_737())), sc


def test_stall_angle_is_the_737s_clmax(start) -> None:
    st, _ = start
    assert math.degrees(st.alpha_stall_rad) == pytest.approx(13.18, abs=0.02)  # 0.23 rad
    assert st.x_threshold_m == pytest.approx(X_THR)


def test_every_guided_law_lands_stabilized_in_still_air(start) -> None:
    from ocp.guidance.flight import fly_law
    from ocp.guidance.laws import CLASSIC_LAWS

    st, sc = start
    for name in CLASSIC_LAWS:
        f = fly_law(name, st, sc.wind(), wind_scale=0.0)
        o = f.outcome
        assert not o.crashed, name
        assert f.law.triggered_at_s is None, name  # no windshear, no reaction
        if name == "no-reaction":  # trim of the 3-DoF model held in JSBSim: drifts high
            assert o.reached_threshold and abs(o.threshold["h_m"] - 15.0) < 20.0
            continue
        assert o.stabilized, name
        assert o.threshold["h_m"] == pytest.approx(15.0, abs=1.0), name
        assert o.threshold["V_mps"] == pytest.approx(V_REF, abs=0.5), name


def test_a_jsbsim_flight_on_its_wheels_short_of_the_threshold_is_a_crash(start) -> None:
    """Trim held through 0.4x the default microburst: the 737 sinks onto its gear 1.9 km
    short of the threshold, JSBSim's gear holds the CG above 1 m, and it is a crash."""
    from ocp.guidance.flight import fly_law

    st, sc = start
    o = fly_law("no-reaction", st, sc.wind(), wind_scale=0.4).outcome
    assert o.crashed and "(wheels)" in o.crash_reason, o.crash_reason
    assert o.h_cg_min_m > 1.0
    assert o.h_contact_min_m <= 0.0 and o.h_margin_m == o.h_contact_min_m


@pytest.mark.slow
def test_the_default_microburst_separates_the_laws(start) -> None:
    """On the default microburst (KW 15 m/s): trim held stalls; constant pitch stalls in
    the tailwind; altitude guidance sinks onto its wheels near the core with the CG above
    the ground (a crash); ground speed lands; max alpha climbs away."""
    from ocp.guidance.flight import fly_law
    from ocp.guidance.laws import CLASSIC_LAWS

    st, sc = start
    out = {name: fly_law(name, st, sc.wind()) for name in CLASSIC_LAWS}
    assert out["no-reaction"].outcome.crashed
    assert "stall" in out["constant-pitch"].outcome.crash_reason
    for name in ("altitude-guidance", "constant-pitch", "max-alpha", "ground-speed"):
        assert 25.0 < out[name].law.triggered_at_s < 35.0, name  # F-factor > 0.1
    gs = out["ground-speed"].outcome
    assert not gs.crashed and gs.reached_threshold
    ag = out["altitude-guidance"].outcome
    assert ag.crashed and "(wheels)" in ag.crash_reason and ag.h_cg_min_m > 0.0
    ma = out["max-alpha"]
    assert not ma.outcome.crashed and ma.law.escape_ended_at_s is not None
    assert ma.outcome.threshold["h_m"] > 300.0  # the escape traded the landing for height
    assert not ma.outcome.stabilized
    alpha_max = np.max(ma.trajectory["alpha"][ma.trajectory.t < ma.law.escape_ended_at_s])
    assert alpha_max < st.alpha_stall_rad  # held at the stick shaker, below CLmax


# ------------------------------------------------------------------ Monte Carlo draws
def test_draws_are_seeded_and_extending_keeps_the_earlier_ones() -> None:
    from ocp.guidance.draws import draw_microbursts

    a = draw_microbursts(12, 3, 0.0, X_THR)
    assert [d.to_dict() for d in a] == [d.to_dict() for d in draw_microbursts(12, 3, 0.0, X_THR)]
    assert [d.to_dict() for d in a[:5]] == [d.to_dict() for d in draw_microbursts(5, 3, 0.0, X_THR)]
    assert a[0].to_dict() != draw_microbursts(1, 4, 0.0, X_THR)[0].to_dict()
    for bad in ({"n": 0}, {"seed": -1}):
        kw = {"n": 3, "seed": 0} | bad
        with pytest.raises(ValueError, match="must be an integer"):
            draw_microbursts(kw["n"], kw["seed"], 0.0, X_THR)
    with pytest.raises(ValueError, match="after the start"):
        draw_microbursts(3, 0, 100.0, 50.0)


def test_draw_statistics_follow_the_prior() -> None:
    from ocp.guidance.draws import MicroburstPrior, draw_microbursts
    from ocp.model.wind_models import RADIAL_PEAK_S

    every = draw_microbursts(2000, 0, 0.0, X_THR)
    severe = [d for d in every if d.severe]
    assert 0.06 < len(severe) / len(every) < 0.10  # severe_fraction 0.08
    for d in severe:
        assert 40.0 <= d.dV_mps <= 60.0
        if d.family == "microburst":
            assert 1000.0 <= d.params["XL"] / 3.0 <= 1500.0
        else:
            assert 250.0 <= d.params["R"] <= 350.0
    # the other draws are exactly those of the JAWS-tied distributions alone
    jaws = draw_microbursts(2000, 0, 0.0, X_THR, MicroburstPrior(severe_fraction=0.0))
    draws = [d for d in every if not d.severe]
    assert [d.to_dict() for d in draws] == [
        d.to_dict() for d in jaws if d.index not in {s.index for s in severe}
    ]
    dV = np.array([d.dV_mps for d in draws])
    assert np.median(dV) == pytest.approx(22.0, rel=0.05)  # JAWS median
    assert dV.min() >= 8.0 and dV.max() <= 60.0
    assert 0.04 < np.mean(dV > 40.0) < 0.10
    kw = [d for d in draws if d.family == "microburst"]
    ob = [d for d in draws if d.family == "oseguera_bowles"]
    assert 0.45 < len(kw) / len(draws) < 0.55
    D = np.array([d.params["XL"] / 3.0 for d in kw])
    assert (
        np.median(D) == pytest.approx(3100.0, rel=0.06) and 1000.0 <= D.min() <= D.max() <= 4000.0
    )
    for d in kw:
        core = d.params["X1"] + 0.5 * d.params["XL"]
        assert 0.25 * X_THR <= core <= 0.95 * X_THR
        assert d.params["KW"] == pytest.approx(0.5 * d.dV_mps)
    widths = np.array([2.0 * d.params["R"] for d in ob])
    assert np.median(widths) == pytest.approx(1000.0, rel=0.06)
    z_peaks = np.array([d.wind().z_peak for d in ob])
    assert np.median(z_peaks) == pytest.approx(75.0, rel=0.06)
    # the drawn Oseguera-Bowles burst really has the drawn outflow at its peak
    d = ob[0]
    w = d.wind()
    x = d.params["x_core"] + RADIAL_PEAK_S * d.params["R"]
    assert float(w.wind(x, w.z_peak)[0]) == pytest.approx(d.params["u_max"], rel=1e-3)
    assert all(np.isfinite(x.wind().wind(1000.0, 50.0)[0]) for x in draws)  # all valid models


# ------------------------------------------------------------------ Monte Carlo statistics
def test_bootstrap_and_wilson_intervals_cover_the_rate() -> None:
    from ocp.guidance.statistics import bootstrap_ci, wilson_ci

    flags = [True] * 30 + [False] * 70
    lo, hi = bootstrap_ci(flags, seed=1)
    assert lo < 0.3 < hi and 0.18 < lo < 0.24 and 0.36 < hi < 0.42  # ~ +-1.96 sqrt(pq/n)
    wl, wh = wilson_ci(30, 100)
    assert wl == pytest.approx(0.2189, abs=1e-3) and wh == pytest.approx(0.3958, abs=1e-3)
    assert bootstrap_ci([False] * 20) == (0.0, 0.0)  # degenerate: the Wilson one is not
    assert wilson_ci(0, 20)[1] == pytest.approx(0.1611, abs=1e-3)
    with pytest.raises(ValueError, match="at least one"):
        bootstrap_ci([])


def test_wilson_interval_is_the_closed_form_score_interval() -> None:
    # scipy's "wilson" (no continuity correction) is the textbook score interval
    from statistics import NormalDist

    from ocp.guidance.statistics import wilson_ci

    for level in (0.9, 0.95, 0.99):
        z = NormalDist().inv_cdf(0.5 * (1.0 + level))
        for k, n in ((0, 1), (1, 1), (0, 20), (3, 20), (30, 100), (7, 200), (999, 1000)):
            p = k / n
            den = 1.0 + z * z / n
            mid = (p + z * z / (2 * n)) / den
            half = z * np.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / den
            lo, hi = wilson_ci(k, n, level)
            assert lo == pytest.approx(max(0.0, mid - half), abs=1e-12)
            assert hi == pytest.approx(min(1.0, mid + half), abs=1e-12)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        wilson_ci(5, 4)


def test_exact_interval_has_the_closed_form_at_the_ends() -> None:
    from ocp.guidance.statistics import clopper_pearson_ci

    assert clopper_pearson_ci(0, 20) == pytest.approx((0.0, 1.0 - 0.025 ** (1 / 20)))
    lo, hi = clopper_pearson_ci(20, 20)
    assert lo == pytest.approx(0.025 ** (1 / 20)) and hi == 1.0
    lo, hi = clopper_pearson_ci(3, 100)
    assert lo == pytest.approx(0.00623, abs=2e-5) and hi == pytest.approx(0.0852, abs=2e-4)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        clopper_pearson_ci(5, 4)


def test_paired_comparison_counts_discordant_draws_and_j_ratios() -> None:
    from ocp.guidance.statistics import mcnemar_exact_p, paired_comparison

    # exact McNemar: 8 draws only the other crashed, 1 only the reference: p = 2 * 10 / 2^9
    assert mcnemar_exact_p(8, 1) == pytest.approx(2 * (1 + 9) / 512)
    assert mcnemar_exact_p(0, 0) == 1.0 and mcnemar_exact_p(3, 3) == 1.0
    n = 40
    ref_c = np.zeros(n, bool)
    oth_c = np.zeros(n, bool)
    oth_c[:8] = True  # the other method crashes 8 draws the reference survives
    ref_c[8] = True  # the reference crashes one the other survives
    ref_c[9] = oth_c[9] = True  # both crash one
    ref_J = np.linspace(100.0, 200.0, n)
    oth_J = 1.5 * ref_J
    out = paired_comparison(ref_c, oth_c, ref_J, oth_J)
    assert (out["nmpc_better"], out["nmpc_worse"]) == (8, 1)
    assert out["p_value"] == pytest.approx(0.0390625)
    assert out["pairs"] == n - 10
    assert out["J_ratio_median"] == pytest.approx(1.5)
    lo, hi = out["J_ratio_ci"]
    assert lo == pytest.approx(1.5) and hi == pytest.approx(1.5)  # every pair 1.5
    swapped = paired_comparison(oth_c, ref_c, oth_J, ref_J)
    assert (swapped["nmpc_better"], swapped["nmpc_worse"]) == (1, 8)
    assert swapped["J_ratio_median"] == pytest.approx(1.0 / 1.5)
    with pytest.raises(ValueError, match="one crash flag"):
        paired_comparison(ref_c, oth_c[:-1], ref_J, oth_J)


def test_summary_of_outcomes() -> None:
    from ocp.guidance.outcome import FlightOutcome
    from ocp.guidance.statistics import summarize

    def o(crash: bool, stab: bool, hm: float) -> FlightOutcome:
        return FlightOutcome(crash, "x" if crash else "", 1.0, not crash, stab, {}, hm)

    outs = [o(True, False, -1.0)] * 2 + [o(False, True, 15.0)] * 6 + [o(False, False, 5.0)] * 2
    s = summarize(outs)
    assert s["draws"] == 10 and s["p_crash"] == 0.2 and s["p_stabilized"] == 0.6
    assert s["p_crash_ci"][0] <= 0.2 <= s["p_crash_ci"][1]
    assert s["h_margin_p5_m"] == pytest.approx(-1.0)


def test_summary_medians_count_crashes_as_worst() -> None:
    from ocp.guidance.outcome import FlightOutcome
    from ocp.guidance.statistics import summarize

    ok = FlightOutcome(False, "", math.nan, True, True, {}, 15.0)
    bad = FlightOutcome(True, "ground", 5.0, False, False, {}, 0.0)
    s = summarize([ok, ok, bad], J=[1.0, 3.0, 0.5], acc_max=[1.0, 2.0, 0.1])
    assert s["J_median"] == 3.0 and s["acc_max_median"] == 2.0  # the crash's 0.5 is inf
    assert summarize([bad, bad, ok], J=[1.0, 1.0, 1.0])["J_median"] == math.inf
    with pytest.raises(ValueError, match="3 outcomes"):
        summarize([ok, ok, bad], J=[1.0])


@pytest.mark.slow
def test_open_loop_optimal_flies_the_plan_then_the_glide_path(start) -> None:
    """The default optimum tracked through its own microburst reproduces its J in JSBSim
    (docs/results/validation.md: closed loop 8.90 against 8.93) and lands stabilized after the
    hand-over to the glide path at the plan's 60 s."""
    from ocp.guidance.flight import fly_plan, horizon_objectives
    from ocp.landing.recipe import build_landing_ocp

    st, sc = start
    sol = build_landing_ocp(sc).solve()
    f = fly_plan(sol.trajectory, st, sc.wind())
    assert not f.outcome.crashed and f.outcome.stabilized
    ob = horizon_objectives(
        f.trajectory, sc.objective, sc.approach.duration, st.reference.delta_e0_rad
    )
    assert ob.J == pytest.approx(sol.J, rel=0.05)
    assert ob.acc_max == pytest.approx(sol.acc_max, rel=0.05)


@pytest.mark.slow
def test_the_tracked_plan_has_the_classic_laws_stick_shaker(start) -> None:
    """The default optimum flown through 1.3x its microburst: the unprotected tracking loop
    pulls the wing past the stall to hold the plan's height; with the stick shaker the
    loop gives up height instead and alpha stays below the stall angle until it ends."""
    from ocp.guidance.flight import fly_plan
    from ocp.landing.recipe import build_landing_ocp

    st, sc = start
    plan = build_landing_ocp(sc).solve().trajectory
    bare = fly_plan(plan, st, sc.wind(), wind_scale=1.3, protected=False).outcome
    assert bare.crashed and "stall" in bare.crash_reason, bare.crash_reason
    f = fly_plan(plan, st, sc.wind(), wind_scale=1.3)
    t, alpha = np.asarray(f.trajectory.t), np.asarray(f.trajectory["alpha"])
    end = f.outcome.crash_t_s if f.outcome.crashed else t[-1]
    assert "stall" not in f.outcome.crash_reason
    assert alpha[t <= end - 0.5].max() < st.alpha_stall_rad
    assert f.outcome.h_cg_min_m < bare.h_cg_min_m  # height traded for angle of attack


def test_guided_flights_figure(start, tmp_path) -> None:
    from moo.figures.guidance import plot_guided_flights
    from ocp.guidance.flight import fly_law

    st, sc = start
    ap = sc.approach
    fl = {n: fly_law(n, st, sc.wind(), wind_scale=0.5) for n in ("no-reaction", "ground-speed")}
    assert fl["no-reaction"].outcome.crashed  # a crash marker is drawn
    fig = plot_guided_flights(
        fl,
        tmp_path / "g.png",
        (ap.x0, ap.h0, ap.glide_slope),
        st.x_threshold_m,
        ap.airspeed,
        st.alpha_stall_rad,
    )
    assert len(fig.axes) == 4 and (tmp_path / "g.png").stat().st_size > 20_000
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "no-reaction (crash)" in labels and "ground-speed (stabilized)" in labels
    with pytest.raises(ValueError, match="at least one flight"):
        plot_guided_flights({}, tmp_path / "e.png", (0.0, 300.0, 0.05), X_THR, V_REF, 0.23)


# ------------------------------------------------------------------ NMPC
def test_controller_wind_holds_or_extrapolates_along_track() -> None:
    from ocp.guidance.nmpc import ControllerWind, NMPCSettings

    hold = ControllerWind(Wx0=-5.0, Wh0=1.0, x_ref=1000.0)
    assert hold.wind(3000.0, 50.0) == pytest.approx((-5.0, 1.0))
    ext = ControllerWind(Wx0=-5.0, Wh0=1.0, dWx_dx=0.01, x_ref=1000.0, reach=350.0)
    assert ext.wind(1010.0, 50.0)[0] == pytest.approx(-5.0 + 0.1, rel=1e-3)  # linear near x_ref
    assert ext.wind(1e5, 50.0)[0] == pytest.approx(-5.0 + 3.5)  # saturates after the reach
    with pytest.raises(ValueError, match="wind_mode"):
        NMPCSettings(wind_mode="forecast")
    with pytest.raises(ValueError, match="intervals"):
        NMPCSettings(intervals=1)


@pytest.mark.slow
def test_nmpc_lands_through_the_default_microburst(start) -> None:
    """No crash (wheels included), stabilized at the threshold near the glide path's
    15 m, more than 10 m of margin under the wheels; one solve per 0.1 s sample, few
    fallbacks."""
    from ocp.guidance.flight import flight_duration_s
    from ocp.guidance.nmpc import NMPC, NMPCSettings, fly_nmpc

    st, sc = start
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings())
    f = fly_nmpc(nmpc, st, sc.wind())
    o, law = f.outcome, f.law
    assert not o.crashed and o.reached_threshold and o.stabilized
    assert o.h_margin_m > 10.0 and abs(o.threshold["h_m"] - 15.0) < 4.0
    assert len(law.solve_ms) == pytest.approx(flight_duration_s(st) / 0.1, abs=2)
    assert law.fallbacks < 0.05 * len(law.solve_ms)
    assert sum(law.statuses.values()) == law.fallbacks
    assert np.median(law.iterations) <= 5  # warm starts: a few iterations per sample


def _nmpc_params(st, Wx0: float = 0.0, climb_m: float = 0.0) -> np.ndarray:
    from ocp.guidance.nmpc import NMPCParams

    ref = st.reference
    x0 = np.array(st.plan.states[0], float)
    x0[1] += climb_m
    return NMPCParams(
        x0=tuple(x0), delta_e0=ref.delta_e0_rad, throttle0=ref.throttle0, Wx0=Wx0, x_ref=x0[0]
    ).pack()


def test_nmpc_speed_reference_adds_the_estimated_headwind(start) -> None:
    """``ground_speed_reference``: the plan's airspeed rises by the estimated headwind
    (V_ref - Wx0), up to ``headwind_speed_cap_mps`` when capped (default: no cap), and
    falls in a tailwind by ``tailwind_speed_margin_mps`` at most (default 0); without it
    the plan holds V_ref."""
    from ocp.guidance.nmpc import NMPC, NMPCSettings
    from ocp.guidance.outcome import KT

    st, sc = start
    ac, ref = sc.aircraft(), st.reference
    # cold solves from a constant guess: more than the real-time 25 iterations; the
    # variants without the airspeed floor (5 kt below V_ref), which is felt up to 3 m/s
    # above itself and lifts the tailwind plan of the default
    nf = {"max_iter": 200, "speed_floor_mps": None}
    variants = {
        "default": NMPCSettings(max_iter=200),
        "no floor": NMPCSettings(**nf),
        "wide": NMPCSettings(**nf, tailwind_speed_margin_mps=5.0 * KT),
        "capped": NMPCSettings(**nf, headwind_speed_cap_mps=10.0 * KT),
        "off": NMPCSettings(**nf, ground_speed_reference=False),
    }
    V_end = {}
    for name, settings in variants.items():
        nmpc = NMPC(ac, ref, settings)
        for Wx0 in (-8.0, 8.0):
            res = nmpc.solve(_nmpc_params(st, Wx0), None)
            assert res.success, res.status
            xe = res.x_nodes[-1]  # vx, vh ground speed at the horizon's end, in the held wind
            V_end[name, Wx0] = math.hypot(xe[2] - Wx0, xe[3])
    assert V_end["default", -8.0] == pytest.approx(V_REF + 8.0, abs=1.0)
    assert V_REF < V_end["default", 8.0] < V_REF + 2.0  # the floor's lift
    assert V_end["no floor", -8.0] == pytest.approx(V_REF + 8.0, abs=1.0)
    assert V_end["no floor", 8.0] == pytest.approx(V_REF, abs=1.0)
    assert V_end["capped", -8.0] == pytest.approx(V_REF + 10.0 * KT, abs=1.0)
    assert V_end["capped", 8.0] == pytest.approx(V_REF, abs=1.0)
    assert V_end["wide", -8.0] == pytest.approx(V_REF + 8.0, abs=1.0)
    assert V_end["wide", 8.0] == pytest.approx(V_REF - 5.0 * KT, abs=1.0)
    assert V_end["off", -8.0] == pytest.approx(V_REF, abs=1.0)
    assert V_end["off", 8.0] == pytest.approx(V_REF, abs=1.0)
    with pytest.raises(ValueError, match="solver"):
        NMPCSettings(solver="acados")
    with pytest.raises(ValueError, match="headwind_speed_cap_mps"):
        NMPCSettings(headwind_speed_cap_mps=-1.0)
    with pytest.raises(ValueError, match="transcription"):
        NMPCSettings(transcription="radau")


@pytest.mark.parametrize("qp", ["osqp", "hpipm"])
def test_one_sqp_step_moves_the_plan_to_the_new_measured_state(start, qp) -> None:
    """The real-time iteration (one SQP step; its QP by OSQP, or by HPIPM on the stage
    layout): from the converged plan of one state, one step for a state 5 m higher is a
    usable plan from the new state (the old plan starts 5 m off)."""
    from ocp.guidance.nmpc import NMPC, USABLE_VIOLATION, NMPCSettings

    st, sc = start
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings(solver="rti", rti_qp=qp))
    p0 = _nmpc_params(st)
    base = nmpc.solve(p0, None)
    p1 = _nmpc_params(st, climb_m=5.0)
    stale = nmpc.nlp.result_of(base.z, p1, base.lam_x, base.lam_g, "stale")
    assert stale.max_violation > 1.0
    step = nmpc.solve(p1, base)  # solver "rti": one SQP step
    assert step.iterations == 1 and step.max_violation < USABLE_VIOLATION
    assert step.x_nodes[0, 1] == pytest.approx(st.plan.states[0][1] + 5.0, abs=0.05)


def test_hpipm_solves_the_stage_qp_that_osqp_solves(start) -> None:
    """HPIPM's real-time iteration is the SQP step of the stage layout: the same step as
    OSQP solving that QP to 1e-10 (the multipliers mapped to and from the NLP's layout
    included); the NLP's own layout regularizes its Hessian differently, so its step
    differs by more.  Without the stage layout HPIPM is one clear error."""
    from ocp.guidance.nmpc import NMPC, NMPCSettings

    st, sc = start
    nmpc = NMPC(sc.aircraft(), st.reference, NMPCSettings(solver="rti", rti_qp="hpipm", jit=False))
    nlp = nmpc.nlp
    base = nmpc.solve(_nmpc_params(st), None)
    p1 = _nmpc_params(st, climb_m=5.0)
    tight = {"osqp": {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 200000}}
    hp = nlp.solve_sqp(p1, base, 1, qpsol="hpipm")
    loose = nlp.solve_sqp(p1, base, 1, qpsol="osqp", stage=True)  # OSQP's own tolerances
    os_stage = nlp.solve_sqp(p1, base, 1, qpsol="osqp", qpsol_options=tight, stage=True)
    assert not np.array_equal(loose.z, os_stage.z)  # a solver per set of QP options
    step = float(np.max(np.abs(hp.z - base.z)))
    assert step > 1e-2  # a real step
    assert np.max(np.abs(hp.z - os_stage.z)) < 1e-5 * max(step, 1.0)
    scale = float(np.max(np.abs(os_stage.lam_g)))
    assert np.max(np.abs(hp.lam_g - os_stage.lam_g)) < 1e-4 * scale
    assert hp.lam_x.shape == base.lam_x.shape and hp.lam_g.shape == base.lam_g.shape
    plain = NMPC(sc.aircraft(), st.reference, NMPCSettings(solver="rti", jit=False))
    assert plain.nlp.stage is None
    with pytest.raises(ValueError, match="stage layout"):
        plain.nlp.solve_sqp(p1, plain.solve(_nmpc_params(st), None), 1, qpsol="hpipm")
    with pytest.raises(ValueError, match="rti_qp"):
        NMPCSettings(rti_qp="qpoases")
