"""Constraint rows lifted per solve: the landing OCP's acceleration rows that cannot bind
(the epigraph when w = 1, the epsilon rows when eps is off) are unbounded for that solve,
its optimum unchanged, its violations measured against the solve's own bounds; and the
solver's BLAS runs on one thread."""

from __future__ import annotations

import os

import numpy as np
import pytest

from ocp.landing.objective import Objective
from ocp.landing.ruler import FineGrid
from ocp.landing.solution import make_solution
from ocp.solver.nlp import CollocationNLP, SolverOptions
from ocp.solver.threads import limit_solver_blas_threads
from tests.conftest import small_landing_ocp

SX = SolverOptions(symbolic="SX")


@pytest.fixture(scope="module")
def small():
    _, _, trim, ocp = small_landing_ocp()

    def params(**kw):
        return ocp.params(trim.state, trim.delta_e, trim.throttle, wind_scale=1.0, **kw)

    return ocp, params


def _unbounded(lbg, ubg, rows):
    return bool(np.all(np.isneginf(lbg[rows])) and np.all(np.isposinf(ubg[rows])))


def test_rows_lifted_by_weight_and_epsilon(small):
    ocp, params = small
    nlp = ocp.nlp
    epi = nlp.rows("path", "acc <= a_max")
    eps_rows = np.concatenate(
        [nlp.rows("path", "acc <= eps"), nlp.rows("boundary", "a_max <= eps")]
    )
    assert epi.size == eps_rows.size - 1 > 0
    lbg, ubg = nlp.g_bounds(params(objective=Objective.j_only()))
    assert _unbounded(lbg, ubg, epi) and _unbounded(lbg, ubg, eps_rows)
    lbg, ubg = nlp.g_bounds(params(objective=Objective.weighted(0.5)))
    assert np.all(ubg[epi] == 0.0) and _unbounded(lbg, ubg, eps_rows)
    lbg, ubg = nlp.g_bounds(params(objective=Objective.bound(3.0)))
    assert _unbounded(lbg, ubg, epi) and np.all(ubg[eps_rows] == 0.0)
    # every other row keeps its built bounds
    others = np.setdiff1d(np.arange(nlp.n_g), np.concatenate([epi, eps_rows]))
    lbg, ubg = nlp.g_bounds(params(objective=Objective.j_only()))
    assert np.array_equal(lbg[others], nlp._lbg[others])
    assert np.array_equal(ubg[others], nlp._ubg[others])


def test_j_only_optimum_unchanged_by_lifting(small):
    ocp, params = small
    p = params(objective=Objective.j_only())
    guess = ocp.default_guess(p)
    full = CollocationNLP(ocp.problem, ocp.transcription, ocp.solver)  # nothing lifted
    kept = full.solve(p, guess)
    lifted = ocp.nlp.solve(p, guess)
    assert kept.success and lifted.success, (kept.status, lifted.status)

    # the same optimum (the objectives differ by the 1e-6 a_max tie-breaker only)
    def without_tie_breaker(r):
        return r.objective - 1e-6 * r.v[0]

    assert without_tie_breaker(lifted) == pytest.approx(without_tie_breaker(kept), rel=1e-4)
    assert np.allclose(lifted.x_nodes[:, 1], kept.x_nodes[:, 1], atol=0.5)  # height, m
    sol_lifted = make_solution(ocp, lifted)
    # the epigraph variable rests at its lower bound, far below the acceleration flown, and
    # that is no violation of the solve's (lifted) bounds
    assert 0.0 <= sol_lifted.a_max < 0.05  # the barrier keeps it just off the bound
    assert sol_lifted.acc_max > 1.0
    assert lifted.max_violation < 1e-6
    # with the rows enforced, the same point would violate the epigraph
    g = np.asarray(full._g_fn(lifted.z, p)).ravel()
    assert np.max(g[ocp.nlp.rows("path", "acc <= a_max")]) > 1.0


def test_weighted_solve_still_binds_the_epigraph(small):
    ocp, params = small
    sol = make_solution(ocp, ocp.solve(params(objective=Objective.acc_only())))
    assert sol.success, sol.status
    assert sol.a_max == pytest.approx(sol.acc_max, rel=1e-3)


def test_ruler_has_no_bound_to_exceed_in_a_j_only_solve(small):
    ocp, params = small
    sol = make_solution(ocp, ocp.solve(params(objective=Objective.j_only())))
    m = FineGrid(ocp).measure(sol)
    assert m.bound_excess == -1.0
    m_eps = FineGrid(ocp).measure(
        make_solution(ocp, ocp.solve(params(objective=Objective.bound(3.0))))
    )
    assert m_eps.bound_excess == pytest.approx(m_eps.acc_max / 3.0 - 1.0)


@pytest.mark.skipif("OPENBLAS_NUM_THREADS" in os.environ, reason="the environment decides")
def test_solver_blas_on_one_thread(small):
    # the module's NLP has created IPOPT solvers, so CasADi's OpenBLAS is loaded
    assert limit_solver_blas_threads() == 1


def test_a_j_only_start_meets_the_epigraph_of_a_weighted_solve(small):
    ocp, params = small
    j_only = ocp.solve(params(objective=Objective.j_only()))
    assert j_only.success and j_only.v[0] < 0.05
    assert (
        ocp.epigraph_start(j_only, params(objective=Objective.j_only())) is j_only
    )  # nothing to meet
    p = params(objective=Objective.weighted(0.5))
    start = ocp.epigraph_start(j_only, p)
    acc_max = make_solution(ocp, j_only).acc_max
    assert start.v[0] == pytest.approx(acc_max, rel=1e-6)
    g = np.asarray(ocp.nlp._g_fn(start.z, p)).ravel()
    assert np.max(g[ocp.nlp.rows("path", "acc <= a_max")]) <= 1e-9  # met at the start
    assert np.array_equal(np.delete(start.z, -1), np.delete(j_only.z, -1))  # only a_max moved
    assert ocp.solve(p, warm=j_only).success
