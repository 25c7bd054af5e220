"""The symbolic JSBSim 737 against JSBSim itself (numbers read at run time, never copied)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ocp.jsbsim.aero import fdm_coefficients, model_at_fdm_state
from ocp.jsbsim.b737 import load_jsbsim_737
from ocp.jsbsim.engine import TAU_DOWN_S, TAU_UP_S, jsbsim_thrust, measure_spool_lag
from ocp.jsbsim.fdm import (
    FT,
    IN,
    LB,
    LBF,
    SLUGFT2,
    landing_fdm,
    make_fdm,
    set_initial_state,
    set_landing_configuration,
    trim,
)
from ocp.model.aircraft import Aircraft

psutil = pytest.importorskip("psutil")


@pytest.fixture(scope="module")
def ac() -> Aircraft:
    return load_jsbsim_737()


@pytest.fixture(scope="module")
def fdm():
    return landing_fdm("737", None)


def _far_from_kinks(alpha: float, de: float) -> bool:
    return all(abs(alpha - k) > 0.04 for k in (0.0, 0.23, -0.26, 0.26)) and abs(de) > 0.02


def _listening(pid: int) -> list:
    conns = psutil.Process(pid).net_connections(kind="inet")
    return [c for c in conns if c.status == psutil.CONN_LISTEN or not c.raddr]


def _proc_net_listen_ports() -> set[int]:
    ports = set()
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        p = Path(name)
        if not p.exists():
            continue
        for line in p.read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":  # TCP_LISTEN
                ports.add(int(fields[1].split(":")[1], 16))
    return ports


def test_no_listening_socket_after_run_ic_and_steps():
    before = _proc_net_listen_ports()
    f = make_fdm()
    set_landing_configuration(f)
    set_initial_state(f, 300.0, 70.0, 0.06, 0.02, throttle=0.5)
    for _ in range(10):
        f.run()
    assert _listening(os.getpid()) == []
    assert 5137 not in _proc_net_listen_ports() - before


def test_flaps_and_gear_at_position_before_evaluation(fdm):
    set_initial_state(fdm, 300.0, 70.0, 0.06, 0.02)
    assert fdm["fcs/flap-pos-norm"] == 1.0
    assert fdm["gear/gear-pos-norm"] == 1.0
    for _ in range(30):
        fdm.run()
    assert fdm["fcs/flap-pos-norm"] == 1.0
    assert fdm["gear/gear-pos-norm"] == 1.0


def test_mass_properties_are_jsbsims(ac, fdm):
    set_initial_state(fdm, 300.0, 70.0, 0.06, 0.02)
    print(f"mass {ac.mass_kg:.1f} kg, Iyy {ac.iyy_kgm2:.4g} kg m2, S {ac.wing_area_m2:.2f} m2")
    assert ac.mass_kg == pytest.approx(fdm["inertia/weight-lbs"] * LB, rel=1e-12)
    assert ac.mass_kg > fdm["inertia/empty-weight-lbs"] * LB  # fuel included
    assert 30_000 < ac.mass_kg < 80_000
    assert ac.iyy_kgm2 == pytest.approx(fdm["inertia/iyy-slugs_ft2"] * SLUGFT2, rel=1e-12)
    assert ac.wing_area_m2 == pytest.approx(fdm["metrics/Sw-sqft"] * FT**2, rel=1e-12)
    assert ac.chord_m == pytest.approx(fdm["metrics/cbarw-ft"] * FT, rel=1e-12)
    assert ac.span_m == pytest.approx(fdm["metrics/bw-ft"] * FT, rel=1e-12)
    assert ac.elevator_cmd_per_rad * ac.limits.delta_e_max_rad == pytest.approx(1.0)
    assert ac.limits.alpha_max_rad < 0.23


def test_aero_matches_jsbsim_at_random_points(ac, fdm):
    rng = np.random.default_rng(7)
    n = 0
    while n < 20:
        alpha = rng.uniform(-0.13, 0.2)
        de = rng.uniform(-0.3, 0.3)
        if not _far_from_kinks(alpha, de):
            continue
        mach = rng.uniform(0.15, 0.3)
        q = rng.uniform(-0.1, 0.1)
        set_initial_state(fdm, 1500 * FT, 0.0, alpha, alpha, q, mach=mach, delta_e_rad=de)
        assert fdm["velocities/q-aero-rad_sec"] == pytest.approx(q, abs=1e-12)
        got = model_at_fdm_state(ac.aero, fdm)
        np.testing.assert_allclose(got, fdm_coefficients(fdm), rtol=0, atol=1e-6)
        n += 1


def test_pitch_rate_term_is_checked(ac, fdm):
    set_initial_state(fdm, 1500 * FT, 0.0, 0.08, 0.08, 0.0, mach=0.2, delta_e_rad=-0.1)
    cm0 = fdm["moments/m-aero-lbsft"]
    set_initial_state(fdm, 1500 * FT, 0.0, 0.08, 0.08, 0.05, mach=0.2, delta_e_rad=-0.1)
    qs_c = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/cbarw-ft"]
    dcm = (fdm["moments/m-aero-lbsft"] - cm0) / qs_c
    assert abs(dcm) > 1e-3  # the rate matters (alphadot also differs slightly: compared below)
    np.testing.assert_allclose(model_at_fdm_state(ac.aero, fdm), fdm_coefficients(fdm), atol=1e-6)


def test_ground_effect_at_low_height(ac, fdm):
    b = ac.span_m
    for hb in (0.125, 0.25, 0.35, 0.45, 0.65):
        h = hb * b + ac.aero.rp_dz_m  # CG height giving h_b-mac = hb at theta = 0
        set_initial_state(fdm, h, 0.0, 0.08, 0.0, 0.0, mach=0.2, delta_e_rad=-0.1)
        assert fdm["aero/h_b-mac-ft"] == pytest.approx(hb, abs=1e-9)
        assert fdm["aero/function/kCLge"] > 1.0
        np.testing.assert_allclose(
            model_at_fdm_state(ac.aero, fdm), fdm_coefficients(fdm), atol=1e-6
        )


def test_cm_is_about_the_cg(ac, fdm):
    set_initial_state(fdm, 1500 * FT, 0.0, 0.1, 0.1, 0.0, mach=0.2, delta_e_rad=-0.1)
    qs_c = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/cbarw-ft"]
    names = ("Cmalpha", "Cmde", "Cmq", "Cmadot")
    cm_rp = sum(fdm[f"aero/coefficient/{n}"] for n in names) / qs_c
    _, _, cm_cg = fdm_coefficients(fdm)
    assert abs(cm_cg - cm_rp) > 0.05  # the transfer is large for this model
    assert model_at_fdm_state(ac.aero, fdm)[2] == pytest.approx(cm_cg, abs=1e-6)
    cg = np.array([fdm["inertia/cg-x-in"], fdm["inertia/cg-z-in"]])
    rp = np.array([fdm["metrics/aero-rp-x-in"], fdm["metrics/aero-rp-z-in"]])
    np.testing.assert_allclose([ac.aero.rp_dx_m, ac.aero.rp_dz_m], (cg - rp) * IN)


def test_casadi_equals_numpy(ac):
    x = ca.SX.sym("x", 6)
    f = ca.Function("aero", [x], [ca.vertcat(*ac.aero(x[0], x[1], x[2], x[3], x[4], x[5]))])
    rng = np.random.default_rng(3)
    P = np.column_stack(
        [
            rng.uniform(-0.14, 0.28, 30),
            rng.uniform(0.15, 0.3, 30),
            rng.uniform(-0.3, 0.3, 30),
            rng.uniform(-0.02, 0.02, 30),
            rng.uniform(-0.02, 0.02, 30),
            rng.uniform(1, 300, 30),
        ]
    )
    num = np.array(ac.aero(*P.T)).T
    sx = np.array([np.asarray(f(p)).ravel() for p in P])
    np.testing.assert_allclose(sx, num, rtol=1e-12, atol=1e-13)
    p = ca.SX.sym("p")
    g = ca.Function("T", [p, x], [ac.thrust(p, x[1], x[5] * 20)])
    for row in P[:10]:
        assert float(g(0.6, row)) == pytest.approx(ac.thrust(0.6, row[1], row[5] * 20), rel=1e-12)
    print("aero SX nodes:", f.n_nodes())


def test_thrust_matches_jsbsim(ac, fdm):
    rng = np.random.default_rng(11)
    for _ in range(20):
        power = rng.uniform(0.0, 1.0)
        mach = rng.uniform(0.05, 0.38)
        if abs(mach - 0.2) < 0.04:
            continue
        h = rng.uniform(1000, 9000) * FT
        T = jsbsim_thrust(power, mach, h, fdm=fdm)
        assert fdm["atmosphere/density-altitude"] * FT == pytest.approx(h, abs=0.01)
        assert ac.thrust(power, mach, h) == pytest.approx(T, rel=1e-6)
    assert ac.thrust.z_offset_m == pytest.approx((fdm["inertia/cg-z-in"] - _thruster_z(fdm)) * IN)


def _thruster_z(fdm) -> float:
    import xml.etree.ElementTree as ET

    import jsbsim

    xml = ET.parse(Path(jsbsim.get_default_root_dir()) / "aircraft/737/737.xml").getroot()
    zs = [float(e.findtext("thruster/location/z")) for e in xml.findall("propulsion/engine")]
    return float(np.mean(zs))


def test_spool_lag_constants_match_measurement():
    up = measure_spool_lag(+0.3)
    down = measure_spool_lag(-0.3)
    print(
        f"tau up {up['tau_fit_s']:.3f} s (63%: {up['t63_power_s']:.3f} s power, "
        f"{up['t63_thrust_s']:.3f} s thrust); tau down {down['tau_fit_s']:.3f} s "
        f"(63%: {down['t63_power_s']:.3f}, {down['t63_thrust_s']:.3f})"
    )
    assert up["tau_fit_s"] == pytest.approx(TAU_UP_S, abs=0.02)
    assert down["tau_fit_s"] == pytest.approx(TAU_DOWN_S, abs=0.02)
    assert up["power"][-1] == pytest.approx(up["throttle0"] + 0.3)


def test_jsbsim_trim_of_the_glide_agrees_with_the_model(ac):
    f = landing_fdm("737", None)
    f["ic/lat-gc-deg"] = 0.0
    f["ic/long-gc-deg"] = 0.0
    f["ic/terrain-elevation-ft"] = 0.0
    f["ic/h-agl-ft"] = 1500.0
    f["ic/vt-kts"] = 140.0
    f["ic/gamma-deg"] = -3.0
    f.run_ic()
    t = trim(f)
    print({k: round(v, 5) for k, v in t.items()})
    assert math.degrees(t["gamma_rad"]) == pytest.approx(-3.0, abs=1e-3)
    assert 2.0 < math.degrees(t["alpha_rad"]) < 7.0
    assert 0.2 < t["throttle"] < 0.8
    f.run()  # engines leave the trim phase; N2 at its steady value
    qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
    h_agl = f["position/h-agl-ft"] * FT
    T = ac.thrust(t["throttle"], f["velocities/mach"], f["atmosphere/density-altitude"] * FT)
    # Mach 0.213 is 6 smoothing widths from the table's Mach-0.2 kink: 1e-4, not 1e-6
    assert T == pytest.approx(f["forces/fbx-prop-lbs"] * LBF, rel=1e-4)
    CL, CD, Cm = ac.aero(
        f["aero/alpha-rad"], f["velocities/mach"], f["fcs/elevator-pos-rad"], 0.0, 0.0, h_agl
    )
    # pitch balance: aerodynamic moment + thrust moment = 0 in the trimmed state
    m_thrust = T * ac.thrust.z_offset_m / (qs * LBF * f["metrics/cbarw-ft"] * FT)
    assert Cm + m_thrust == pytest.approx(0.0, abs=1e-4)
    assert f["propulsion/engine[0]/thrust-lbs"] > 0
