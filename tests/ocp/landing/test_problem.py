"""The landing OCP: solves, re-simulates, honours its constraints, beats fixed control."""

from __future__ import annotations

import numpy as np
import pytest

from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOCP, LandingOptions
from ocp.landing.solution import make_solution, resimulate
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.simulate import Simulator
from ocp.population.fixed_control import PaperDesign, fixed_control_run
from ocp.solver.collocation import HermiteSimpson, Radau, Trapezoidal
from ocp.solver.nlp import SolverOptions
from tests.conftest import small_landing_ocp

# The default graph (MX with the per-point model JIT-compiled) is tested once below; the
# other tests use SX, which needs no compiler, to keep the suite fast.
SX = SolverOptions(symbolic="SX")


@pytest.fixture(scope="module")
def setup():
    sc, dyn, trim, ocp = small_landing_ocp()
    params = ocp.params(
        trim.state, trim.delta_e, trim.throttle, wind_scale=1.0, objective=Objective.j_only()
    )
    sol = make_solution(ocp, ocp.solve(params))
    return sc, dyn, trim, ocp, params, sol


def test_solves_and_resimulates(setup):
    sc, dyn, trim, ocp, params, sol = setup
    assert sol.success, sol.status
    rs = resimulate(ocp, sol)
    assert rs.max_dh_m < 0.5
    assert rs.max_dV_mps < 0.1


def test_constraints_hold_at_the_solution(setup):
    sc, dyn, trim, ocp, params, sol = setup
    lim = dyn.aircraft.limits
    tr = sol.trajectory
    assert sol.max_violation < 1e-6
    assert np.all(tr["alpha"] <= lim.alpha_max_rad + 1e-7)
    assert np.all(tr["h"] >= ocp.options.h_floor - 1e-6)
    assert np.all(
        np.abs(np.diff(tr["delta_e"]) / np.diff(tr.t)) <= lim.delta_e_rate_max_rad_s + 1e-6
    )
    assert np.all(tr["throttle"] <= 1 + 1e-9) and np.all(tr["throttle"] >= -1e-9)
    # initial state is the parameter
    np.testing.assert_allclose(tr.states[0], trim.state, atol=1e-6)


def test_optimum_beats_fixed_control(setup):
    sc, dyn, trim, ocp, params, sol = setup
    t = np.linspace(0.0, 40.0, 401)
    design = PaperDesign(trim.alpha, trim.mach, trim.theta, trim.delta_e)
    fixed = fixed_control_run(dyn, Simulator(dyn), design, trim.throttle, 300.0, t, sc.objective)
    assert sol.J < 0.1 * fixed.objectives.J


def test_epsilon_constraint_binds_and_costs_J(setup):
    sc, dyn, trim, ocp, params, sol = setup
    eps = 0.6 * sol.acc_max
    p = ocp.params(
        trim.state, trim.delta_e, trim.throttle, wind_scale=1.0, objective=Objective.bound(eps)
    )
    tight = make_solution(ocp, ocp.solve(p, warm=sol.result))
    assert tight.success, tight.status
    assert tight.acc_max <= eps + 1e-5
    assert tight.acc_max > eps - 1e-3  # binds
    assert tight.J > sol.J


def test_warm_start_takes_fewer_iterations(setup):
    # The sweep use case: a small step of the epsilon bound from the previous optimum.
    sc, dyn, trim, ocp, params, sol = setup
    p = ocp.params(
        trim.state, trim.delta_e, trim.throttle, objective=Objective.bound(0.9 * sol.acc_max)
    )
    cold = ocp.solve(p)
    warm = ocp.solve(p, warm=sol.result)
    assert cold.success and warm.success
    assert warm.iterations < cold.iterations
    # Same optimum up to the flat directions of the throttle near idle (local optima
    # differ by a few 1e-4 of the objective).
    assert warm.objective == pytest.approx(cold.objective, rel=2e-3)


def test_infeasible_scenario_reports_named_constraints(setup):
    sc, dyn, trim, ocp, params, sol = setup
    bad = LandingOCP(
        dyn, sc.objective, LandingOptions(duration=40.0, h_floor=400.0), Trapezoidal(10), SX
    )
    res = bad.solve(bad.params(trim.state, trim.delta_e, trim.throttle))
    assert not res.success
    assert "Infeasible" in res.status or "Restoration" in res.status
    # The floor (400 m) is above the initial altitude (300 m).  IPOPT keeps the state bound
    # h >= h_floor at every node, so what breaks is the initial-value constraint h(0) = h0,
    # by the whole 100 m: it is named, largest, and has no time (a boundary constraint).
    assert trim.state[1] == pytest.approx(300.0)
    worst = res.violations[0]
    assert worst.name == "boundary initial h" and worst.t is None
    assert worst.value == pytest.approx(400.0 - trim.state[1], abs=1e-3)


@pytest.mark.parametrize("make", [lambda: Radau(10, degree=3), lambda: Trapezoidal(40)])
def test_other_transcriptions_agree(setup, make):
    sc, dyn, trim, ocp, params, sol = setup
    other = LandingOCP(dyn, sc.objective, LandingOptions(duration=40.0), make(), SX)
    s = make_solution(other, other.solve(params))
    assert s.success
    assert s.J == pytest.approx(sol.J, rel=0.25, abs=2.0)
    assert s.acc_max == pytest.approx(sol.acc_max, rel=0.1)


def test_cli_solve_json_and_run_folder(tmp_path, capsys):
    import json

    from moo.cli.app import main

    scenario = tmp_path / "s.toml"
    scenario.write_text(
        '[approach]\nduration = "30 s"\n[wind]\nmodel = "microburst"\nX1 = "500 m"\n'
        'XL = "1500 m"\n[ocp]\nintervals = 15\n[solver]\nsymbolic = "SX"\n'
    )
    out = tmp_path / "run"
    assert main(["solve", str(scenario), "--out", str(out), "--json", "--no-plots"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(s) == {
        "status",
        "J",
        "acc_max",
        "iterations",
        "solve_s",
        "resim_max_dh_m",
        "resim_max_dV_mps",
        "J_fixed_control",
        "acc_max_fixed_control",
    }
    assert s["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert s["J"] < s["J_fixed_control"]
    assert s["resim_max_dh_m"] < 1.0
    for name in ("scenario.toml", "solution.csv", "resimulated.csv", "summary.json"):
        assert (out / name).exists()


def test_jit_compiled_model_matches_sx_and_is_cached(setup, tmp_path, monkeypatch):
    from ocp.solver.jit_cache import compiler_available, jit_cache_dir

    if not compiler_available():
        pytest.skip("no C compiler")
    sc, _, trim, _, params, _ = setup
    monkeypatch.setenv("LANDING_OPT_CACHE", str(tmp_path))
    # The symbolic 737 (smaller than the Kriging model: a quicker compile).
    dyn = LongitudinalDynamics(sc.base_aircraft(), wind=sc.wind())
    opts = LandingOptions(duration=40.0)
    ref = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), SX).solve(params)
    jit = SolverOptions(symbolic="MX", jit=True)
    a = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), jit)
    ra = a.solve(params)
    assert ra.success and ref.success
    np.testing.assert_allclose(ra.x_nodes, ref.x_nodes, rtol=1e-6, atol=1e-6)
    pattern = "[0-9a-f]" * 64 + ".o"
    objects = sorted(jit_cache_dir().glob(pattern))
    assert objects
    stamps = [o.stat().st_mtime_ns for o in objects]
    b = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), jit)
    assert b.solve(params).iterations == ra.iterations
    assert sorted(jit_cache_dir().glob(pattern)) == objects  # cache hits, nothing recompiled
    assert [o.stat().st_mtime_ns for o in objects] == stamps


def test_jit_background_solves_uncompiled_then_switches_to_the_compiled_code(
    setup, tmp_path, monkeypatch
):
    """On an empty cache, ``jit_background`` builds the NLP with the model in CasADi's
    virtual machine and compiles it meanwhile; the first solve gives the compiled code's
    numbers bit for bit, and the first solve after the compilation uses the compiled
    functions (their objects in the cache, nothing compiled again)."""
    from dataclasses import replace

    from ocp.solver.jit_cache import compiler_available, jit_cache_dir

    if not compiler_available():
        pytest.skip("no C compiler")
    sc, _, trim, _, params, _ = setup
    monkeypatch.setenv("LANDING_OPT_CACHE", str(tmp_path))
    dyn = LongitudinalDynamics(sc.base_aircraft(), wind=sc.wind())
    opts = LandingOptions(duration=40.0)
    jit = SolverOptions(symbolic="MX", jit=True)
    bg = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), replace(jit, jit_background=True))
    assert bg.nlp._compiling is not None  # started uncompiled
    first = bg.solve(params)
    bg.nlp._compiling.wait()
    pattern = "[0-9a-f]" * 64 + ".o"
    objects = sorted(jit_cache_dir().glob(pattern))
    assert len(objects) >= 3  # the model, its point Jacobian and Hessian
    second = bg.solve(params)
    assert bg.nlp._compiling is None and not bg.nlp.compiling
    compiled = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), jit).solve(params)
    assert sorted(jit_cache_dir().glob(pattern)) == objects  # all hits
    for res in (first, second):
        assert res.iterations == compiled.iterations
        np.testing.assert_array_equal(res.z, compiled.z)


def test_robustness_command_json(tmp_path, capsys):
    import json

    from moo.cli.app import main

    scenario = tmp_path / "s.toml"
    scenario.write_text(
        '[approach]\nduration = "30 s"\n[aero]\nmodel = "analytic"\n'
        '[ocp]\nintervals = 15\n[solver]\nsymbolic = "SX"\n'
    )
    assert main(["benchmark", "robustness", str(scenario), "--n", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(out) == {"attempted", "solved", "median_iterations", "median_solve_s", "failures"}
    assert out["attempted"] == 4
    assert out["solved"] + sum(out["failures"].values()) == 4
    assert out["solved"] >= 3


def test_mesh_refinement_reduces_the_resimulation_error(setup):
    from ocp.landing.refine import solve_with_refinement

    sc, _, trim, _, params, _ = setup
    dyn = LongitudinalDynamics(sc.base_aircraft(), wind=sc.wind())
    coarse = LandingOCP(dyn, sc.objective, LandingOptions(duration=40.0), Trapezoidal(12), SX)
    out = solve_with_refinement(coarse, params, tol_h_m=0.3, tol_V_mps=0.05, max_rounds=2)
    first, rest = out.rounds[0], out.rounds[1:]
    assert first.max_dh_m > 0.3  # the coarse mesh is not good enough ...
    assert rest and rest[0].n_intervals > first.n_intervals  # ... so it was refined ...
    assert min(r.max_dh_m for r in rest) < 0.5 * first.max_dh_m  # ... and the error fell
    assert out.ocp.transcription.n_intervals == out.rounds[-1].n_intervals
    # the last check is the final solution's re-simulation, handed to the caller
    from ocp.landing.solution import resimulate

    again = resimulate(out.ocp, out.solution)
    assert out.resimulation.max_dh_m == again.max_dh_m == out.rounds[-1].max_dh_m
    np.testing.assert_array_equal(out.resimulation.trajectory.states, again.trajectory.states)


def test_fixed_distance_horizon_reaches_the_point(setup):
    sc, dyn, trim, _, params, _ = setup
    opts = LandingOptions(horizon="distance", distance=2500.0, duration=35.0)
    ocp = LandingOCP(dyn, sc.objective, opts, HermiteSimpson(20), SX)
    sol = make_solution(ocp, ocp.solve(params))
    assert sol.success, sol.status
    assert sol.trajectory["x"][-1] == pytest.approx(trim.state[0] + 2500.0, abs=1e-3)
    tf = sol.trajectory.t[-1]
    assert 2500.0 / 90.0 < tf < 2500.0 / 55.0  # flown at a plausible ground speed
    assert tf == pytest.approx(sol.result.v[1])
