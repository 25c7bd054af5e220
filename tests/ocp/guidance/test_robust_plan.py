"""The robust multi-scenario plan (``ocp.guidance.robust_plan``, ``ocp.guidance.robust``).

The solves build JIT-compiled NLPs, compiled afresh in every test run (the run's own
cache, tests/conftest.py): the K = 4 plan is among the suite's longest setups, hence
``slow``.
"""

from __future__ import annotations

import numpy as np
import pytest

from ocp.guidance.robust_plan import RobustPlanSettings


def test_settings_are_validated() -> None:
    s = RobustPlanSettings()
    assert (s.scenarios, s.seed, s.intervals, s.duration_s) == (4, 1_000_003, 60, None)
    for bad in (
        {"scenarios": 0},
        {"scenarios": 2.0},
        {"seed": -1},
        {"intervals": 1},
        {"duration_s": 0.5},
        {"duration_s": float("nan")},
        {"max_iter": 0},
    ):
        with pytest.raises(ValueError, match="RobustPlanSettings"):
            RobustPlanSettings(**bad)


@pytest.fixture(scope="module")
def setup():
    """The default scenario, its plans solved once their model is compiled
    (``[solver] jit_background = "off"``; the same numbers either way, docs/guides/ocp.md):
    the four-wind NLP's 200 iterations take longer in CasADi's virtual machine than its
    compilation and the compiled solve together, and use more CPU."""
    from ocp.guidance.flight import approach_start
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario, scenario_from_dict

    default = load_scenario()
    solver = {**default.raw.get("solver", {}), "jit_background": "off"}
    sc = scenario_from_dict({**default.raw, "solver": solver}, default.source)
    ac = sc.aircraft()
    return sc, ac, approach_start(sc.approach, LongitudinalDynamics(ac))


@pytest.fixture(scope="module")
def nominal(setup):
    """K = 1: the scenario's own microburst, from the guided flights' start."""
    from ocp.guidance.robust import start_state
    from ocp.guidance.robust_plan import robust_plan

    sc, ac, st = setup
    return robust_plan(sc, None, RobustPlanSettings(), start_state(st), aircraft=ac)


@pytest.fixture(scope="module")
def robust(setup):
    """The default robust plan: K = 4 draws of the default seed."""
    from ocp.guidance.robust import robust_plan_for_draws

    sc, ac, st = setup
    return robust_plan_for_draws(sc, RobustPlanSettings(), start=st, aircraft=ac)


def _resimulated_error(plan, k: int, aircraft, wind, t_max: float = np.inf) -> tuple[float, float]:
    """Largest |dh| (m) and |dV| (m/s) up to ``t_max`` (s) between scenario k's
    collocated trajectory and the shared controls flown by CVODES in its wind."""
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import Simulator

    tr = plan.scenario_trajectories[k]
    dyn = LongitudinalDynamics(aircraft, wind=wind)
    sim = Simulator(dyn).run(tr.states[0], tr.t, plan.controls, wind_scale=1.0)
    keep = tr.t <= t_max
    dh, dV = np.abs(sim["h"] - tr["h"])[keep], np.abs(sim["V"] - tr["V"])[keep]
    return float(np.max(dh)), float(np.max(dV))


@pytest.mark.slow
def test_one_scenario_is_the_landing_ocp_from_the_same_start(setup, nominal) -> None:
    """K = 1 is the landing OCP with the same start fixed ("paper" entry, no design),
    mesh and options: same J, same trajectory; and the shared controls re-flown by CVODES
    reproduce the collocated flight (Hermite-Simpson, 1 s intervals: within 0.5 m and
    0.1 m/s, the landing OCP's re-simulation tolerances)."""
    from dataclasses import replace

    from ocp.guidance.robust import start_state
    from ocp.landing.config import ocp_config, with_aero_box
    from ocp.landing.problem import LandingOCP
    from ocp.landing.solution import make_solution
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.solver.collocation import HermiteSimpson

    sc, ac, st = setup
    assert nominal.success and len(nominal.scenario_trajectories) == 1
    cfg = ocp_config(sc)
    opts = replace(with_aero_box(cfg.options, ac), entry="paper")
    ocp = LandingOCP(
        LongitudinalDynamics(ac, wind=sc.wind()), sc.objective, opts, HermiteSimpson(60), cfg.solver
    )
    s = start_state(st)
    sol = make_solution(ocp, ocp.solve(ocp.params(s[:7], float(s[7]), float(s[8]))))
    assert sol.success
    assert nominal.J_per_scenario[0] == pytest.approx(sol.J, rel=1e-4)
    assert nominal.acc_max == pytest.approx(sol.acc_max, rel=1e-3)
    tr = nominal.trajectory
    assert np.max(np.abs(tr["h"] - sol.trajectory["h"])) < 0.05
    assert np.max(np.abs(tr["delta_e"] - sol.trajectory["delta_e"])) < 1e-3
    assert np.allclose(tr.states[0], s[:7], atol=1e-6)
    dh, dV = _resimulated_error(nominal, 0, ac, sc.wind())
    assert dh < 0.5 and dV < 0.1, (dh, dV)


@pytest.mark.slow
def test_default_robust_plan(setup, nominal, robust) -> None:
    """K = 4 (default seed): solved; every scenario above the floor and within the alpha
    limits; one control history for all by construction, starting at the guided
    flights' start; re-flown by CVODES in each wind it matches its collocated copy;
    it differs from the nominal plan, and in the nominal microburst it does worse than
    the nominal optimum (robustness costs something)."""
    from ocp.guidance.robust import plan_draws, start_state
    from ocp.landing.config import ocp_config, with_aero_box
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.objectives import objectives
    from ocp.model.simulate import Simulator

    sc, ac, st = setup
    assert robust.success, robust.status
    assert robust.max_violation < 1e-6
    assert len(robust.scenario_trajectories) == 4 and len(robust.J_per_scenario) == 4
    opts = with_aero_box(ocp_config(sc).options, ac)
    lim = ac.limits
    a_lo, a_hi = (
        max(lim.alpha_min_rad, opts.alpha_box[0]),
        min(lim.alpha_max_rad, opts.alpha_box[1]),
    )
    for tr in robust.scenario_trajectories:
        assert np.min(tr["h"]) >= opts.h_floor - 1e-6
        assert np.all(tr["alpha"] >= a_lo - 1e-6) and np.all(tr["alpha"] <= a_hi + 1e-6)
        assert np.array_equal(tr.controls, robust.trajectory.controls)  # shared, exactly
        assert np.allclose(tr.states[0], start_state(st)[:7], atol=1e-6)
        assert np.max(tr["acc"]) <= robust.a_max + 1e-6
    assert np.allclose(robust.trajectory.controls[0], st.plan.controls[0], atol=1e-8)
    mean = np.mean([tr.states for tr in robust.scenario_trajectories], axis=0)
    assert np.allclose(robust.trajectory.states, mean)
    # Re-flown open loop by CVODES, each copy matches its collocated flight closely over
    # the first 30 s; later the controls ride the elevator stops and rate limits
    # (bang-bang on 1 s intervals) and the open-loop flight drifts (measured:
    # benchmarks/robust_plan_tables.py, docs/guides/guidance.md).  The plan is a
    # tracking reference, flown closed loop; these bounds guard regressions.
    for k, d in enumerate(plan_draws(sc, RobustPlanSettings())):
        dh, dV = _resimulated_error(robust, k, ac, d.wind(), t_max=30.0)
        assert dh < 1.0 and dV < 0.3, (k, dh, dV)
        dh_all, _ = _resimulated_error(robust, k, ac, d.wind())
        assert dh_all < 30.0, (k, dh_all)
    # not the nominal plan, and worse than it in the nominal microburst
    de_diff = np.max(np.abs(robust.trajectory["delta_e"] - nominal.trajectory["delta_e"]))
    assert de_diff > np.radians(0.5)
    dyn = LongitudinalDynamics(ac, wind=sc.wind())
    t = nominal.trajectory.t
    flown = Simulator(dyn).run(nominal.trajectory.states[0], t, robust.controls)
    J_robust_in_nominal = objectives(flown, sc.objective, delta_e0=float(st.plan.controls[0, 0])).J
    assert J_robust_in_nominal > 2.0 * nominal.J_per_scenario[0]


@pytest.mark.slow
def test_default_robust_plan_flies_in_jsbsim(setup, robust) -> None:
    """Tracked in JSBSim through still air (then the glide path), the default robust plan
    does not crash."""
    pytest.importorskip("jsbsim")
    from ocp.guidance.flight import fly_plan

    sc, _, st = setup
    f = fly_plan(robust.trajectory, st, sc.wind(), wind_scale=0.0)
    assert not f.outcome.crashed, f.outcome.crash_reason
    assert f.outcome.reached_threshold
