"""J's elevator reference, ``[objective] elevator_reference``: "trim" (the trimmed
approach's elevator, the common ruler, default) or "held" (the flight's own delta_e(0),
the paper's J).  The elevator term by hand, the config line of a bad value, fixed-control
flights (J_held <= J_trim, equal only at the trim elevator), the OCP with "held" and the
default numbers unchanged."""

from __future__ import annotations

import copy
import dataclasses
import tomllib

import numpy as np
import pytest

from moo.evaluations.problems import EvalTask, ProblemSpec
from moo.evaluations.simulated import FixedControlEvaluator
from moo.studies.runs import make_settings
from ocp.config import ConfigError
from ocp.landing.problem import HELD_REFERENCE
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.ruler import FineGrid
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.objectives import ObjectiveSpec, elevator_term, objectives, running_cost
from ocp.model.trajectory import Trajectory
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY

#: J and acc_max of TINY's trimmed approach (J only), before elevator_reference existed.
TINY_J, TINY_ACC = 6.111348696599822, 2.5443347463779533
_DEG = 180.0 / np.pi


def _doc(**objective: object) -> dict:
    doc = tomllib.loads(TINY)
    doc["objective"] = {**doc.get("objective", {}), **objective}
    return doc


def _straight(delta_e: np.ndarray) -> Trajectory:
    """Level flight at 70 m/s along x for 0, 1, 3 s with the given elevators (rad)."""
    t = np.array([0.0, 1.0, 3.0])
    states = np.zeros((3, 7))
    states[:, 0] = 70.0 * t
    states[:, 1] = 300.0
    states[:, 2] = 70.0
    controls = np.column_stack([delta_e, np.full(3, 0.4)])
    outputs = np.zeros((3, len(OUTPUT_NAMES)))
    return Trajectory(t=t, states=states, controls=controls, outputs=outputs, label="hand")


def test_elevator_term_by_hand() -> None:
    """w_elevator (delta_e - ref)^2 in deg^2, trapezoid in time: with no distance term and
    no terminal penalty J is the elevator term alone."""
    de = np.radians([-5.0, -4.0, -6.0])
    traj = _straight(de)
    only = ObjectiveSpec(reference_angle=0.0, w_distance=0.0, w_terminal=0.0)
    # "trim" against -5.5 deg: offsets 0.5, 1.5, -0.5 deg -> 0.04 * (0.25, 2.25, 0.25)
    # trapezoid: 1 s * (0.01 + 0.09) / 2 + 2 s * (0.09 + 0.01) / 2 = 0.05 + 0.1
    trim = objectives(traj, only, delta_e0=np.radians(-5.5))
    assert trim.J == pytest.approx(0.15, rel=1e-12)
    # "held": against delta_e(0) = -5 deg: offsets 0, 1, -1 deg -> 0.04 * (0, 1, 1)
    # trapezoid: 1 * (0 + 0.04) / 2 + 2 * (0.04 + 0.04) / 2 = 0.02 + 0.08
    held = objectives(traj, dataclasses.replace(only, elevator_reference="held"), np.radians(-5.5))
    assert held.J == pytest.approx(0.10, rel=1e-12)
    assert elevator_term(np.radians(-4.0), np.radians(-5.0), only) == pytest.approx(0.04)
    # the running cost is the distance term plus the elevator term
    spec = ObjectiveSpec(reference_angle=0.05)
    L = running_cost(100.0, 290.0, de[1], 0.0, 300.0, 0.05, de[0], spec)
    d = -10.0 * np.cos(0.05) + 100.0 * np.sin(0.05)
    assert L == pytest.approx(2.0 * d**2 + 0.04 * 1.0, rel=1e-12)


def test_a_held_elevator_has_no_elevator_term() -> None:
    de = np.full(3, np.radians(-5.0))
    spec = ObjectiveSpec(reference_angle=0.0, w_distance=0.0, w_terminal=0.0)
    held = dataclasses.replace(spec, elevator_reference="held")
    assert objectives(_straight(de), held, delta_e0=np.radians(-3.0)).J == 0.0
    assert objectives(_straight(de), spec, delta_e0=np.radians(-3.0)).J == pytest.approx(
        0.04 * 4.0 * 3.0, rel=1e-12
    )


def test_bad_elevator_reference_is_one_config_line() -> None:
    with pytest.raises(ConfigError) as err:
        scenario_from_dict(_doc(elevator_reference="hold"))
    msg = str(err.value)
    assert len(msg.splitlines()) == 1
    assert "objective.elevator_reference" in msg and "'hold'" in msg
    assert "'trim'" in msg and "'held'" in msg
    assert scenario_from_dict(_doc()).objective.elevator_reference == "trim"
    assert scenario_from_dict(_doc(elevator_reference="held")).objective.held


@pytest.fixture(scope="module")
def fixed():
    """Fixed-control flights of TINY on the GA's step and on the ruler, "trim" and "held"."""
    out = {}
    for ref in ("trim", "held"):
        doc = _doc(elevator_reference=ref)
        sc = scenario_from_dict(doc)
        box = make_settings(sc, "ga-baseline").box
        ev = FixedControlEvaluator(ProblemSpec("fixed-control", doc, "", box))
        out[ref] = ev
    tr = out["trim"].problem.flight.trim
    lo, hi = box.lower_array, box.upper_array
    rng = np.random.default_rng(1)
    X = lo + rng.random((5, 4)) * (hi - lo)
    X[:, 3] = np.clip(tr.delta_e + np.radians([-2.0, -1.0, 0.0, 1.0, 2.0]), lo[3], hi[3])
    X[2] = (tr.alpha, tr.mach, tr.theta, tr.delta_e)
    return out, X, tr


def _scores(ev, X, ruler):
    prob = ev.landing(ruler)
    x0, U, _, de_ref, a0 = ev.flights(prob, X)
    fl = prob.sim.fly(x0, U, ev.spec.wind_scale)
    return prob, fl, prob.scores(fl, de_ref, a0)


@pytest.mark.parametrize("ruler", [False, True])
def test_fixed_control_J_held_below_J_trim(fixed, ruler) -> None:
    evs, X, tr = fixed
    prob, fl, trim = _scores(evs["trim"], X, ruler)
    _, _, held = _scores(evs["held"], X, ruler)
    ok = ~trim.crashed
    assert ok.sum() >= 3
    # the paper's J is the same whichever reference the scenario uses
    np.testing.assert_array_equal(trim.J_held, held.J_held)
    np.testing.assert_array_equal(held.J, held.J_held)
    np.testing.assert_array_equal(trim.acc_max, held.acc_max)
    assert np.all(trim.J_held[ok] <= trim.J[ok])
    # the difference is the elevator term of the held offset, over the whole horizon
    T = fl.t[-1] - fl.t[0]
    gap = 0.04 * ((X[:, 3] - tr.delta_e) * _DEG) ** 2 * T
    np.testing.assert_allclose((trim.J - trim.J_held)[ok], gap[ok], rtol=1e-9, atol=1e-9)
    at_trim = np.isclose(X[:, 3], tr.delta_e, rtol=0.0, atol=1e-15)
    assert at_trim[2] and ok[2]
    assert np.all((trim.J_held < trim.J)[ok & ~at_trim])
    assert trim.J_held[2] == pytest.approx(trim.J[2], rel=1e-12)
    # "held" scores a fixed control as J without the elevator term
    no_elevator = copy.copy(prob)
    no_elevator.spec = dataclasses.replace(prob.spec, w_elevator=0.0)
    x0, U, _, de_ref, a0 = evs["trim"].flights(prob, X)
    np.testing.assert_allclose(
        no_elevator.scores(fl, de_ref, a0).J[ok], held.J[ok], rtol=1e-12, atol=1e-9
    )


def test_fixed_control_results_carry_J_held(fixed) -> None:
    evs, X, _ = fixed
    tasks = [EvalTask(f"k{i}", 0, i, x) for i, x in enumerate(X)]
    for ruler in (False, True):
        trim = evs["trim"].evaluate_batch(tasks, ruler=ruler)
        held = evs["held"].evaluate_batch(tasks, ruler=ruler)
        for a, b in zip(trim, held, strict=True):
            if a.status == "simulated" or a.status.startswith("path"):
                assert "J_held" in a.extra or not a.success
            if a.success:
                assert a.extra["J_held"] <= a.J and b.J == pytest.approx(a.extra["J_held"])


def test_default_numbers_unchanged() -> None:
    """ "trim" (default) gives TINY's trimmed approach the J and acc_max it always had."""
    sol = build_landing_ocp(scenario_from_dict(_doc())).solve()
    assert sol.J == pytest.approx(TINY_J, rel=1e-9)
    assert sol.acc_max == pytest.approx(TINY_ACC, rel=1e-9)


def test_ocp_held_references_the_initial_elevator() -> None:
    """With "held" and the trimmed entry the OCP references its own initial elevator (a
    static variable equal to it), and the ruler measures J against the same elevator."""
    setup = build_landing_ocp(scenario_from_dict(_doc(elevator_reference="held")))
    ocp = setup.ocp
    assert ocp.held_reference_variable
    tr = setup.flight.trim
    off = (tr.alpha + np.radians(1.0), tr.mach + 0.005, tr.theta, tr.delta_e + np.radians(1.0))
    sol = setup.solve(setup.params(off))
    assert sol.status == "Solve_Succeeded"
    res = sol.result
    de_held = float(res.v[ocp.problem.static_names.index(HELD_REFERENCE)])
    assert de_held == pytest.approx(float(res.x_nodes[0, 7]), abs=1e-8)
    # the steady entry at another Mach than the trim's: its elevator is not the trim's
    assert abs(de_held - tr.delta_e) > np.radians(0.5)
    m = FineGrid(ocp).measure(sol)
    # the same plan against the trim elevator costs the offset of its initial elevator
    spec = dataclasses.replace(ocp.objective, elevator_reference="trim")
    traj = m.trajectory
    p = ocp.unpack(res.params)
    assert p.delta_e0 == tr.delta_e
    ob_trim = objectives(traj, spec, delta_e0=tr.delta_e)
    ob_held = objectives(traj, ocp.objective, delta_e0=tr.delta_e)
    assert ob_held.J == pytest.approx(m.J, rel=1e-9)
    assert ob_trim.J != ob_held.J
