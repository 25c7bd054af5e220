"""The per-solve profile on NLPResult: the solver's own timers, consistent with its total
and its iteration count, and no change to the solution."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.examples.abort_landing import build_nlp, initial_guess
from ocp.solver.nlp import SolveProfile, SolveTimes

ITEMS = ("objective", "constraints", "gradient", "jacobian", "hessian", "rest")


@pytest.fixture(scope="module")
def solved():
    nlp = build_nlp(20, "radau")
    return nlp, nlp.solve(np.array([1.0]), initial_guess())


def test_profile_items_are_nonnegative_and_add_up_to_the_total(solved):
    _, res = solved
    prof = res.profile
    assert res.success and isinstance(prof, SolveProfile)
    for times in (prof.wall, prof.proc):
        items = times.items()
        assert tuple(items) == ITEMS
        assert all(v >= 0.0 for v in items.values())
        assert times.evaluations <= times.total
        assert sum(items.values()) == pytest.approx(times.total, rel=1e-12)
    assert prof.wall.total > 0.0 and prof.wall.hessian > 0.0
    assert res.solve_s == prof.wall.total


def test_profile_counts_the_solve_iterations(solved):
    nlp, res = solved
    prof = res.profile
    assert prof.iterations == res.iterations > 0
    assert prof.calls["hessian"] == res.iterations  # one Lagrangian Hessian an iteration
    assert prof.calls["jacobian"] >= res.iterations
    per = prof.per_iteration()
    assert per["hessian"] == pytest.approx(prof.wall.hessian / res.iterations)
    assert sum(per.values()) == pytest.approx(prof.wall.total / res.iterations)
    # a warm re-solve has its own profile, not the cold one's
    warm = nlp.solve(np.array([1.0]), res)
    assert warm.profile.iterations == warm.iterations < res.iterations


def test_profile_from_stats_without_the_total_timer_is_none():
    assert SolveProfile.from_stats({"iter_count": 3, "t_wall_nlp_f": 0.1}) is None
    t = SolveTimes(0.5, 0.5, 0.5, 0.5, 0.5, 2.0)
    assert t.rest == 0.0  # timer rounding never gives a negative remainder


def test_unsolved_results_carry_no_profile(solved):
    nlp, res = solved
    again = nlp.result_of(res.z, res.params, res.lam_x, res.lam_g, res.status)
    assert again.profile is None


def test_the_timers_do_not_change_the_solution(solved):
    nlp, res = solved
    opts = nlp._ipopt_options(False)
    opts.pop("record_time")
    plain = ca.nlpsol("plain", "ipopt", nlp._nlp, opts)
    lbg, ubg = nlp.g_bounds(res.params)
    x0 = nlp.pack_guess(initial_guess())
    sol = plain(x0=x0, p=res.params, lbx=nlp._lbz, ubx=nlp._ubz, lbg=lbg, ubg=ubg)
    assert "t_wall_total" not in plain.stats()
    np.testing.assert_array_equal(np.asarray(sol["x"]).ravel(), res.z)
