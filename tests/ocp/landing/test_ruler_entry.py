"""The ruler (plans re-flown on a 0.05 s grid, bounds backed off) and the entry modes of the
landing OCP (trimmed entry with a gate, the paper's initial state, free design), on the
small analytic scenario."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ocp.config import ConfigError
from ocp.landing.config import ocp_config
from ocp.landing.objective import Objective
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.ruler import FineGrid, solve_on_ruler
from ocp.landing.solution import control_history, make_solution
from ocp.landing.warm_start import WARM_MAX_ITER, solve_warm_or_cold
from ocp.model.simulate import Simulator
from ocp.scenario import load_scenario, scenario_from_dict
from tests.conftest import TINY


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("scen") / "tiny.toml"
    path.write_text(TINY)
    return load_scenario(path)


def _setup(scenario, **options):
    cfg = ocp_config(scenario)
    cfg = dataclasses.replace(cfg, options=dataclasses.replace(cfg.options, **options))
    return build_landing_ocp(scenario, config=cfg)


@pytest.fixture(scope="module")
def trimmed(tiny):
    return _setup(tiny)


@pytest.fixture(scope="module")
def paper(tiny):
    return _setup(tiny, entry="paper")


def _off_trim(setup):
    tr = setup.flight.trim
    return (tr.alpha + np.radians(1.0), tr.mach + 0.005, tr.theta + np.radians(0.5), tr.delta_e)


def test_rk4_ruler_matches_cvodes(trimmed):
    """The fixed-step RK4 re-flight equals CVODES (1e-9) flying the same control history."""
    sol = trimmed.solve(trimmed.params(objective=Objective.j_only()))
    assert sol.success
    fine = FineGrid(trimmed.ocp).fly(sol.result)
    assert np.max(np.diff(fine.t)) <= 0.05 + 1e-12
    ref = Simulator(trimmed.ocp.dyn).run(
        sol.result.x_nodes[0, :7], fine.t, control_history(sol.result, per_interval=50)
    )
    assert np.max(np.abs(fine["h"] - ref["h"])) < 5e-3
    assert np.max(np.abs(fine["V"] - ref["V"])) < 1e-3
    assert np.max(np.abs(fine["acc"] - ref["acc"])) < 2e-3


def test_ruler_J_is_the_papers_J_on_the_fine_grid(trimmed, tiny):
    """J of the re-flown plan, written out from docs/reference/equations.md in the test (not with
    :mod:`ocp.model.objectives`), equals the measurement: the reference line through the
    trajectory's first point descending at the glide slope, the trim elevator as the
    elevator reference, the default weights 2 / 0.04 / 100 and the trapezoid rule on the
    0.05 s grid.  Simpson's rule on the same samples agrees to 1e-4 (measured 2.5e-6): the
    grid resolves the integrand.  acc_max is the largest acceleration magnitude of the
    central differences of the re-flown velocities (measured 2e-4 m/s^2 apart)."""
    from scipy.integrate import simpson

    sol = trimmed.solve(trimmed.params(objective=Objective.j_only()))
    m = FineGrid(trimmed.ocp).measure(sol)
    t = m.trajectory
    assert np.allclose(np.diff(t.t), 0.05) and t.t[-1] == pytest.approx(30.0)
    x, h, vx, vh = t["x"], t["h"], t["vx"], t["vh"]
    a0 = tiny.approach.glide_slope  # reference_angle = "glide_slope", 3 deg
    assert a0 == pytest.approx(np.radians(3.0))
    de0 = trimmed.flight.trim.delta_e
    dist = (h - h[0]) * np.cos(a0) + (x - x[0]) * np.sin(a0)
    L = 2.0 * dist**2 + 0.04 * np.degrees(t["delta_e"] - de0) ** 2
    phi = 100.0 * np.degrees(np.arctan2(vh[-1], vx[-1]) + a0) ** 2
    J_trap = float(np.sum(0.5 * (L[1:] + L[:-1]) * np.diff(t.t))) + phi
    assert m.J == pytest.approx(J_trap, rel=1e-10)
    assert m.J == pytest.approx(float(simpson(L, x=t.t)) + phi, rel=1e-4)
    assert 0.0 < phi < m.J  # both parts count
    ax, ah = np.gradient(vx, t.t), np.gradient(vh, t.t)
    acc_fd = np.hypot(ax, ah)[1:-1]
    assert m.acc_max == pytest.approx(float(np.max(acc_fd)), abs=2e-3)


def test_backoff_enforces_the_bound_between_collocation_points(trimmed):
    """On a coarse mesh (2.5 s intervals) the acc-only optimum exceeds its bound between
    the constraint points by far more than 2 %; the back-off rounds bring it within 2 %."""
    p = trimmed.params(objective=Objective.acc_only())
    rs = solve_on_ruler(trimmed.ocp, p, FineGrid(trimmed.ocp))
    assert rs.solution.success
    assert rs.first_excess > 0.02 and rs.rounds >= 1
    assert rs.measurement.bound_excess <= 0.02
    # and the eps bound: J subject to acc <= eps holds on the fine grid
    eps = 1.2 * rs.measurement.acc_max
    rs2 = solve_on_ruler(
        trimmed.ocp, trimmed.params(objective=Objective.bound(eps)), FineGrid(trimmed.ocp)
    )
    assert rs2.solution.success and rs2.measurement.acc_max <= eps * 1.02


def test_trimmed_entry_is_steady_and_passes_the_gate(trimmed):
    design = _off_trim(trimmed)
    sol = make_solution(
        trimmed.ocp, trimmed.ocp.solve(trimmed.params(design, objective=Objective.j_only()))
    )
    assert sol.success, sol.status
    res = sol.result
    _, out = trimmed.ocp.dyn.evaluate(res.x_nodes[0, :7], res.x_nodes[0, 7:9], 1.0)
    assert float(out["acc"]) < 1e-6  # no acceleration at t = 0
    assert abs(res.x_nodes[0, 5]) < 1e-9  # no pitch rate
    assert float(out["mach"]) == pytest.approx(design[1], abs=1e-8)
    gamma0 = float(out["gamma"])  # the approach's glide slope
    assert gamma0 == pytest.approx(-trimmed.flight.scenario.approach.glide_slope, abs=1e-7)
    k = trimmed.ocp.nlp.interior_node
    assert res.t_nodes[k] == pytest.approx(5.0)  # 6 s gate, nearest node of the 2.5 s mesh
    _, gate = trimmed.ocp.dyn.evaluate(res.x_nodes[k, :7], res.x_nodes[k, 7:9], 1.0)
    assert float(gate["alpha"]) == pytest.approx(design[0], abs=1e-6)
    assert res.x_nodes[k, 4] == pytest.approx(design[2], abs=1e-6)
    assert res.x_nodes[k, 7] == pytest.approx(design[3], abs=1e-6)


def test_paper_entry_fixes_the_initial_acceleration(paper):
    """The paper's literal reading: the untrimmed design is the initial state, and its
    acceleration at t = 0 is what it is, whatever the controls do."""
    design = _off_trim(paper)
    p = paper.params(design, objective=Objective.acc_only())
    sol = paper.solve(p)
    assert sol.success
    x0 = p[:7]
    _, out = paper.ocp.dyn.evaluate(x0, np.array([design[3], paper.flight.trim.throttle]), 1.0)
    assert float(out["acc"]) > 0.5
    assert sol.acc_max == pytest.approx(float(out["acc"]), rel=1e-6)
    assert sol.trajectory.t[np.argmax(sol.trajectory["acc"])] == 0.0


def test_free_design_stays_in_its_box_and_beats_the_fixed_start(tiny, trimmed):
    box_lo = (0.03, 0.19, -0.02, -0.2)
    box_hi = (0.12, 0.23, 0.07, -0.06)
    free = _setup(tiny, free_design=True, design_lower=box_lo, design_upper=box_hi)
    start = tuple(0.5 * (np.array(box_lo) + np.array(box_hi)))
    fixed = trimmed.solve(trimmed.params(start, objective=Objective.j_only()))
    sol = free.solve(free.params(start, objective=Objective.j_only()))
    assert sol.success and fixed.success
    d = sol.result.v[-4:]
    assert np.all(d >= np.array(box_lo) - 1e-9) and np.all(d <= np.array(box_hi) + 1e-9)
    assert sol.J <= fixed.J + 1e-9


def test_entry_key_is_checked(tiny):
    doc = dict(tiny.raw)
    doc["ocp"] = {**doc.get("ocp", {}), "entry": "sideways"}
    with pytest.raises(ConfigError, match="ocp.entry"):
        ocp_config(scenario_from_dict(doc))
    doc["ocp"] = {**doc.get("ocp", {}), "entry": "paper", "entry_s": "3 s"}
    cfg = ocp_config(scenario_from_dict(doc))
    assert cfg.options.entry == "paper" and cfg.options.entry_s == 3.0


def test_a_warm_start_over_its_cap_is_redone_from_the_guess(trimmed):
    """A neighbour's start that has not converged within ``warm_max_iter`` is abandoned for
    the solve from the default guess (primal-only starts included: another weight); its
    iterations count, and the result is the guess's."""
    ocp, ruler = trimmed.ocp, FineGrid(trimmed.ocp)
    neighbour = ocp.solve(trimmed.params(objective=Objective.j_only()))
    assert neighbour.success
    p = trimmed.params(objective=Objective.weighted(0.5))  # another weight: a primal-only start
    cold = solve_on_ruler(ocp, p, ruler)
    capped = solve_on_ruler(ocp, p, ruler, warm=neighbour, warm_max_iter=1)
    assert capped.warm_retried and capped.solution.success
    assert capped.iterations == cold.iterations + 1
    assert capped.measurement.J == pytest.approx(cold.measurement.J, rel=1e-9)
    kept = solve_on_ruler(ocp, p, ruler, warm=neighbour, warm_max_iter=None)
    assert not kept.warm_retried and kept.solution.success
    assert capped.warm_abandoned == "iteration limit" and kept.warm_abandoned is None


def test_the_warm_policy_abandons_a_start_over_its_limit_for_the_cold_result(trimmed):
    """``solve_warm_or_cold``: a warm start over a one-iteration limit is abandoned, the
    result is the solve from the default guess (same iterations, same optimum) and the
    abandoned attempt's cost and reason are reported; within the limit the warm result is
    kept; without a start, the cold solve."""
    ocp = trimmed.ocp
    neighbour = ocp.solve(trimmed.params(objective=Objective.j_only()))
    p = trimmed.params(objective=Objective.j_only(), wind_scale=0.9)
    cold = ocp.solve(p)
    assert neighbour.success and cold.success
    capped = solve_warm_or_cold(ocp, p, neighbour, max_iter=1)
    assert capped.retried and not capped.warm and capped.abandoned == "iteration limit"
    assert capped.lost_iterations == 1 and capped.lost_s > 0.0
    assert capped.result.success and capped.result.iterations == cold.iterations
    np.testing.assert_allclose(capped.result.z, cold.z, rtol=0.0, atol=1e-9)
    kept = solve_warm_or_cold(ocp, p, neighbour)
    assert kept.warm and not kept.retried and kept.lost_iterations == 0
    assert kept.result.success and kept.result.iterations <= WARM_MAX_ITER
    none = solve_warm_or_cold(ocp, p, None)
    assert not none.warm and not none.retried and none.result.iterations == cold.iterations
