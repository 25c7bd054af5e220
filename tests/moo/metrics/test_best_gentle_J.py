"""The best J of a gentle landing (acc_max <= 1 m/s^2) in a comparison: per seed the
smallest feasible J under the bound, and over the seeds a median in which a seed without
one counts as worst."""

from __future__ import annotations

import numpy as np

from moo.evaluations.run_store import EvalRecord
from moo.studies.compare import ACC_LIMIT_BEST_J, _J_best_within, _median_worst_none


def _rec(J: float, acc: float, ok: bool = True) -> EvalRecord:
    return EvalRecord(f"k{J}-{acc}", 0, 0, np.zeros(2), J, acc, "ok", ok)


def test_only_feasible_flights_under_the_bound_count():
    recs = [_rec(5.0, 0.9), _rec(1.0, 1.5), _rec(0.5, 0.2, ok=False), _rec(7.0, 1.0)]
    assert ACC_LIMIT_BEST_J == 1.0
    assert _J_best_within(recs, 1.0) == 5.0  # 1.0 is too harsh, 0.5 infeasible
    assert _J_best_within(recs, 2.0) == 1.0
    assert _J_best_within(recs, 0.5) is None
    assert _J_best_within([], 1.0) is None


def test_a_seed_without_a_gentle_landing_counts_as_worst():
    assert _median_worst_none([3.0, None, 1.0]) == 3.0
    assert _median_worst_none([None, None, 1.0]) is None
    assert _median_worst_none([2.0, 4.0]) == 3.0
    assert _median_worst_none([]) is None
