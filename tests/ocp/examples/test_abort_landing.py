"""The windshear abort-landing benchmark (ocp.examples.abort_landing), its CLI and its
plain-CasADi twin in benchmarks/bench_windshear.py.

Reference values: our own converged maximin altitude (Hermite-Simpson, N = 400, change
below 0.01 ft; Radau agrees to 0.01 ft) and the ~502 ft of the published benchmark
implementations (ICLOCS2 starts its h_min at 502 ft); see docs/guides/abort_landing.md.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import moo.cli.app
from moo.cli.benchmark import BENCHMARKS, WINDSHEAR_JSON_KEYS, register
from ocp.examples.abort_landing import (
    AbortLandingConstants,
    abort_landing_dynamics,
    lift_coefficient,
    power_setting,
    ramp_mesh,
    solve_abort_landing,
    wind_rates,
    with_constants,
)
from ocp.model.wind_models import miele_A, miele_B

REPO = Path(__file__).resolve().parents[3]
C = AbortLandingConstants()
H_MIN_CONVERGED_FT = 502.277  # HS N=400 (502.2769), Radau N=200 (502.2675)
H_MIN_LITERATURE_FT = 502.0  # published implementations (see module docstring)


@pytest.fixture(scope="module")
def sol100():
    return solve_abort_landing(100)


@pytest.fixture(scope="module")
def sol50():
    return solve_abort_landing(50)


# ---------------------------------------------------------------------------------------
# Model pieces
# ---------------------------------------------------------------------------------------


def _path_points(n: int = 200, seed: int = 3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-200.0, 5000.0, n)
    joins = np.array([0.0, 500.0, 4100.0, 4600.0])
    keep = np.min(np.abs(x[:, None] - joins[None, :]), axis=1) > 2.0
    x = x[keep]
    m = x.size
    return (
        x,
        rng.uniform(300.0, 700.0, m),
        rng.uniform(180.0, 260.0, m),
        rng.uniform(-0.15, 0.15, m),
    )


def _wind(x, h, k=1.0):
    return k * miele_A(x), k * h / 1000.0 * miele_B(x)


def test_wind_rate_is_exact_time_derivative_along_path():
    x, h, V, g = _path_points()
    wx, wh, wxd, whd = wind_rates(x, h, V, g, 1.0)
    xdot, hdot = V * np.cos(g) + wx, V * np.sin(g) + wh
    e = 1e-4  # s
    wxp, whp = _wind(x + e * xdot, h + e * hdot)
    wxm, whm = _wind(x - e * xdot, h - e * hdot)
    np.testing.assert_allclose(wxd, (wxp - wxm) / (2 * e), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(whd, (whp - whm) / (2 * e), rtol=1e-6, atol=1e-8)
    # and it is not the one-second forward difference of some implementations
    wx1, wh1 = _wind(x + xdot, h + hdot)
    inside = (x > 600) & (x < 4000)
    assert np.max(np.abs((wh1 - wh)[inside] - whd[inside])) > 1e-2


def test_dynamics_use_exact_wind_rates():
    f = abort_landing_dynamics(C)
    x, h, V, g = 2000.0, 550.0, 230.0, 0.02
    alpha, t = 0.15, 10.0
    xd = np.asarray(f([x, h, V, g, alpha, t], [0.01], [1.0])).ravel()
    wx, wh = _wind(x, h)
    assert xd[0] == pytest.approx(V * math.cos(g) + wx, rel=1e-12)
    assert xd[1] == pytest.approx(V * math.sin(g) + wh, rel=1e-12)
    e = 1e-4
    wxp, whp = _wind(x + e * xd[0], h + e * xd[1])
    wxm, whm = _wind(x - e * xd[0], h - e * xd[1])
    wxd, whd = (wxp - wxm) / (2 * e), (whp - whm) / (2 * e)
    T = C.A0 + C.A1 * V + C.A2 * V**2  # beta = 1 after sigma
    q = 0.5 * C.rho * C.S * V**2
    D = q * (C.B0 + C.B1 * alpha + C.B2 * alpha**2)
    L = q * (C.C0 + C.C1 * alpha)  # alpha < alpha_star
    Vd = T / C.m * math.cos(alpha + C.delta) - D / C.m - C.g * math.sin(g)
    Vd -= wxd * math.cos(g) + whd * math.sin(g)
    gd = (T * math.sin(alpha + C.delta) + L) / (C.m * V) - C.g / V * math.cos(g)
    gd += (wxd * math.sin(g) - whd * math.cos(g)) / V
    np.testing.assert_allclose(xd[2:], [Vd, gd, 0.01, 1.0], rtol=1e-7, atol=1e-10)


def test_power_ramp_and_lift_join():
    assert C.sigma == pytest.approx(3.0875)
    assert power_setting(0.0, C) == pytest.approx(0.3825)
    assert power_setting(C.sigma - 1e-9, C) == pytest.approx(1.0)
    assert power_setting(20.0, C) == 1.0
    w = 0.05
    err = max(abs(power_setting(t, C, w) - power_setting(t, C)) for t in np.linspace(0, 8, 801))
    assert err <= C.beta_dot * w * math.log(2) + 1e-12
    with pytest.raises(ValueError, match="width_s"):
        power_setting(1.0, C, -1.0)
    a, d = C.alpha_star, 1e-7  # C_L is C1 at alpha_star
    assert lift_coefficient(a + d, C) == pytest.approx(C.C0 + C.C1 * (a + d), abs=1e-12)
    slope_hi = (lift_coefficient(a + 2 * d, C) - lift_coefficient(a + d, C)) / d
    slope_lo = (lift_coefficient(a - d, C) - lift_coefficient(a - 2 * d, C)) / d
    assert slope_hi == pytest.approx(slope_lo, rel=1e-5)
    assert lift_coefficient(0.3, C) < C.C0 + C.C1 * 0.3  # the correction bends C_L down


def test_ramp_mesh_places_a_node_at_sigma():
    for n in (2, 7, 50, 400):
        m = ramp_mesh(n, C.tf, C.sigma)
        assert m.size == n and m.sum() == pytest.approx(1.0) and np.all(m > 0)
        nodes = C.tf * np.concatenate([[0.0], np.cumsum(m)])
        assert np.min(np.abs(nodes - C.sigma)) < 1e-9
    with pytest.raises(ValueError, match="n_intervals"):
        ramp_mesh(1, C.tf, C.sigma)


def test_constants_are_validated():
    with pytest.raises(ValueError, match="beta0"):
        with_constants(beta0=1.5)
    with pytest.raises(ValueError, match="alpha0"):
        with_constants(alpha0=0.4)
    with pytest.raises(ValueError, match="intensity"):
        solve_abort_landing(10, k=-1.0)


# ---------------------------------------------------------------------------------------
# The benchmark
# ---------------------------------------------------------------------------------------


def test_matches_literature_at_moderate_mesh(sol100):
    assert sol100.success, sol100.status
    # within 0.05 ft of the converged value, within 1 ft of the published ~502 ft
    assert sol100.h_min_ft == pytest.approx(H_MIN_CONVERGED_FT, abs=0.05)
    assert sol100.h_min_ft == pytest.approx(H_MIN_LITERATURE_FT, abs=1.0)
    assert sol100.iterations < 100


def test_constraints_are_satisfied(sol50):
    r = sol50.result
    assert sol50.success and r.max_violation < 1e-6
    h_min = float(r.v[0])
    assert np.all(r.x_points[:, 1] >= h_min - 1e-6)
    assert np.min(r.x_points[:, 1]) == pytest.approx(h_min, abs=1e-6)  # maximin is active
    assert np.all(r.x_nodes[:, 4] <= C.alpha_max + 1e-8)
    assert np.all(np.abs(r.u_nodes[:, 0]) <= C.u_max + 1e-8)
    np.testing.assert_allclose(r.x_nodes[0], [C.x0, C.h0, C.V0, C.gamma0, C.alpha0, 0.0], atol=1e-7)
    assert r.x_nodes[-1, 3] == pytest.approx(C.gamma_f, abs=1e-7)
    np.testing.assert_allclose(r.x_nodes[:, 5], r.t_nodes, atol=1e-7)  # time state == time
    # the rate limit is active somewhere (bang arcs) and alpha reaches alpha_max
    assert np.max(np.abs(r.u_nodes[:, 0])) > 0.99 * C.u_max
    assert np.max(r.x_nodes[:, 4]) > C.alpha_max - 1e-3


def test_resimulation_matches_collocation(sol100):
    r = sol100.result
    f = abort_landing_dynamics(C)
    tn, un = r.t_nodes, r.u_nodes[:, 0]

    def rhs(t, y):
        return np.asarray(f(y, [np.interp(t, tn, un)], [1.0])).ravel()

    sim = solve_ivp(
        rhs,
        (0.0, C.tf),
        r.x_nodes[0],
        t_eval=np.linspace(0, C.tf, 2001),
        rtol=1e-9,
        atol=1e-9,
        max_step=0.05,
    )
    assert sim.success
    assert np.min(sim.y[1]) == pytest.approx(sol100.h_min_ft, abs=0.5)
    assert np.max(np.abs(np.interp(tn, sim.t, sim.y[1]) - r.x_nodes[:, 1])) < 0.5


def test_wind_intensity_is_a_parameter():
    calm = solve_abort_landing(40, k=0.0)
    strong = solve_abort_landing(40, k=1.2)
    assert calm.success and strong.success
    assert calm.h_min_ft > 580.0 > H_MIN_LITERATURE_FT > strong.h_min_ft


def test_direct_casadi_twin_gives_the_same_optimum():
    spec = importlib.util.spec_from_file_location(
        "bench_windshear", REPO / "benchmarks" / "bench_windshear.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_windshear"] = mod
    spec.loader.exec_module(mod)
    res = mod.run(30, "hermite-simpson", 1, forward_difference=False)
    assert res["landing_opt"]["status"] == res["direct_casadi"]["status"] == "Solve_Succeeded"
    assert abs(res["h_min_difference_ft"]) < 1e-5
    assert set(res["machine"]) >= {"cpu", "cores", "casadi"}


# ---------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="landing-opt")
    sub = p.add_subparsers(dest="command", required=True)
    register(sub, lambda sp: None)
    return p


def test_cli_json_keys(capsys):
    args = _parser().parse_args(
        ["benchmark", "windshear", "--json", "--N", "20", "--max-N", "80", "--tol-ft", "2"]
    )
    assert args.func(args) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    out = json.loads(last)
    assert set(WINDSHEAR_JSON_KEYS) <= set(out)
    assert out["status"] == "Solve_Succeeded" and out["transcription"] == "hermite-simpson"
    assert out["N"] == 40 and out["converged"] is True  # 20 -> 40 changes by < 2 ft
    assert abs(out["h_min_ft"] - H_MIN_LITERATURE_FT) < 2.0
    assert out["solve_s"] > 0 and out["iterations"] > 0


def test_cli_through_main_and_bad_options(monkeypatch, capsys):
    monkeypatch.setattr(moo.cli.app, "_EXTENSIONS", [register])
    rc = moo.cli.main(["benchmark", "windshear", "--N", "1"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "--N 1" in err and len(err.strip().splitlines()) == 1
    assert moo.cli.main(["benchmark", "windshear", "--tol-ft", "0"]) == 2
    assert "windshear" in BENCHMARKS
