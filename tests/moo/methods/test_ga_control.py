"""The GA with the OCP's freedom (``ga-control``): its front designs satisfy the landing's
constraints when re-simulated by CVODES, its values are the ruler's, seeds matter and
reproduce, the wall-time budget binds, a finished run resumes to nothing new."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from moo.evaluations.run_store import RunStore
from moo.evaluations.simulated import ControlGAEvaluator
from moo.studies.runs import resume_study, run_study
from moo.studies.settings import load_settings, problem_spec
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.population.scoring import BatchLanding
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY


@pytest.fixture(scope="module")
def scenario():
    return scenario_from_dict(tomllib.loads(TINY))


@pytest.fixture(scope="module")
def run(scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("gac") / "run"
    summ = run_study(scenario, "ga-control", out, plots=False, pop=40, generations=15, seed=0)
    return out, summ


def test_front_designs_hold_their_constraints_in_cvodes(run):
    out, summ = run
    assert summ["n_pareto"] >= 2 and 0 < summ["failed"] < summ["evaluations_total"]
    settings = load_settings(out)
    spec = problem_spec(settings)
    ev = ControlGAEvaluator(spec)
    prob: BatchLanding = ev.landing(True)
    store = RunStore.open(out)
    try:
        recs = [r for r in store.records() if r.success]
        front = [r for r in recs if (r.extra or {}).get("ruler")]
    finally:
        store.close()
    assert front, "the non-dominated designs are re-measured on the ruler"
    cv = Simulator(ev.dyn)
    box = spec.box
    for r in front[:4]:
        assert r.extra["dt_s"] == pytest.approx(0.05)
        tr = Trajectory.from_csv(out / "pareto" / f"{r.key}.csv")
        ref = cv.run(tr.states[0], tr.t, ControlHistory(tr.t, tr.controls), stop_at_ground=True)
        assert ref.t[-1] == pytest.approx(tr.t[-1])  # no ground contact
        assert np.max(np.abs(ref["h"] - tr["h"])) < 0.05
        lo, hi = prob.alpha_range
        assert lo - 1e-3 <= ref["alpha"].min() and ref["alpha"].max() <= hi + 1e-3
        assert ref["h"].min() >= prob.options.h_floor - 0.05
        g = prob.gate_index
        d = r.extra["design"]  # the gate: alpha, theta, delta_e at 6 s inside the box
        for j, c in ((0, 0), (2, 2), (3, 3)):
            assert box.lower_array[c] - 1e-9 <= d[j] <= box.upper_array[c] + 1e-9
        assert d[0] == pytest.approx(tr["alpha"][g], abs=1e-9)
        assert r.acc_max == pytest.approx(np.max(tr["acc"]), rel=1e-9)
        # the throttle and the elevator never move faster than the OCP allows
        lim = ev.aircraft.limits
        rate = np.abs(np.diff(tr.controls, axis=0)) / np.diff(tr.t)[:, None]
        assert rate[:, 0].max() <= lim.delta_e_rate_max_rad_s + 1e-9
        assert rate[:, 1].max() <= lim.throttle_rate_max_per_s + 1e-9


def _evaluations(folder) -> dict:
    """The run's evaluations by key (the front's as re-measured on the ruler): design
    bytes, repr of J and acc_max, status."""
    with RunStore.open(folder) as st:
        return {
            r.key: (np.asarray(r.x, float).tobytes(), repr(r.J), repr(r.acc_max), r.status)
            for r in st.records()
        }


def _designs(folder, generation: int) -> np.ndarray:
    with RunStore.open(folder) as st:
        recs = sorted((r for r in st.records() if r.generation == generation), key=lambda r: r.key)
    return np.array([r.x for r in recs])


def test_the_run_keeps_its_budget_and_its_box(run):
    """pop x generations evaluations, 40 per generation, every design inside the problem's
    bounds, the summary's counts those of the store (the front re-measured in place)."""
    out, summ = run
    spec = problem_spec(load_settings(out))
    with RunStore.open(out) as st:
        ga = st.records()
    assert len({r.key for r in ga}) == len(ga)
    assert summ["evaluations_total"] == len(ga) == 40 * 15
    gens = [r.generation for r in ga]
    assert sorted(set(gens)) == list(range(15)) and all(gens.count(g) == 40 for g in range(15))
    X = np.array([r.x for r in ga])
    assert X.shape == (600, len(spec.names))
    assert np.all(X >= np.asarray(spec.lower)) and np.all(X <= np.asarray(spec.upper))
    assert summ["failed"] == sum(not r.success for r in ga)
    assert summ["n_pareto"] == sum(bool((r.extra or {}).get("ruler")) for r in ga)


def test_seed_changes_and_reproduces(scenario, run, tmp_path):
    """The default seed (0) repeats the run bit for bit: every design, objective and
    status; seed 7 draws another initial population (no design in common) and ends with
    another last generation, within the same budget and box."""
    out, summ = run
    same = run_study(scenario, "ga-control", tmp_path / "a", plots=False, pop=40, generations=15)
    assert _evaluations(tmp_path / "a") == _evaluations(out)
    assert same["hypervolume"] == summ["hypervolume"] and same["failed"] == summ["failed"]
    other = run_study(
        scenario, "ga-control", tmp_path / "b", plots=False, pop=40, generations=15, seed=7
    )
    assert other["evaluations_total"] == 600
    for g in (0, 14):
        a, b = _designs(out, g), _designs(tmp_path / "b", g)
        assert a.shape == b.shape == (40, a.shape[1])
        common = (a[:, None, :] == b[None, :, :]).all(axis=2)
        assert not common.any(), g
    spec = problem_spec(load_settings(tmp_path / "b"))
    with RunStore.open(tmp_path / "b") as st:
        X = np.array([r.x for r in st.records()])
    assert np.all(X >= np.asarray(spec.lower)) and np.all(X <= np.asarray(spec.upper))


def test_wall_budget_binds_and_resume_adds_nothing(scenario, tmp_path):
    s = run_study(
        scenario,
        "ga-control",
        tmp_path / "w",
        plots=False,
        pop=8,
        generations=50,
        max_wall_s=1e-3,
    )
    assert s["evaluations_total"] == 8  # one generation, then the budget stops it
    r = resume_study(tmp_path / "w", plots=False)
    assert r["evaluations_new"] == 0 and r["evaluations_total"] == 8


def test_knots_and_encoding_are_knobs(scenario, tmp_path):
    doc = tomllib.loads(TINY)
    doc["moo"] = {
        **doc["moo"],
        "ga_knots": 12,
        "ga_encoding": "increments",
        "ga_pop": 6,
        "ga_generations": 2,
        "ga_dt_s": "0.25 s",
    }
    sc = scenario_from_dict(doc)
    s = run_study(sc, "ga-control", tmp_path / "k", plots=False)
    st = load_settings(tmp_path / "k")
    assert st.ga_knots == 12 and st.ga_encoding == "increments"
    spec = problem_spec(st)
    assert len(spec.names) == 1 + 24 and spec.names[:2] == ("mach0", "de_k1")
    assert spec.lower[1] == -1.0  # increments are signed fractions
    assert s["evaluations_total"] == 12  # ga_pop x ga_generations (not pop x generations)
    store = RunStore.open(tmp_path / "k")
    try:
        assert {r.extra["dt_s"] for r in store.records() if not r.extra.get("ruler")} == {0.25}
    finally:
        store.close()
