"""The project's one fixed-step RK4 (ocp.model.integrator): its order, its stiff spool, and
the ruler as one function for every method (an OCP plan flown by the population path, a
GA design and an OCP plan with the same controls)."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

from moo.evaluations.simulated import FixedControlEvaluator
from moo.evaluations.tasks import EvalTask, ProblemSpec
from ocp.landing.config import ocp_config
from ocp.landing.design import design_box_from_config
from ocp.landing.objective import Objective
from ocp.landing.problem import PARAM_NAMES
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.ruler import FineGrid
from ocp.landing.solution import make_solution
from ocp.model.integrator import LandingRK4, rk4, spool_history
from ocp.model.objectives import running_cost, terminal_cost
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trim import trim_glide
from ocp.population.simulator import BatchSimulator
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY, small_landing_ocp

_I = {n: i for i, n in enumerate(PARAM_NAMES)}


def test_one_step_is_the_fourth_order_taylor_polynomial():
    """For dy/dt = lambda y one RK4 step multiplies y by 1 + z + z^2/2 + z^3/6 + z^4/24,
    z = lambda h, whatever z (the stability function of classical RK4)."""
    for z in (-2.7, -1.0, -0.1, 0.3):
        y1, k1 = rk4(lambda c, y, z=z: z * y, 1.0, 1.0)
        assert y1 == pytest.approx(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24, rel=1e-14)
        assert k1 == z


def _manoeuvre(dyn, steps: int, T: float = 8.0):
    """A trimmed glide in still air, then elevator and throttle rates linear in time
    (a smooth pull-up with a throttle ramp): the state at ``T`` after ``steps`` steps."""
    tr = trim_glide(dyn, 70.0, -np.radians(3.0), 300.0)
    rk = LandingRK4(dyn, ("acc",))
    t = np.linspace(0.0, T, steps + 1)
    rates = np.column_stack([-0.004 * t / T, 0.06 * (1.0 - t / T)])  # rad/s, 1/s
    x0 = np.concatenate([tr.state, tr.control])[None]
    X, _ = rk.fly(x0, rates[None, :-1], rates[None, 1:], np.diff(t), np.zeros(dyn.n_p))
    return X[0, -1]


def test_halving_the_step_divides_the_error_by_16(example_dyn):
    """Fourth order on a smooth manoeuvre (the spool on its substeps included): from
    0.1 s on (the asymptotic range: the short period has |lambda h| < 0.2) the altitude
    error at 8 s falls by 2^4 per halving of the step (measured 15.5 and 15.9)."""
    ref = _manoeuvre(example_dyn, 2560)
    err = [abs(_manoeuvre(example_dyn, n)[1] - ref[1]) for n in (80, 160, 320)]
    assert err[-1] > 1e-10  # measurable: far above the reference's own error
    for a, b in zip(err, err[1:], strict=False):
        assert 14.0 < a / b < 18.0


def test_many_flights_are_flown_in_chunks_with_the_same_result(example_dyn, monkeypatch):
    """Past MAX_FLIGHTS_PER_CALL the flights go to CasADi in chunks (bounded memory):
    seven different flights in chunks of three equal the seven in one call, bit for bit."""
    import ocp.model.integrator as integrator

    tr = trim_glide(example_dyn, 70.0, -np.radians(3.0), 300.0)
    rk = LandingRK4(example_dyn, ("acc", "alpha"))
    t = np.linspace(0.0, 4.0, 41)
    k = np.arange(7)[:, None, None]
    rates = np.stack([-0.004 * (1 + k[:, :, 0]) * t / 4.0, 0.01 * k[:, :, 0] + 0 * t], axis=2)
    x0 = np.repeat(np.concatenate([tr.state, tr.control])[None], 7, axis=0)
    args = (x0, rates[:, :-1], rates[:, 1:], np.diff(t), np.zeros(example_dyn.n_p))
    whole = rk.fly(*args)
    monkeypatch.setattr(integrator, "MAX_FLIGHTS_PER_CALL", 3)
    chunked = rk.fly(*args)
    for a, b in zip(whole, chunked, strict=True):
        assert a.shape == b.shape and np.array_equal(a, b)
    assert not np.array_equal(whole[0][0], whole[0][6])  # the flights differ


def test_the_mapped_flights_of_few_sizes_are_kept(example_dyn):
    """The mapped functions per batch size are an LRU of MAPPED_KEPT (CasADi keeps their
    work memory with them); a size flown again after its eviction flies the same."""
    from ocp.model.integrator import MAPPED_KEPT

    tr = trim_glide(example_dyn, 70.0, -np.radians(3.0), 300.0)
    rk = LandingRK4(example_dyn, ("acc",))
    h, p = np.full(10, 0.1), np.zeros(example_dyn.n_p)

    def fly(N: int):
        x0 = np.repeat(np.concatenate([tr.state, tr.control])[None], N, axis=0)
        r = np.full((N, 10, 2), 0.01)
        return rk.fly(x0, r, r, h, p)

    first = fly(2)
    for N in range(3, 3 + 2 * MAPPED_KEPT):
        fly(N)
    assert len(rk._runs) == MAPPED_KEPT and len(rk._finals) == MAPPED_KEPT
    assert (10, 2) not in rk._runs  # evicted
    again = fly(2)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))


def test_stiff_spool_stable_on_large_steps(example_dyn):
    """Plain RK4 on the whole state diverges beyond about 0.14 s (the spool's eigenvalue
    near -20 1/s); on its substeps the spool settles at the commanded throttle on 0.5 s
    steps as CVODES has it."""
    tr = trim_glide(example_dyn, 70.0, -np.radians(3.0), 300.0)
    sim = BatchSimulator(example_dyn, 10.0, 0.5, jit=False)
    U = np.tile([tr.delta_e, tr.throttle], (1, sim.t.size, 1))
    U[0, 1:, 1] = tr.throttle + 0.2  # a throttle step at the first step
    fl = sim.fly(tr.state[None], U, 0.0)
    ref = Simulator(example_dyn).run(tr.state, sim.t, ControlHistory(sim.t, U[0]), wind_scale=0.0)
    assert np.max(np.abs(fl.state("power")[0] - ref["power"])) < 5e-3
    assert fl.state("power")[0, -1] == pytest.approx(tr.throttle + 0.2, abs=1e-3)


def test_spool_history_is_the_lag_solution(example_aircraft):
    """A first-order lag at constant throttle, far from the up/down blend (the gap stays
    above 0.17, 17 blend widths): ``power = thr + (p0 - thr) exp(-t / tau_up)``; RK4 at
    0.05 s on tau_up = 1 s: relative error ~ (h/tau)^4 / 120."""
    th = example_aircraft.thrust
    t = np.linspace(0.0, 1.5, 31)
    p = spool_history(th, 0.1, t, np.full(t.size, 0.9), np.full(t.size, 200.0))
    exact = 0.9 - 0.8 * np.exp(-t / th.tau_up_s)
    assert np.max(np.abs(p - exact)) < 1e-7
    assert np.max(np.abs(p - exact)) > 0.0


@pytest.fixture(scope="module")
def small():
    sc, dyn, trim, ocp = small_landing_ocp()
    params = ocp.params(
        trim.state, trim.delta_e, trim.throttle, wind_scale=1.0, objective=Objective.j_only()
    )
    sol = make_solution(ocp, ocp.solve(params))
    assert sol.success, sol.status
    return dyn, ocp, sol


def test_ocp_plan_through_the_population_path_is_the_ruler(small):
    """The optimal plan written as controls and rates on the ruler's grid and flown by the
    batched simulation of the GA methods: the ruler's trajectory to 1 mm, its J and
    acc_max."""
    dyn, ocp, sol = small
    ruler = FineGrid(ocp)
    m = ruler.measure(sol)
    res = sol.result
    t, ra, rb = ruler.grid(res)
    np.testing.assert_array_equal(ra[1:], rb[:-1])  # the rates are continuous
    r = np.vstack([ra, rb[-1:]])
    steps = np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t)[:, None], axis=0)
    controls = res.x_nodes[0, 7:9] + np.vstack([np.zeros(2), steps])
    sim = BatchSimulator(dyn, float(res.t_nodes[-1]), RULER_STEP)
    np.testing.assert_allclose(sim.t, t, atol=1e-9)
    ws = float(res.params[_I["wind_scale"]])
    fl = sim.fly(res.x_nodes[:1, :7], controls[None], ws, rates=r[None])
    tr = m.trajectory
    assert np.max(np.abs(fl.state("h")[0] - tr["h"])) < 1e-3
    assert np.max(np.abs(fl.state("x")[0] - tr["x"])) < 1e-3
    np.testing.assert_allclose(fl.states[0, :, 7:9], tr.controls, atol=1e-9)
    p = res.params
    L = running_cost(
        fl.state("x")[0],
        fl.state("h")[0],
        fl.state("delta_e")[0],
        p[_I["x0"]],
        p[_I["h0"]],
        p[_I["a0"]],
        p[_I["delta_e0"]],
        ocp.objective,
    )
    vx, vh = fl.state("vx")[0, -1], fl.state("vh")[0, -1]
    J = np.trapezoid(L, fl.t) + terminal_cost(vx, vh, p[_I["a0"]], ocp.objective)
    assert float(J) == pytest.approx(m.J, rel=1e-9)
    assert float(np.max(fl.outputs["acc"][0])) == pytest.approx(m.acc_max, rel=1e-9)
    # the plan's quadratic control pieces matter: flown piecewise-linear (constant rates)
    # the same plan moves, if by little
    lin = sim.fly(res.x_nodes[:1, :7], controls[None], ws)
    dh = np.max(np.abs(lin.state("h")[0] - tr["h"]))
    assert 1e-7 < dh < 0.05


RULER_STEP = 0.05


@pytest.fixture(scope="module")
def paper():
    sc = scenario_from_dict(tomllib.loads(TINY))
    cfg = ocp_config(sc)
    cfg = dataclasses.replace(cfg, options=dataclasses.replace(cfg.options, entry="paper"))
    return sc, build_landing_ocp(sc, config=cfg)


def test_ga_design_and_ocp_plan_with_the_same_controls_measure_the_same(paper):
    """The paper's fixed-control design measured on the GA methods' ruler and an OCP plan
    holding the same elevator and throttle from the same initial state measured on the
    OCP methods' ruler: the same J and acc_max."""
    sc, setup = paper
    tr = setup.flight.trim
    design = (tr.alpha + np.radians(0.5), tr.mach + 0.01, tr.theta + np.radians(0.5), tr.delta_e)
    box = design_box_from_config(sc.raw.get("design"))
    ev = FixedControlEvaluator(ProblemSpec("fixed-control", dict(sc.raw), sc.source, box))
    ga = ev.evaluate_batch([EvalTask("d", 0, 0, np.array(design))], ruler=True)[0]
    # held controls stall in the microburst: measured, then infeasible on the ruler's path
    # constraints (tests/ocp/landing/test_ruler_feasibility.py)
    assert ga.status == "path: alpha" and ga.extra["ruler_feasible"] is False
    assert ev.landing(True).sim.dt == pytest.approx(RULER_STEP)
    p = setup.params(design, objective=Objective.j_only())
    solved = setup.ocp.solve(p)
    x0 = np.concatenate([p[:7], [design[3], tr.throttle]])
    assert p[_I["throttle0"]] == pytest.approx(tr.throttle)
    held = dataclasses.replace(
        solved,
        x_nodes=np.vstack([x0, solved.x_nodes[1:]]),
        u_nodes=np.zeros_like(solved.u_nodes),
    )
    m = FineGrid(setup.ocp).measure(make_solution(setup.ocp, held))
    np.testing.assert_allclose(m.trajectory.controls, np.tile(x0[7:], (m.trajectory.t.size, 1)))
    assert m.J == pytest.approx(ga.J, rel=1e-9)
    assert m.acc_max == pytest.approx(ga.acc_max, rel=1e-9)
