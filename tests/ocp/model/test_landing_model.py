"""The augmented landing model is declared once (``ocp.model.landing_model``): the landing
OCP, the robust plan's K copies, the NMPC, the batched constraint check and the ruler all
take their names, bounds, scales and rate limits from it, and its augmented dynamics
append the rates to the flight equations."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from ocp.guidance.laws import ApproachReference
from ocp.guidance.nmpc import NMPC, NMPCSettings
from ocp.guidance.robust_plan import RobustPlanOCP
from ocp.landing import problem as landing_problem
from ocp.landing.config import ocp_config, with_aero_box
from ocp.landing.design import DEFAULT_DESIGN_BOX
from ocp.landing.recipe import build_landing_ocp, flight_setup
from ocp.landing.ruler import path_violations
from ocp.model import integrator
from ocp.model import landing_model as lm
from ocp.model.aircraft import Limits
from ocp.model.dynamics import CONTROL_NAMES, STATE_NAMES, STATE_UNITS, LongitudinalDynamics
from ocp.population.scoring import BatchLanding
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY


@pytest.fixture(scope="module")
def scenario():
    doc = tomllib.loads(TINY)
    doc["solver"] = {"jit": "off"}
    return scenario_from_dict(doc)


@pytest.fixture(scope="module")
def landing(scenario):
    return build_landing_ocp(scenario)


@pytest.fixture(scope="module")
def envelope(landing):
    ocp = landing.ocp
    return lm.landing_envelope(ocp.dyn.aircraft.limits, ocp.options)


def _equal(bounds, lower: np.ndarray, upper: np.ndarray) -> None:
    np.testing.assert_array_equal(bounds.lower, lower)
    np.testing.assert_array_equal(bounds.upper, upper)


def test_names_come_from_the_declaration() -> None:
    assert lm.AUG_STATE_NAMES == (*STATE_NAMES, *CONTROL_NAMES)
    assert tuple(v.unit for v in lm.FLIGHT_STATES) == STATE_UNITS
    assert lm.RATE_NAMES == ("delta_e_rate", "throttle_rate")
    assert integrator.AUG_STATE_NAMES is lm.AUG_STATE_NAMES
    assert landing_problem.AUG_STATE_NAMES is lm.AUG_STATE_NAMES
    assert lm.PATH_NAMES == ("alpha", "airspeed", "mach")
    assert lm.copy_names(2)[:8] == (
        "x_0",
        "h_0",
        "vx_0",
        "vh_0",
        "theta_0",
        "q_0",
        "power_0",
        "x_1",
    )
    assert lm.copy_names(2)[-2:] == CONTROL_NAMES


def test_landing_ocp_reads_the_declaration(landing, envelope) -> None:
    ocp = landing.ocp
    pr = ocp.problem
    _equal(pr.x_bounds, envelope.x_lower, envelope.x_upper)
    _equal(pr.u_bounds, envelope.u_lower, envelope.u_upper)
    np.testing.assert_array_equal(pr.x_scale, envelope.x_scale)
    np.testing.assert_array_equal(pr.u_scale, envelope.u_scale)
    lo, hi = envelope.path_bounds(lm.PATH_NAMES)
    np.testing.assert_array_equal(pr.path_bounds.lower[:3], lo)
    np.testing.assert_array_equal(pr.path_bounds.upper[:3], hi)
    assert pr.state_names == lm.AUG_STATE_NAMES and pr.control_names == lm.RATE_NAMES
    assert pr.path_names[:3] == lm.PATH_NAMES
    # the declared numbers themselves (the table of the module docstring)
    lim, opt = ocp.dyn.aircraft.limits, ocp.options
    assert envelope.bounds("h") == (opt.h_floor, np.inf)
    assert envelope.bounds("theta") == (-0.6, 0.6) and envelope.bounds("q") == (-1.0, 1.0)
    assert envelope.bounds("power") == (0.0, 1.0)
    assert envelope.bounds("delta_e") == (
        max(lim.delta_e_min_rad, opt.delta_e_box[0]),
        min(lim.delta_e_max_rad, opt.delta_e_box[1]),
    )
    assert envelope.bounds("throttle_rate") == (
        -lim.throttle_rate_max_per_s,
        lim.throttle_rate_max_per_s,
    )
    assert envelope.path["alpha"] == (
        max(lim.alpha_min_rad, opt.alpha_box[0]),
        min(lim.alpha_max_rad, opt.alpha_box[1]),
    )
    assert envelope.path["airspeed"] == (opt.V_min, opt.V_max)
    V_nom = 0.5 * (opt.V_min + opt.V_max)
    np.testing.assert_array_equal(
        envelope.x_scale, [V_nom * opt.duration, 300.0, V_nom, 5.0, 0.1, 0.05, 0.5, 0.1, 0.5]
    )


def test_robust_plan_repeats_the_single_copy(scenario, landing, envelope) -> None:
    ac = landing.ocp.dyn.aircraft
    opt = landing.ocp.options
    K, n = 2, lm.N_FLIGHT
    rob = RobustPlanOCP(
        ac, [scenario.wind(), scenario.wind()], scenario.objective, opt, 4, landing.ocp.solver
    )
    pr, one = rob.problem, landing.ocp.problem
    lo, hi, sc = envelope.copies(K)
    _equal(pr.x_bounds, lo, hi)
    np.testing.assert_array_equal(pr.x_scale, sc)
    _equal(pr.u_bounds, envelope.u_lower, envelope.u_upper)
    np.testing.assert_array_equal(pr.u_scale, envelope.u_scale)
    for k in range(K):  # every copy: the landing OCP's flight-state bounds and scales
        s = slice(n * k, n * (k + 1))
        np.testing.assert_array_equal(pr.x_bounds.lower[s], one.x_bounds.lower[:n])
        np.testing.assert_array_equal(pr.x_bounds.upper[s], one.x_bounds.upper[:n])
        np.testing.assert_array_equal(pr.x_scale[s], one.x_scale[:n])
        m = len(lm.PATH_NAMES) + 1
        np.testing.assert_array_equal(
            pr.path_bounds.lower[m * k : m * k + 3], one.path_bounds.lower[:3]
        )
        np.testing.assert_array_equal(
            pr.path_bounds.upper[m * k : m * k + 3], one.path_bounds.upper[:3]
        )
    np.testing.assert_array_equal(pr.x_bounds.lower[-2:], one.x_bounds.lower[-2:])
    np.testing.assert_array_equal(pr.x_bounds.upper[-2:], one.x_bounds.upper[-2:])
    assert pr.state_names == lm.copy_names(K) and pr.control_names == lm.RATE_NAMES


def test_nmpc_uses_the_measured_start_variant(landing) -> None:
    ac = landing.ocp.dyn.aircraft
    ref = ApproachReference(0.0, 300.0, 0.05, 70.0, 0.02, -0.05, 0.5)
    nmpc = NMPC(ac, ref, NMPCSettings(jit=False, intervals=2, horizon_s=2.0, descent_bounds=True))
    pr = nmpc.nlp.problem
    env = lm.landing_envelope(ac.limits, None, lm.MEASURED_START)
    _equal(pr.x_bounds, env.x_lower, env.x_upper)
    _equal(pr.u_bounds, env.u_lower, env.u_upper)
    np.testing.assert_array_equal(pr.x_scale, env.x_scale)
    np.testing.assert_array_equal(pr.u_scale, env.u_scale)
    _equal(pr.path_bounds, *env.path_bounds())
    assert pr.path_names == ("airspeed",) and pr.state_names == lm.AUG_STATE_NAMES
    # the variant's documented numbers, and the plan's bounds where it does not replace them
    lim = ac.limits
    inf = np.inf
    x_lo = [-inf, -50.0, 20.0, -60.0, -0.6, -1.0, 0.0, lim.delta_e_min_rad, lim.throttle_min]
    x_hi = [inf, 3000.0, 200.0, 60.0, 0.7, 1.0, 1.0, lim.delta_e_max_rad, lim.throttle_max]
    _equal(pr.x_bounds, np.array(x_lo), np.array(x_hi))
    np.testing.assert_array_equal(pr.x_scale, [1500.0, 100.0, 70.0, 5.0, 0.1, 0.05, 0.5, 0.1, 0.5])
    _equal(pr.path_bounds, np.array([30.0]), np.array([150.0]))
    # the default: the same envelope with the descent unbounded below
    free = NMPC(ac, ref, NMPCSettings(jit=False, intervals=2, horizon_s=2.0)).nlp.problem
    env = lm.landing_envelope(ac.limits, None, lm.MEASURED_START_FREE_DESCENT)
    _equal(free.x_bounds, env.x_lower, env.x_upper)
    x_lo[1] = x_lo[3] = -inf
    _equal(free.x_bounds, np.array(x_lo), np.array(x_hi))


def test_batch_check_and_ruler_read_the_declaration(scenario, envelope) -> None:
    batch = BatchLanding(flight_setup(scenario), 0.5, DEFAULT_DESIGN_BOX)
    ac = batch.flight.aircraft
    env = lm.landing_envelope(ac.limits, with_aero_box(ocp_config(scenario).options, ac))
    assert batch.alpha_range == env.path["alpha"] == envelope.path["alpha"]
    assert batch.delta_e_range == env.bounds("delta_e")
    assert batch.throttle_range == env.bounds("throttle")
    assert (batch.delta_e_rate_max, batch.throttle_rate_max) == tuple(env.rate_limits)
    # the ruler's attitude and power terms: zero on the declared bounds, positive beyond
    n = 3
    base = dict(
        h=np.full(n, 100.0),
        alpha=np.full(n, 0.05),
        V=np.full(n, 70.0),
        mach=np.full(n, 0.2),
        q=np.zeros(n),
        power=np.full(n, 0.5),
        h_floor=15.0,
        alpha_range=(-0.1, 0.2),
        V_range=(55.0, 110.0),
        mach_range=(0.1, 0.4),
    )
    th_lo, th_hi = lm.declared_bounds("theta")
    on = path_violations(theta=np.array([th_lo, 0.0, th_hi]), **base)
    beyond = path_violations(theta=np.array([0.0, th_hi + 0.005, 0.0]), **base)
    assert on["attitude"] == 0.0 and beyond["attitude"] == pytest.approx(0.5)
    p_lo, p_hi = lm.declared_bounds("power")
    low = path_violations(theta=np.zeros(n), **{**base, "power": np.array([p_lo - 0.002] * n)})
    assert low["power"] == pytest.approx(0.2)
    with pytest.raises(ValueError, match="derive"):
        lm.declared_bounds("h")


def test_augmented_dynamics_append_the_rates(landing) -> None:
    dyn = LongitudinalDynamics(landing.ocp.dyn.aircraft, wind=landing.ocp.dyn.wind)
    f_aug = lm.augmented_dynamics(dyn)
    rng = np.random.default_rng(3)
    for _ in range(5):
        xa = np.array([100.0, 300.0, 70.0, -3.5, 0.03, 0.01, 0.4, -0.05, 0.45])
        xa = xa + rng.normal(0.0, 0.01, xa.size)
        rates = rng.uniform(-0.3, 0.3, 2)
        pd = dyn.param_vector(float(rng.uniform(0.0, 1.5)))
        xdot = np.asarray(f_aug(xa, rates, pd)).ravel()
        np.testing.assert_array_equal(xdot[-2:], rates)
        flight = np.asarray(dyn.f(xa[:7], xa[7:], pd)).ravel()
        np.testing.assert_array_equal(xdot[:7], flight)


def test_variants_name_known_quantities_and_need_options() -> None:
    with pytest.raises(ValueError, match="unknown names"):
        lm.EnvelopeVariant("bad", "", bounds={"altitude": (0.0, 1.0)})
    with pytest.raises(ValueError, match="options"):
        lm.landing_envelope(Limits(), None)  # the plan derives from the options
