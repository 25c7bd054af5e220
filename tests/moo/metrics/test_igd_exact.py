"""The IGD of a comparison: each method's non-dominated set against the exact front,
scaled from the ideal to a nadir whose J comes from its own solve (the acc end's J is
arbitrary: J has no weight there)."""

from __future__ import annotations

import numpy as np
import pytest

from moo.evaluations.run_store import EvalRecord
from moo.methods.exact_front import NADIR_KEY, exact_reference
from moo.metrics.fronts import igd_scaled


def _rec(key: str, J: float, acc: float, ok: bool = True) -> EvalRecord:
    return EvalRecord(key, 0, 0, np.zeros(5), J, acc, "ok", ok)


EXACT = [
    _rec("end-J-00", 1.0, 3.0),
    _rec("eps-0000", 2.0, 2.0),
    _rec("eps-0001", 3.0, 1.5),
    _rec("end-acc-00", 100.0, 1.0),  # J arbitrary at the acc end
    _rec(NADIR_KEY, 5.0, 1.02),
    _rec("eps-0002", 50.0, 1.1, ok=False),
]


def _igd(F: np.ndarray, R: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    f, r = (F - lo) / (hi - lo), (R - lo) / (hi - lo)
    return float(np.mean([np.min(np.hypot(*(f - x).T)) for x in r]))


def test_reference_uses_the_solved_nadir_not_the_acc_end():
    ref = exact_reference(EXACT)
    assert ref is not None and ref.nadir_solved
    assert ref.ideal == (1.0, 1.0) and ref.nadir == (5.0, 3.0)
    R = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.5], [5.0, 1.02]])
    np.testing.assert_allclose(ref.front[np.argsort(ref.front[:, 0])], R)
    assert igd_scaled(R, ref.front, ref.scale) == pytest.approx(0.0, abs=1e-12)
    one = np.array([[1.0, 3.0]])
    # written out: scaled reference (0, 1), (0.25, 0.5), (0.5, 0.25), (1, 0.01) to (0, 1)
    want = np.mean([0.0, np.hypot(0.25, 0.5), np.hypot(0.5, 0.75), np.hypot(1.0, 0.99)])
    assert igd_scaled(one, ref.front, ref.scale) == pytest.approx(want, rel=1e-12)
    assert _igd(one, R, np.array([1.0, 1.0]), np.array([5.0, 3.0])) == pytest.approx(want)
    # a dominated point does not count: the non-dominated set is measured
    more = np.array([[1.0, 3.0], [3.0, 1.5]])  # a second front point: nearer on average
    assert igd_scaled(more, ref.front, ref.scale) < want
    dominated = np.array([[1.0, 3.0], [1.5, 3.5], [np.nan, 1.0]])
    assert igd_scaled(dominated, ref.front, ref.scale) == pytest.approx(want, rel=1e-12)
    assert igd_scaled(np.zeros((0, 2)), ref.front, ref.scale) == float("inf")


def test_without_a_nadir_solve_the_acc_end_sets_the_extent():
    ref = exact_reference([r for r in EXACT if r.key != NADIR_KEY])
    assert ref is not None and not ref.nadir_solved and ref.nadir == (100.0, 3.0)
    assert exact_reference([_rec("end-J-00", 1.0, 1.0, ok=False)]) is None
    # one point (still air: the ends coincide) has no extent: no IGD reference
    assert exact_reference([_rec("end-J-00", 1.0, 1.0), _rec(NADIR_KEY, 1.0, 1.0)]) is None


def test_failure_reasons_name_the_rule_that_failed():
    from moo.studies.compare import failure_reason

    def rec(ok: bool, status: str, extra: dict) -> EvalRecord:
        return EvalRecord("k", 0, 0, np.zeros(5), 1.0, 1.0, status, ok, extra=extra)

    assert failure_reason(rec(True, "ok", {})) is None
    path = {"ruler_feasible": False, "ruler_violations": {"alpha": 3.0, "airspeed": 0.5}}
    assert failure_reason(rec(False, "Solve_Succeeded", path)) == "ruler: alpha"
    ga = "infeasible on the ruler (path: airspeed)"
    assert failure_reason(rec(False, ga, {})) == "ruler: airspeed"
    assert failure_reason(rec(False, "crashed: ground contact", {"crashed": True})) == "crashed"
    assert failure_reason(rec(False, "infeasible: alpha", {})) == "GA step: alpha"
    assert failure_reason(rec(False, "Infeasible_Problem_Detected", {})) == (
        "solver: Infeasible_Problem_Detected"
    )
