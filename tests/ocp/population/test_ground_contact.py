"""Fixed-control flights end at ground contact, recorded as a crash; the GA treats a crash
as infeasible (graded by how early it happened), never as a large J."""

from __future__ import annotations

import numpy as np
import pytest

from moo.evaluations.problems import EvalTask, ProblemSpec, constraint_violation
from moo.evaluations.simulated import FixedControlEvaluator
from ocp.landing.design import DEFAULT_DESIGN_BOX
from ocp.landing.recipe import flight_setup
from ocp.model.simulate import ControlHistory, Simulator
from ocp.population.fixed_control import PaperDesign, fixed_control_run
from ocp.scenario import scenario_from_dict

DOC = {
    "approach": {"duration": "40 s", "dt": "0.5 s"},
    "aero": {"model": "analytic"},
    "wind": {"model": "microburst", "KW": "20 m/s", "X1": "300 m", "XL": "2000 m"},
}


@pytest.fixture(scope="module")
def flight():
    return flight_setup(scenario_from_dict(DOC))


def _run(flight, design):
    sc = flight.scenario
    ap = sc.approach
    return fixed_control_run(
        flight.dyn,
        Simulator(flight.dyn),
        design,
        flight.trim.throttle,
        ap.h0,
        ap.time_grid,
        sc.objective,
        x0=ap.x0,
    )


def test_flight_ends_exactly_at_ground_contact(flight):
    tr = flight.trim
    run = _run(flight, PaperDesign(tr.alpha, tr.mach, tr.theta, tr.delta_e))
    traj = run.trajectory
    assert run.crashed
    assert traj["h"][-1] == 0.0 and np.all(traj["h"][:-1] > 0.0)
    assert traj.t[-1] == run.contact_time_s and traj["x"][-1] == run.contact_x_m
    t_grid = flight.scenario.approach.time_grid
    assert run.contact_time_s < t_grid[-1]
    # The contact lies inside the output interval where h changed sign, interpolated.
    k = np.searchsorted(t_grid, run.contact_time_s)
    assert t_grid[k - 1] < run.contact_time_s <= t_grid[k]
    assert run.describe_crash().startswith("crashed: ground contact at t = ")
    # Without the stop the model flies on below the ground (where J keeps growing).
    ap = flight.scenario.approach
    state0 = traj.states[0]
    below = Simulator(flight.dyn).run(
        state0, ap.time_grid, ControlHistory.constant((tr.delta_e, tr.throttle))
    )
    assert below["h"][-1] < -10.0 and below.t[-1] == t_grid[-1]
    # The contact point agrees with the unstopped flight at the same time (linear
    # interpolation inside a 0.5 s interval: centimetres).
    assert np.interp(run.contact_time_s, below.t, below["h"]) == pytest.approx(0.0, abs=0.05)
    assert np.interp(run.contact_time_s, below.t, below["x"]) == pytest.approx(
        run.contact_x_m, abs=0.5
    )


def test_still_air_flight_is_not_a_crash(flight):
    sc = scenario_from_dict({**DOC, "wind": {"model": "none"}})
    calm = flight_setup(sc)
    tr = calm.trim
    run = _run(calm, PaperDesign(tr.alpha, tr.mach, tr.theta, tr.delta_e))
    assert not run.crashed and np.isnan(run.contact_time_s) and run.describe_crash() == ""
    assert run.trajectory.t[-1] == pytest.approx(40.0)


def test_ga_evaluation_of_a_crash_is_infeasible_and_graded(flight):
    spec = ProblemSpec("fixed-control", DOC, "", DEFAULT_DESIGN_BOX)
    ev = FixedControlEvaluator(spec)
    tr = flight.trim
    nose_down = EvalTask("a", 0, 0, np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e + 0.05]))
    trimmed = EvalTask("b", 0, 1, np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e]))
    r_down, r_trim = ev.evaluate(nose_down), ev.evaluate(trimmed)
    for r in (r_down, r_trim):
        assert not r.success and r.status.startswith("crashed: ground contact")
        assert np.isnan(r.J) and np.isnan(r.acc_max)  # no J enters the front
        assert r.extra["crashed"] and np.isfinite(r.extra["J_flown"])
        assert 0.0 < constraint_violation(r.success, r.extra) <= 1.0
    # Elevator down: earlier contact, larger violation.
    assert r_down.extra["contact_time_s"] < r_trim.extra["contact_time_s"]
    assert constraint_violation(False, r_down.extra) > constraint_violation(False, r_trim.extra)
    assert constraint_violation(True, {}) == -1.0
    assert constraint_violation(False, {}) == 1.0  # solver failures, errors, lost workers
