"""JSBSim replay of planned approaches (ocp.validate) and ``landing-opt validate``."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from moo.studies.validate import JSON_KEYS
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.objectives import objectives
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.scenario import load_scenario
from ocp.validate import ReplayOptions, check_jsbsim_aircraft, plan_controls, replay
from ocp.validate.closed_loop import TrackingController
from ocp.validate.compare import deviation

V0 = 140.0 * 1852.0 / 3600.0
DURATION = 20.0


@dataclass(frozen=True)
class ShearWind:
    """Test wind with gradients in x and h (floats and CasADi)."""

    def wind(self, x, h):
        return -0.004 * x + 0.0 * h, 0.01 * (h - 300.0) + 0.0 * x


@pytest.fixture(scope="module")
def dyn737():
    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.model.dynamics import LongitudinalDynamics

    return LongitudinalDynamics(load_jsbsim_737())


@pytest.fixture(scope="module")
def trimmed_plan(dyn737):
    """The optimizer's model flying the trimmed 3-deg glide at 140 kt, 300 m, still air."""
    from ocp.model.trim import trim_glide

    tr = trim_glide(dyn737, V0, -np.radians(3.0), 300.0)
    t = np.linspace(0.0, DURATION, int(DURATION / 0.1) + 1)
    return Simulator(dyn737).run(
        tr.state, t, ControlHistory.constant(tr.control), wind_scale=0.0, label="model"
    )


def test_still_air_trimmed_approach_matches_model(trimmed_plan):
    """JSBSim flies the model's trimmed still-air glide at the default latitude, where its
    apparent gravity equals g0, and strays further at the equator (the figures per
    latitude: docs/results/validation.md, block validation-latitude)."""
    jsb = replay(trimmed_plan, None).trajectory
    d = deviation(trimmed_plan, jsb)
    assert d.max_dh_m < 0.05
    assert d.max_dV_mps < 0.01
    assert d.max_dtheta_deg < 0.01
    assert d.max_dalpha_deg < 0.02
    assert abs(jsb["x"][-1] - trimmed_plan["x"][-1]) < 0.5
    assert np.max(jsb["acc"]) < 0.05  # a steady glide: no start-up spike either
    # At the equator the apparent gravity is lower than g0: a larger error.
    d0 = deviation(trimmed_plan, replay(trimmed_plan, None, ReplayOptions(lat_deg=0.0)).trajectory)
    assert d0.max_dh_m > 3 * d.max_dh_m


def test_wind_seen_by_jsbsim_equals_field_at_its_position(trimmed_plan):
    wind = ShearWind()
    jsb = replay(trimmed_plan, wind, duration=10.0).trajectory
    wx, wh = wind.wind(jsb["x"], jsb["h"])
    assert np.max(np.abs(jsb["Wx"] - wx)) < 1e-3  # read back from atmosphere/wind-*-fps
    assert np.max(np.abs(jsb["Wh"] - wh)) < 1e-3
    assert np.ptp(jsb["Wx"]) > 2.0  # the aircraft really flew through the gradient
    # Air-relative speed at t = 0 is the plan's (the wind is set before the first step).
    assert abs(jsb["V"][0] - np.hypot(jsb["vx"][0] - wx[0], jsb["vh"][0] - wh[0])) < 1e-6


def test_no_listening_socket_and_no_files(trimmed_plan, tmp_path, monkeypatch):
    psutil = pytest.importorskip("psutil")
    monkeypatch.chdir(tmp_path)
    replay(trimmed_plan, None, duration=2.0)
    me = psutil.Process()
    conns = (
        me.net_connections(kind="inet")
        if hasattr(me, "net_connections")
        else me.connections(kind="inet")
    )
    assert not [c for c in conns if c.status == psutil.CONN_LISTEN]
    assert not [c for c in conns if c.laddr and c.laddr.port in (5137, 5138, 5139)]
    for table in ("/proc/net/tcp", "/proc/net/tcp6", "/proc/net/udp", "/proc/net/udp6"):
        if not os.path.exists(table):
            continue
        lines = Path(table).read_text().splitlines()[1:]
        ports = {int(ln.split()[1].split(":")[1], 16) for ln in lines}
        assert not ports & {5137, 5139}, table
    assert list(tmp_path.iterdir()) == []  # JSBSim wrote no output file


def test_replays_are_independent_fuel_and_time(trimmed_plan):
    a = replay(trimmed_plan, None, duration=5.0)
    b = replay(trimmed_plan, None, duration=5.0)
    assert a.weight_kg[0] == a.weight_kg[1] == b.weight_kg[0]  # fuel frozen and reset
    assert a.sim_time_s == pytest.approx(5.0) and b.sim_time_s == pytest.approx(5.0)
    assert b.trajectory.t[0] == 0.0
    np.testing.assert_array_equal(a.trajectory.states, b.trajectory.states)
    assert a.jsbsim_distance_m == pytest.approx(a.trajectory["x"][-1], abs=0.5)


def test_engine_spooled_and_configuration(trimmed_plan):
    jsb = replay(trimmed_plan, None, duration=2.0).trajectory
    assert jsb["power"] == pytest.approx(trimmed_plan["power"][: len(jsb)], abs=2e-3)
    assert jsb["thrust"][0] == pytest.approx(trimmed_plan["thrust"][0], rel=2e-3)


def test_closed_loop_corrects_an_unplanned_headwind(trimmed_plan):
    @dataclass(frozen=True)
    class Headwind:
        def wind(self, x, h):
            return -1.5 * (1.0 + np.tanh((x - 400.0) / 100.0)) + 0.0 * h, 0.0 * h

    opts = ReplayOptions()
    tr_ol = replay(trimmed_plan, Headwind(), opts).trajectory
    law = TrackingController(trimmed_plan)
    tr_cl = replay(trimmed_plan, Headwind(), opts, law=law).trajectory
    ol, cl = deviation(trimmed_plan, tr_ol), deviation(trimmed_plan, tr_cl)
    assert ol.max_dh_m > 10.0
    assert cl.max_dh_m < 0.05 * ol.max_dh_m
    # The shear changes the airspeed at once; the loop brings it back.
    dV_cl = abs(tr_cl["V"][-1] - trimmed_plan["V"][-1])
    dV_cl_mid = abs(tr_cl["V"][150] - trimmed_plan["V"][150])
    assert dV_cl < 0.5 and dV_cl < 0.7 * dV_cl_mid  # converging, t = 15 s -> 20 s
    assert dV_cl < 0.5 * abs(tr_ol["V"][-1] - trimmed_plan["V"][-1])


def test_plan_controls_quadratic_on_hermite_simpson_grid():
    t = np.linspace(0.0, 4.0, 9)  # 4 intervals: nodes and midpoints
    u = np.column_stack([0.01 * t**2 - 0.1, 0.5 + 0.02 * t])
    plan = Trajectory(t, np.zeros((9, 7)), u, np.zeros((9, 17)))
    ch = plan_controls(plan)
    tt = np.linspace(0.0, 4.0, 101)
    np.testing.assert_allclose(ch(tt)[:, 0], 0.01 * tt**2 - 0.1, atol=2e-5)
    lin = plan_controls(Trajectory(t[:8], np.zeros((8, 7)), u[:8], np.zeros((8, 17))))
    assert lin.t.size == 8  # not a Hermite-Simpson grid: linear


def test_refuses_another_aircraft(example_aircraft, tmp_path, trimmed_plan):
    with pytest.raises(ValueError, match="generic twin-jet"):
        check_jsbsim_aircraft(example_aircraft)
    check_jsbsim_aircraft("jsbsim:737")
    from moo.studies.validate import validate_run

    run = _run_folder(tmp_path, trimmed_plan, aircraft="example_aircraft.toml")
    with pytest.raises(ValueError, match="example_aircraft.toml"):
        validate_run(run)


def _run_folder(tmp_path: Path, plan: Trajectory, aircraft: str = "jsbsim:737") -> Path:
    run = tmp_path / "run"
    run.mkdir()
    (run / "scenario.toml").write_text(
        f'[aircraft]\nmodel = "{aircraft}"\n[approach]\nduration = "{DURATION} s"\n'
        '[wind]\nmodel = "none"\n[aero]\nmodel = "analytic"\n'
    )
    plan.to_csv(run / "solution.csv")
    return run


def test_cli_json_keys(tmp_path, trimmed_plan, monkeypatch, capsys):
    import moo.cli.app as cli

    run = _run_folder(tmp_path, trimmed_plan)
    (run / "pareto").mkdir()
    trimmed_plan.to_csv(run / "pareto" / "p0.csv")
    out = tmp_path / "val"
    rc = cli.main(
        ["validate", str(run), "--json", "--closed-loop", "--all", "--no-plots", "--out", str(out)]
    )
    assert rc == 0
    obj = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(obj) == {*JSON_KEYS, "closed_loop"}
    assert set(obj["closed_loop"]) == set(JSON_KEYS)
    assert obj["max_dh_m"] < 0.3 and obj["closed_loop"]["max_dh_m"] < 0.3
    # The objectives are the plan's and the flight's, each recomputed here from its own
    # trajectory (the plan in memory, not the CSV the command read; a fresh replay): the
    # CSV round trip changes J by ~1e-8.  They differ (-0.6 % measured: the flight is
    # 5 mm lower), so the JSBSim figures cannot be the plan's own.
    spec = load_scenario(run / "scenario.toml").objective
    de0 = float(trimmed_plan["delta_e"][0])
    plan_o = objectives(trimmed_plan, spec, delta_e0=de0)
    flown_o = objectives(replay(trimmed_plan, None).trajectory, spec, delta_e0=de0)
    assert obj["J_opt"] == pytest.approx(plan_o.J, rel=1e-6)
    assert obj["acc_max_opt"] == pytest.approx(plan_o.acc_max, rel=1e-6)
    assert obj["J_jsbsim"] == pytest.approx(flown_o.J, rel=1e-6)
    assert obj["acc_max_jsbsim"] == pytest.approx(flown_o.acc_max, rel=1e-6)
    assert abs(obj["J_jsbsim"] - obj["J_opt"]) > 1e-3 * obj["J_opt"]
    rows = (out / "deviations.csv").read_text().splitlines()
    assert len(rows) == 1 + 4  # solution and one Pareto point, open and closed loop
    rc = cli.main(["validate", str(run), "--json", "--no-plots", "--out", str(out)])
    assert set(json.loads(capsys.readouterr().out.strip().splitlines()[-1])) == set(JSON_KEYS)


def test_cli_refusal_is_one_line(tmp_path, trimmed_plan, monkeypatch, capsys):
    import moo.cli.app as cli

    run = _run_folder(tmp_path, trimmed_plan, aircraft="my_plane.toml")
    assert cli.main(["validate", str(run), "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "my_plane.toml" in err and len(err.splitlines()) == 1


@dataclass(frozen=True)
class _CLOffset:
    """An aerodynamic model with a constant lift-coefficient error (floats and CasADi)."""

    base: Any
    dCL: float

    def __call__(self, alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl):
        CL, CD, Cm = self.base(alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl)
        return CL + self.dCL, CD, Cm


@pytest.fixture(scope="module")
def spool_plan(dyn737):
    """The model flying idle, then a slow spool-up ramp (as the microburst plan does)."""
    from ocp.model.trim import trim_glide

    tr = trim_glide(dyn737, V0, -np.radians(3.0), 300.0)
    de, th0 = tr.control
    tk = np.array([0.0, 1.0, 3.0, 5.0, 11.0, 14.0])
    thr = np.array([th0, th0, 0.02, 0.02, 0.9, 0.9])
    u = ControlHistory(tk, np.column_stack([np.full(tk.size, de), thr]))
    t = np.linspace(0.0, 14.0, 141)
    return Simulator(dyn737).run(tr.state, t, u, wind_scale=0.0, label="spool plan")


def test_n2_command_reproduces_the_plans_engine_state(spool_plan, dyn737):
    """JSBSim's turbine is a rate-limited N2 servo: commanding the plan's N2 history
    reproduces it, the plan's throttle (smoothed spool model) does not."""
    from ocp.validate.replay import n2_command

    ch = n2_command(spool_plan, dyn737.aircraft.thrust)
    assert ch(spool_plan.t)[:, 1] == pytest.approx(spool_plan["power"], abs=2e-3)
    n2 = replay(spool_plan, None).trajectory
    thr = replay(spool_plan, None, ReplayOptions(engine_command="throttle")).trajectory
    err_n2 = np.max(np.abs(n2["power"] - spool_plan["power"]))
    err_thr = np.max(np.abs(thr["power"] - spool_plan["power"]))
    assert err_n2 < 4e-3 < err_thr
    with pytest.raises(ValueError, match="engine_command"):
        ReplayOptions(engine_command="n1")


def test_breakdown_rows_isolate_engine_and_airframe(spool_plan, dyn737):
    """The airframe row must not contain the engine difference (the forced engine state
    follows JSBSim's N2, not a second spool model)."""
    from ocp.validate.compare import breakdown, forced_engine, forcing_controls

    ac = dyn737.aircraft
    b_thr = breakdown(spool_plan, None, ac, ac, ReplayOptions(engine_command="throttle"))
    jsb = replay(spool_plan, None).trajectory
    b_n2 = breakdown(spool_plan, None, ac, ac, jsbsim=jsb)
    for b in (b_thr, b_n2):
        assert b["aero_database"].max_dh_m < 1e-6  # no database error: nothing to attribute
        assert b["airframe"].max_dh_m < 0.1
    # A known "database error" (CL + 0.01 everywhere in the optimizer's aircraft) lands in
    # the aero-database row and nowhere else.  The plan was flown with the exact model, so
    # that row must equal the transcription row (plan vs the offset model) up to the exact
    # model's own re-simulation error (6e-5 m measured); 3.57 m measured after 14 s.
    off = ac.with_aero(_CLOffset(ac.aero, 0.01))
    b_off = breakdown(spool_plan, None, off, ac, jsbsim=jsb)
    assert b_off["aero_database"].max_dh_m > 2.0
    assert b_off["aero_database"].max_dh_m == pytest.approx(
        b_off["transcription"].max_dh_m, abs=10 * b_n2["transcription"].max_dh_m + 1e-4
    )
    for row in ("spool", "airframe", "total"):  # rows without the optimizer's aircraft
        assert b_off[row] == b_n2[row], row
    assert b_thr["spool"].max_dh_m > 3 * b_thr["airframe"].max_dh_m
    assert b_n2["spool"].max_dh_m < 0.5 * b_thr["spool"].max_dh_m
    # The forced engine state follows the given history.
    t = spool_plan.t
    p = 0.5 + 0.4 * np.sin(0.5 * t)
    sim = Simulator(LongitudinalDynamics(forced_engine(ac)))
    x0 = spool_plan.states[0].copy()
    x0[6] = p[0]
    tr = sim.run(x0, t, forcing_controls(t, spool_plan["delta_e"], p), wind_scale=0.0)
    assert tr["power"] == pytest.approx(p, abs=1e-3)


def test_default_latitude_matches_model_gravity():
    from ocp.model.atmosphere import G0
    from ocp.validate.gravity import apparent_gravity
    from ocp.validate.replay import DEFAULT_LAT_DEG

    assert abs(apparent_gravity(DEFAULT_LAT_DEG) - G0) < 5e-5
    assert abs(apparent_gravity(45.0) - G0) > 1e-3  # the former default: -0.022 %
