"""FATROP on the stage layout: the same optimum as IPOPT on the small landing OCP, every
transcription; the stage vectors map to and from the NLP's exactly; the assembled stage
derivatives equal CasADi's; FATROP's statistics read as IPOPT's; its options survive a
change of lifted rows; problems the layout cannot hold are refused with one line."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOCP, LandingOptions
from ocp.solver.collocation import HermiteSimpson, Radau, Trapezoidal
from ocp.solver.nlp import CollocationNLP, Guess, SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem
from ocp.solver.stage_layout import StageError, StageLayout
from ocp.solver.stage_nlp import FATROP_STATUS, fatrop_status
from tests.conftest import small_landing_ocp

#: No compiler needed, quick to build; the assembled derivatives (MX) on.
QUICK = SolverOptions(symbolic="MX", jit=False)


@pytest.fixture(scope="module")
def small():
    sc, dyn, trim, _ = small_landing_ocp()

    def build(nlp: str, tr=None, max_iter: int = QUICK.max_iter, **options) -> LandingOCP:
        """The small OCP (``options``: LandingOptions fields) solved by ``nlp``."""
        opts = LandingOptions(duration=40.0, **options)
        solver = replace(QUICK, nlp=nlp, max_iter=max_iter)
        return LandingOCP(dyn, sc.objective, opts, tr or HermiteSimpson(12), solver)

    def params(ocp: LandingOCP, objective=None):
        return ocp.params(trim.state, trim.delta_e, trim.throttle, objective=objective)

    return build, params


def _same_optimum(a, b, rel=2e-4):
    assert a.success and b.success, (a.status, b.status)
    assert b.objective == pytest.approx(a.objective, rel=rel)
    assert np.allclose(a.x_nodes[:, 1], b.x_nodes[:, 1], atol=0.5)  # height, m
    assert b.max_violation < 1e-6


@pytest.mark.parametrize(
    ("tr", "options"),
    [
        (HermiteSimpson(12), {}),
        (Radau(6), {}),
        (Trapezoidal(12), {"horizon": "distance", "distance": 3000.0}),  # free final time
    ],
    ids=["hermite-simpson", "radau", "trapezoidal-free-tf"],
)
def test_fatrop_finds_the_ipopt_optimum(small, tr, options):
    build, params = small
    ip, fat = build("ipopt", tr, **options), build("fatrop", tr, **options)
    p = params(ip, Objective.weighted(0.5))
    a, b = ip.solve(p), fat.solve(p)
    _same_optimum(a, b)
    assert b.status == "Solve_Succeeded" and b.profile is not None and b.iterations > 0
    # the result is in the NLP's own layout: it starts IPOPT, which stays there
    again = ip.solve(p, warm=b)
    assert again.success and again.objective == pytest.approx(a.objective, rel=2e-4)
    st = fat.nlp.stage
    assert st.n_w > ip.nlp.n_z and st.n_gs > ip.nlp.n_g


def test_stage_vectors_map_exactly(small):
    build, params = small
    fat = build("fatrop", Radau(4))
    st, nlp = fat.nlp.stage, fat.nlp
    lay = st.layout
    rng = np.random.default_rng(1)
    z = rng.normal(size=nlp.n_z)
    w = lay.from_z(z)
    assert np.array_equal(lay.to_z(w), z)
    assert np.array_equal(w[lay.gap_next], w[lay.gap_copy])  # the gaps close on copies
    # every NLP row appears once, in the stage order; the gap rows are the rest
    rows = lay.g_from[lay.g_from >= 0]
    assert np.array_equal(np.sort(rows), np.arange(nlp.n_g))
    assert lay.g_from.size == st.n_gs
    lam = rng.normal(size=st.n_gs)
    back = lay.lam_g_to_nlp(lam)
    assert np.array_equal(back[lay.g_from[lay.g_from >= 0]], lam[lay.g_from >= 0])
    lam_w = rng.normal(size=st.n_w)
    assert lay.lam_x_to_z(lam_w).sum() == pytest.approx(lam_w.sum())
    # the stage constraints are the NLP's rows at a consistent point
    p = params(fat, Objective.weighted(0.5))
    g_nlp = np.asarray(nlp._g_fn(z, p)).ravel()
    g_st = np.asarray(ca.Function("gs", [st._nlp["x"], st._nlp["p"]], [st._nlp["g"]])(w, p))
    g_st = g_st.ravel()
    keep = lay.g_from >= 0
    assert np.allclose(g_st[keep], g_nlp[lay.g_from[keep]], rtol=1e-12, atol=1e-12)
    assert np.all(g_st[~keep] == 0.0)


def test_assembled_stage_derivatives_equal_casadis(small):
    build, params = small
    fat = build("fatrop", HermiteSimpson(6), horizon="distance", distance=3000.0)
    st = fat.nlp.stage
    S = st._structured
    assert S is not None and S.solver == "fatrop"
    x, p, f, g = (st._nlp[k] for k in ("x", "p", "f", "g"))
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", g.size1())
    lag = lam_f * f + ca.dot(lam_g, g)
    H, grad = ca.hessian(lag, x)
    ad_jac = ca.Function("j", [x, p], [ca.jacobian(g, x)])
    ad_hess = ca.Function("h", [x, p, lam_f, lam_g], [grad, H])
    rng = np.random.default_rng(2)
    pv = params(fat, Objective.weighted(0.5))
    w = st.layout.from_z(fat.nlp.pack_guess(fat.default_guess(pv)))
    w = w * (1 + 0.01 * rng.normal(size=w.size))
    lg = rng.normal(size=g.size1())
    J_ad, J_s = ad_jac(w, pv), S.jac_g(w, pv)[1]
    assert np.allclose(np.asarray(J_s), np.asarray(J_ad), rtol=1e-9, atol=1e-9)
    g_ad, H_ad = ad_hess(w, pv, 0.7, lg)
    g_s, H_s = S.hess_lag(w, pv, 0.7, lg)
    assert np.allclose(np.asarray(g_s), np.asarray(g_ad), rtol=1e-9, atol=1e-9)
    assert np.allclose(np.asarray(H_s), np.asarray(H_ad), rtol=1e-9, atol=1e-9)


def test_options_survive_a_change_of_lifted_rows(small):
    """J only lifts the epigraph rows, weighted does not: a FATROP instance per row
    pattern keeps the options (tolerance, limits) for both."""
    build, params = small
    once, twice = build("fatrop"), build("fatrop")
    pw = params(once, Objective.weighted(0.5))
    fresh = once.solve(pw)
    twice.solve(params(twice))  # J only first
    after = twice.solve(pw)
    assert after.iterations == fresh.iterations
    assert after.objective == pytest.approx(fresh.objective, rel=1e-12)


def test_iteration_limit_reads_as_ipopt_status(small):
    build, params = small
    ocp = build("fatrop", max_iter=3)
    res = ocp.solve(params(ocp))
    assert res.status == "Maximum_Iterations_Exceeded" and not res.success
    assert res.iterations >= 3
    assert fatrop_status({"fatrop": {"return_flag": 0}}) == "Solve_Succeeded"
    assert fatrop_status({"fatrop": {"return_flag": 99}}) == "Fatrop_Return_Flag_99"
    assert set(FATROP_STATUS.values()) >= {"Solve_Succeeded", "Infeasible_Problem_Detected"}


def _tiny(boundary) -> OptimalControlProblem:
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    x0, xf, u0, uf, v = (ca.SX.sym(n) for n in ("x0", "xf", "u0", "uf", "v0"))
    b = ca.Function("b", [x0, xf, u0, uf, ca.SX.sym("v", 0), p], [boundary(x0, xf)])
    return OptimalControlProblem(
        dynamics=ca.Function("f", [x, u, p], [u]),
        x_bounds=Bounds.of(-10, 10, 1, "x"),
        u_bounds=Bounds.of(-1, 1, 1, "u"),
        x_scale=np.ones(1),
        u_scale=np.ones(1),
        tf=1.0,
        lagrange=ca.Function("L", [x, u, ca.SX.sym("v", 0), p], [u**2]),
        boundary=b,
        boundary_bounds=Bounds.of(0.0, 0.0, boundary(x0, xf).size1(), "b"),
        boundary_names=("periodic",) if boundary(x0, xf).size1() == 1 else None,
    )


def test_rows_coupling_both_ends_are_refused():
    periodic = _tiny(lambda x0, xf: xf - x0)
    with pytest.raises(StageError, match=r"^boundary row 'periodic' couples the initial"):
        CollocationNLP(periodic, Trapezoidal(4), SolverOptions(symbolic="SX", nlp="fatrop"))
    # the same problem with the ends apart is solved, to IPOPT's optimum
    ends = _tiny(lambda x0, xf: ca.vertcat(x0 - 1.0, xf))
    g = Guess(np.array([0.0]), np.zeros((1, 1)), np.zeros((1, 1)))
    ip = CollocationNLP(ends, Trapezoidal(4), SolverOptions(symbolic="SX")).solve(np.zeros(0), g)
    fat = CollocationNLP(ends, Trapezoidal(4), SolverOptions(symbolic="SX", nlp="fatrop"))
    res = fat.solve(np.zeros(0), g)
    assert res.success and res.objective == pytest.approx(ip.objective, rel=1e-6)
    assert res.objective == pytest.approx(1.0, rel=1e-6)  # u = -1 for 1 s


def test_an_unknown_solver_is_refused():
    with pytest.raises(ValueError, match=r"^SolverOptions.nlp = 'snopt': allowed ipopt, fatrop$"):
        SolverOptions(nlp="snopt")


def test_layout_shapes():
    stages = np.array([0, 0, 1, 1, 2])
    lay = StageLayout.build((2, 2, 1, 1, 1), stages)
    ns, nq = 2 + 1 + 1, 1 + 2 + 2
    assert lay.n_w == 3 * ns + 2 * nq
    assert lay.g_from.size == 2 * ns + stages.size
    assert np.array_equal(lay.g_from[:ns], -1 - np.arange(ns))  # stage 0 opens with its gaps
