"""Landing OCP behaviour users hit beyond the default mode: J referenced to alpha(0) (the
paper's reading), and the acceleration flown between collocation points."""

from __future__ import annotations

import numpy as np
import pytest

from ocp.landing.objective import Objective
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.solution import acceleration_check
from ocp.model.objectives import ObjectiveSpec, objectives
from ocp.scenario import scenario_from_dict

# The symbolic 737 through a short microburst, 30 s on 25 intervals (1.2 s, the default
# interval length): seconds per solve.
DOC = {
    "approach": {"duration": "30 s", "dt": "0.5 s"},
    "aero": {"model": "analytic"},
    "wind": {"model": "microburst", "KW": "15 m/s", "X1": "500 m", "XL": "2000 m"},
    "ocp": {"intervals": 25},
}


@pytest.fixture(scope="module")
def setups():
    glide = scenario_from_dict(DOC)
    alpha0 = scenario_from_dict({**DOC, "objective": {"reference_angle": "alpha0"}})
    return build_landing_ocp(glide), build_landing_ocp(alpha0)


def test_alpha0_reference_mode_measures_J_against_the_initial_alpha(setups):
    glide, alpha0 = setups
    assert alpha0.flight.scenario.objective.reference_angle is None
    p_glide, p_alpha = glide.ocp.unpack(glide.params()), alpha0.ocp.unpack(alpha0.params())
    trim = alpha0.flight.trim
    assert p_alpha.a0 == pytest.approx(trim.alpha, abs=1e-12)  # alpha(0) of the trim
    assert p_glide.a0 == pytest.approx(glide.flight.scenario.approach.glide_slope, abs=1e-12)
    assert abs(trim.alpha - glide.flight.scenario.approach.glide_slope) > np.radians(1.0)
    s_glide, s_alpha = glide.solve(), alpha0.solve()
    assert s_glide.success and s_alpha.success
    # Each optimum's J, re-evaluated on its own trajectory with its own reference, agrees
    # with the OCP's; with the other reference it is worse (J measures distance to a line).
    spec_alpha = ObjectiveSpec(reference_angle=None, **_weights(alpha0))
    spec_glide = ObjectiveSpec(reference_angle=p_glide.a0, **_weights(glide))
    de0 = float(trim.delta_e)
    J_aa = objectives(s_alpha.trajectory, spec_alpha, delta_e0=de0).J
    J_ag = objectives(s_alpha.trajectory, spec_glide, delta_e0=de0).J
    assert J_aa == pytest.approx(s_alpha.J, rel=0.05)
    assert J_ag > 1.5 * J_aa
    # The alpha0 optimum flies along the line at alpha(0) below the horizon: lower.
    assert s_alpha.trajectory["h"][-1] < s_glide.trajectory["h"][-1] - 10.0


def _weights(setup) -> dict:
    o = setup.flight.scenario.objective
    return {"w_distance": o.w_distance, "w_elevator": o.w_elevator, "w_terminal": o.w_terminal}


@pytest.mark.parametrize(("weight", "bound"), [(1.0, 0.03), (0.0, 0.20)])
def test_acceleration_between_collocation_points_is_reported_and_bounded(setups, weight, bound):
    """The epigraph bound holds at the constraint points only.  Measured (docs/guides/ocp.md):
    J-only 0.2 % above the OCP's acc_max here (1.4 % on the default scenario); acc-only,
    where the bound is active over whole arcs, 13 % here (36 % with 2 s intervals, 5 % with
    0.6 s; 7.5 % on the default scenario)."""
    glide, _ = setups
    sol = glide.solve(glide.params(objective=Objective.weighted(weight)))
    assert sol.success
    check = acceleration_check(glide.ocp, sol, dt=0.01)
    assert check.acc_max_ocp == pytest.approx(sol.acc_max)
    assert check.dt_s == 0.01 and 0.0 <= check.t_at_s <= 30.0
    assert -0.01 < check.excess < bound, check
