"""The batched time-series simulation of the GA methods: against CVODES, a trimmed glide,
the entry trim, the knot controls' rate limits and ranges, and the landing problem's J,
acc_max, crash and constraint measures on batches."""

from __future__ import annotations

import numpy as np
import pytest

from ocp.landing.design import DEFAULT_DESIGN_BOX
from ocp.landing.recipe import flight_setup
from ocp.model import atmosphere
from ocp.model.objectives import objectives
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.model.trim import trim_glide
from ocp.population.knots import KnotControls
from ocp.population.scoring import BatchLanding
from ocp.population.simulator import BatchSimulator, EntryTrim
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY


def _scenario(wind: bool = True):
    import tomllib

    doc = tomllib.loads(TINY)
    if not wind:
        doc["wind"] = {"model": "none"}
    return scenario_from_dict(doc)


@pytest.fixture(scope="module")
def flight():
    return flight_setup(_scenario())


@pytest.fixture(scope="module")
def calm():
    return flight_setup(_scenario(wind=False))


def _random_controls(flight, t, n, seed=0):
    """Piecewise-linear elevator and throttle through 6 random knots around the trim."""
    rng = np.random.default_rng(seed)
    tr = flight.trim
    tk = np.linspace(t[0], t[-1], 7)
    U = np.empty((n, t.size, 2))
    for i in range(n):
        de = tr.delta_e + np.concatenate([[0.0], rng.uniform(-0.03, 0.02, 6)])
        th = np.clip(tr.throttle + np.concatenate([[0.0], rng.uniform(0.0, 0.5, 6)]), 0, 1)
        U[i, :, 0] = np.interp(t, tk, de)
        U[i, :, 1] = np.interp(t, tk, th)
    return U


@pytest.mark.parametrize("dt, tol_m", [(0.5, 0.5), (0.05, 0.01)])
def test_batch_matches_cvodes_until_ground_contact(flight, dt, tol_m):
    ap = flight.scenario.approach
    sim = BatchSimulator(flight.dyn, ap.duration, dt)
    n = 5
    U = _random_controls(flight, sim.t, n)
    x0 = np.tile(flight.trim.state, (n, 1))
    fl = sim.fly(x0, U, 1.0)
    h = fl.state("h")
    cv = Simulator(flight.dyn)
    worst = 0.0
    for i in range(n):
        ref = cv.run(x0[i], sim.t, ControlHistory(sim.t, U[i]), stop_at_ground=True)
        k = ref.t.size
        keep = (ref["h"] > 0) & (h[i, :k] > 0)
        worst = max(worst, float(np.max(np.abs(ref["h"][keep] - h[i, :k][keep]))))
        # the controls flown are the ones given (the rates integrate back to them)
        np.testing.assert_allclose(fl.states[i, :, 7:9], U[i], atol=1e-12)
    assert worst < tol_m


def test_trimmed_glide_stays_steady(calm):
    """A trimmed glide in still air: steady at the start, then only the density change of
    the descent (about 110 m in 30 s) moves it, exactly as CVODES has it."""
    tr = calm.trim
    sim = BatchSimulator(calm.dyn, 30.0, 0.5)
    U = np.tile([tr.delta_e, tr.throttle], (2, sim.t.size, 1))
    fl = sim.fly(np.tile(tr.state, (2, 1)), U, 0.0)
    assert fl.outputs["acc"][0, 0] < 1e-9
    np.testing.assert_allclose(fl.outputs["alpha"][0, 0], tr.alpha, atol=1e-12)
    assert np.max(fl.outputs["acc"]) < 0.05
    line = tr.state[1] + tr.state[3] * sim.t
    assert np.max(np.abs(fl.state("h")[0] - line)) < 5.0
    ref = Simulator(calm.dyn).run(
        tr.state, sim.t, ControlHistory.constant((tr.delta_e, tr.throttle)), wind_scale=0.0
    )
    np.testing.assert_allclose(fl.states[0, :, :7], ref.states, atol=1e-4)


def test_entry_trim_is_steady_in_the_local_wind(flight, calm):
    ap = calm.scenario.approach
    tr = calm.trim
    et = EntryTrim(calm.dyn, ap.x0, ap.h0, -ap.glide_slope, (tr.theta, tr.delta_e, tr.throttle))
    X, ok = et.states(np.array([tr.mach]), 0.0)
    assert ok[0]
    np.testing.assert_allclose(X[0, :7], tr.state, atol=1e-8)  # still air: the trim
    np.testing.assert_allclose(X[0, 7:], [tr.delta_e, tr.throttle], atol=1e-8)
    et = EntryTrim(flight.dyn, ap.x0, ap.h0, -ap.glide_slope, (tr.theta, tr.delta_e, tr.throttle))
    X, ok = et.states(np.array([0.2, 0.22, 0.25]), 1.0)
    assert ok.all()
    xdot, _ = flight.dyn.evaluate(X[:, :7], X[:, 7:9], 1.0)
    assert np.max(np.abs(xdot[:, [2, 3, 5, 6]])) < 1e-7  # no acceleration, pitch or spool rate


def test_entry_trim_in_still_air_is_trim_glide(calm):
    """The population trim solves the same steady-glide equations as ``trim_glide``: in
    still air, at several entry Mach numbers, the same state, elevator and throttle."""
    ap, tr = calm.scenario.approach, calm.trim
    et = EntryTrim(calm.dyn, ap.x0, ap.h0, -ap.glide_slope, (tr.theta, tr.delta_e, tr.throttle))
    mach = np.array([0.19, 0.2, tr.mach, 0.23, 0.25])
    X, ok = et.states(mach, 0.0)
    assert ok.all()
    a = float(atmosphere.speed_of_sound(ap.h0))
    for m, x in zip(mach, X, strict=True):
        ref = trim_glide(calm.dyn, m * a, -ap.glide_slope, ap.h0, x0=ap.x0)
        np.testing.assert_allclose(x[:7], ref.state, rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(x[7:], ref.control, rtol=0.0, atol=1e-10)
        assert abs(x[4] - ref.theta) < 1e-10


@pytest.mark.parametrize("encoding", ["values", "increments"])
def test_knot_controls_respect_rate_limits_and_ranges(encoding):
    kc = KnotControls(8, encoding, (-0.3, 0.2), (0.0, 1.0), 0.05, 0.2)
    t = np.linspace(0.0, 60.0, 121)
    rng = np.random.default_rng(1)
    z = kc.lower + rng.random((50, kc.n_vars)) * (kc.upper - kc.lower)
    u0 = np.tile([-0.1, 0.45], (50, 1))
    U = kc.histories(z, u0, t)
    rates = np.abs(np.diff(U, axis=1)) / 0.5
    assert np.all(rates[:, :, 0] <= 0.05 + 1e-12) and np.all(rates[:, :, 1] <= 0.2 + 1e-12)
    assert U[..., 0].min() >= -0.3 and U[..., 0].max() <= 0.2
    assert U[..., 1].min() >= 0.0 and U[..., 1].max() <= 1.0
    np.testing.assert_allclose(U[:, 0], u0)
    assert kc.names()[0] == "de_k1" and len(kc.names()) == 16


def test_knot_encodings_reach_their_targets():
    t = np.linspace(0.0, 60.0, 121)
    kc = KnotControls(4, "values", (-0.3, 0.2), (0.0, 1.0), 1.0, 1.0)
    z = np.array([[0.0, 0.5, 1.0, 0.2, 0.5, 0.5, 0.5, 0.9]])
    U = kc.histories(z, np.array([[-0.05, 0.5]]), t)
    idx = kc.knot_indices(t)
    np.testing.assert_allclose(U[0, idx[1:], 0], -0.3 + z[0, :4] * 0.5, atol=1e-12)
    hold = KnotControls(4, "increments", (-0.3, 0.2), (0.0, 1.0), 1.0, 1.0)
    U = hold.histories(np.zeros((1, 8)), np.array([[-0.05, 0.5]]), t)
    np.testing.assert_allclose(U[0], np.tile([-0.05, 0.5], (t.size, 1)))  # z = 0 holds


def test_scores_are_the_problem_definitions(flight):
    prob = BatchLanding(flight, 0.05, DEFAULT_DESIGN_BOX)
    n = 3
    U = _random_controls(flight, prob.t, n, seed=3)
    x0 = np.tile(flight.trim.state, (n, 1))
    fl = prob.sim.fly(x0, U, 1.0)
    de_ref = np.full(n, flight.trim.delta_e)
    sc = prob.scores(fl, de_ref)
    spec = flight.scenario.objective
    for i in range(n):
        S = fl.states[i]
        k = int(np.argmax(~(S[:, 1] > 0))) if sc.crashed[i] else len(S)
        _, y = flight.dyn.evaluate(S[:k, :7], S[:k, 7:9], 1.0)
        from ocp.model.dynamics import OUTPUT_NAMES

        tr = Trajectory(
            prob.t[:k], S[:k, :7], S[:k, 7:9], np.column_stack([y[n_] for n_ in OUTPUT_NAMES])
        )
        ref = objectives(tr, spec, delta_e0=flight.trim.delta_e)
        assert sc.J[i] == pytest.approx(ref.J, rel=1e-9)
        assert sc.acc_max[i] == pytest.approx(ref.acc_max, rel=1e-9)
        # the batch's own outputs are the dynamics' outputs
        np.testing.assert_allclose(fl.outputs["alpha"][i, :k], y["alpha"], atol=1e-12)
    # a crashed flight: contact time inside its last step, ground term = fraction not flown
    crashed = np.nonzero(sc.crashed)[0]
    for i in crashed:
        assert sc.terms["ground"][i] == pytest.approx(1 - sc.contact_time_s[i] / prob.t[-1])
        assert sc.terms["altitude"][i] > 0 and sc.violation[i] > 0


def test_gate_and_alpha_violations_are_measured(calm):
    box = DEFAULT_DESIGN_BOX
    prob = BatchLanding(calm, 0.5, box)
    assert prob.gate_index is not None and prob.t[prob.gate_index] == pytest.approx(6.0)
    tr = calm.trim
    U = np.tile([tr.delta_e, tr.throttle], (2, prob.t.size, 1))
    U[1, 2:, 0] = tr.delta_e - 0.2  # nose up hard: alpha beyond its limit
    fl = prob.sim.fly(np.tile(tr.state, (2, 1)), U, 0.0)
    sc = prob.scores(fl, np.full(2, tr.delta_e))
    assert sc.terms["alpha"][1] > 0 and sc.terms["alpha"][0] == 0
    # the gate: alpha, theta and delta_e at 6 s against the box, summed per 0.01 rad
    lo, hi = box.lower_array[[0, 2, 3]], box.upper_array[[0, 2, 3]]
    for i in range(2):
        g = sc.gate[i]
        expected = np.sum(np.maximum(np.maximum(g - hi, lo - g), 0.0)) / 0.01
        assert sc.terms["gate"][i] == pytest.approx(expected)
    assert sc.terms["gate"][1] > 0  # the elevator at the gate is 11 deg below the trim's
    assert sc.worst(1) != ""
    assert sc.violation[0] == 0 and sc.worst(0) == ""  # the trimmed glide is feasible
