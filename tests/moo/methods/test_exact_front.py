"""Normalized weights (anchors), the exact front (design variables in the NLP, eps
continuation) and the gap of a front to it, on the small analytic scenario."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moo.evaluations.run_store import EvalRecord, RunStore
from moo.methods.anchors import ANCHOR_KEYS, Anchors
from moo.methods.exact_front import (
    FEASIBLE_STOP_VIOLATION,
    _feasible_stop,
    exact_eps_grid,
    front_gap,
    nadir_path,
    start_designs,
)
from moo.metrics.fronts import pareto_mask
from moo.studies.runs import resume_study, run_study
from ocp.landing.weights import nlp_refs
from ocp.scenario import load_scenario
from tests.conftest import TINY


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """TINY on a 1 s mesh through a milder microburst (8 m/s): on its 2.5 s mesh the plans
    re-flown on the ruler differ from their collocated J by up to 4x, and at 15 m/s its
    front is L-shaped (J 5 -> 900 within 0.1 m/s^2), too coarse and too bent to test
    trades."""
    path = tmp_path_factory.mktemp("scen") / "tiny.toml"
    text = TINY.replace("intervals = 12", "intervals = 30").replace("15 m/s", "8 m/s")
    path.write_text(text)
    return load_scenario(path)


@given(
    w=st.floats(0.0, 1.0),
    J_range=st.floats(1e-3, 1e6),
    acc_range=st.floats(1e-3, 10.0),
)
def test_nlp_refs_keep_the_trade_and_the_end_scales(w, J_range, acc_range):
    J_ref, acc_ref = nlp_refs(w, J_range, acc_range, 1e4, 1.0)
    # the NLP trades J / J_ref against acc / acc_ref exactly as J / J_range vs acc / acc_range
    assert J_ref / acc_ref == pytest.approx(J_range / acc_range, rel=1e-9)
    if w == 1.0:
        assert J_ref == pytest.approx(1e4)
    if w == 0.0:
        assert acc_ref == pytest.approx(1.0)


def test_nlp_refs_refuse_nonpositive_ranges():
    with pytest.raises(ValueError, match="positive"):
        nlp_refs(0.5, 0.0, 1.0, 1e4, 1.0)


def test_anchor_ranges_and_eps_bounds():
    a = Anchors(J_utopia=8.8, acc_nadir=1.96, acc_utopia=0.1, J_nadir=36.0)
    assert a.J_range == pytest.approx(27.2) and a.acc_range == pytest.approx(1.86)
    lo, hi = a.eps_bounds
    assert lo == pytest.approx(0.102) and hi == pytest.approx(1.96)


def test_eps_grid_and_start_designs():
    g = exact_eps_grid(2.0, 0.1, 4)
    assert g[0] < 2.0 and g[-1] == pytest.approx(0.1 + 0.02 * 1.9) and np.all(np.diff(g) < 0)
    assert exact_eps_grid(0.1001, 0.1, 2)[-1] == pytest.approx(0.102)  # at least 1.02 acc_min
    lo, hi = np.zeros(4), np.ones(4)
    a, b = start_designs(lo, hi, 3, seed=1), start_designs(lo, hi, 3, seed=1)
    assert np.array_equal(a, b) and np.allclose(a[0], 0.5)
    assert not np.array_equal(a, start_designs(lo, hi, 3, seed=2))
    with pytest.raises(ValueError, match="at least 3 points"):
        exact_eps_grid(2.0, 0.1, 0)


def _rec(key, J, acc):
    return EvalRecord(key, 0, 0, np.zeros(5), J, acc, "ok", True, 0, 0.0, 0.0, None, {}, None)


def _acc_end(key, acc, status, ok=False, violation=1e-10, ruler=True):
    extra = {"max_violation": violation, "ruler_feasible": ruler}
    return EvalRecord(key, 0, 100, np.zeros(5), 20.0, acc, status, ok, extra=extra)


def test_an_acc_end_declared_infeasible_at_a_feasible_point_bounds_the_grid():
    infeasible = "Infeasible_Problem_Detected"
    recs = [
        _acc_end("a", 0.007, infeasible),
        _acc_end("b", 0.005, infeasible, violation=10 * FEASIBLE_STOP_VIOLATION),
        _acc_end("c", 0.004, infeasible, ruler=False),
        _acc_end("d", 0.003, "Maximum_Iterations_Exceeded"),
        _acc_end("e", 0.006, infeasible),
    ]
    stop = _feasible_stop(recs)
    assert stop is not None and stop.key == "e"  # least acc_max among the flyable ones
    assert not stop.success  # it bounds the grid; it is no point of the front
    assert _feasible_stop(recs[1:4]) is None
    assert _feasible_stop([_acc_end("s", 0.001, "Solve_Succeeded", ok=True)]) is None


def test_nadir_path_halves_the_bound_down_to_the_nadir():
    path = nadir_path(0.041, 0.00165)
    assert path == pytest.approx([0.0205, 0.01025, 0.005125, 0.0025625])
    assert 0.5 * path[-1] <= 0.00165 < path[-1]  # the last step at most a halving
    assert nadir_path(0.003, 0.00165) == ()  # one halving away: straight to the nadir
    assert nadir_path(None, 0.00165) == () and nadir_path(0.001, 0.00165) == ()


def test_front_gap_finds_dominating_designs_and_zero_on_itself():
    exact = [_rec(f"e{i}", J, a) for i, (J, a) in enumerate([(1, 3), (2, 2), (3, 1)])]
    assert front_gap(exact, exact).igd == pytest.approx(0.0)
    other = [_rec("n0", 1.5, 3.5), _rec("n1", 1.9, 1.9)]  # n1 dominates (2, 2)
    gap = front_gap(other, exact)
    assert gap.dominating == ("n1",)
    assert gap.igd > 0.0


@pytest.fixture(scope="module")
def weighted(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "weighted"
    s = run_study(tiny, "weighted-sweep", out, workers=1, plots=False, points=9)
    with RunStore.open(out) as st_:
        recs = {r.key: r for r in st_.records()}
    return s, recs


def test_weighted_sweep_is_normalized_by_the_anchors(weighted):
    s, recs = weighted
    assert set(ANCHOR_KEYS) <= set(recs)
    a = s["anchors"]
    assert a["J_utopia"] < a["J_nadir"] and a["acc_utopia"] < a["acc_nadir"]
    pts = [recs[f"w-{i:04d}"] for i in range(9)]
    assert all(r.success for r in pts)
    J = np.array([r.J for r in pts])  # w from 1 down to 1e-3
    acc = np.array([r.acc_max for r in pts])
    # The weight trades: J grows and acc_max falls as w goes down (1 % ruler noise).  The
    # ends are left out: measured, the w = 1 solve is a local optimum (w = 0.875 has lower
    # J and acc_max) and at w = 1e-3 the acceleration (0.02 m/s^2) is set between the
    # collocation points.  With J_ref = 1e4 every w < 0.99 gave the acc end.
    inner_J, inner_acc = J[1:-1], acc[1:-1]
    assert np.all(np.diff(inner_J) > -0.01 * inner_J[:-1])
    assert np.all(np.diff(inner_acc) < 0.01 * inner_acc[:-1])
    F = np.column_stack([J, acc])
    distinct = np.unique(np.round(F[pareto_mask(F)], 3), axis=0)
    assert len(distinct) >= 6
    assert acc[-2] < 0.1 * acc[1]  # the weight spans the front, not only w > 0.99


@pytest.fixture(scope="module")
def exact(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "exact"
    s = run_study(tiny, "exact", out, workers=1, plots=False, points=6)
    with RunStore.open(out) as st_:
        recs = st_.records()
    return out, s, recs


def test_exact_front_is_solved_in_the_box_and_non_dominated(exact, tiny):
    out, s, recs = exact
    # the 2 ends, 4 eps points and the nadir (min J at acc <= 1.02 acc_min)
    assert s["method"] == "exact" and s["evaluations_total"] == 7 and s["failed"] == 0
    # the two ends are at most weakly optimal (J is free at the acc end, the J end ties
    # with the first eps point); the eps points trade
    assert s["n_pareto"] >= 4
    eps_pts = sorted((r for r in recs if r.key.startswith("eps-")), key=lambda r: r.key)
    assert all(r.success for r in eps_pts)
    assert np.all(np.diff([r.J for r in eps_pts]) > 0)
    assert np.all(np.diff([r.acc_max for r in eps_pts]) < 0)
    settings = json.loads((out / "settings.json").read_text())
    lo, hi = np.array(settings["box_lower"]), np.array(settings["box_upper"])
    for r in recs:
        d = np.asarray(r.x[:4])
        assert np.all(d >= lo - 1e-9) and np.all(d <= hi + 1e-9), r.key
        eps = (r.extra or {}).get("eps")
        acc_min = min(q.acc_max for q in recs if q.success)
        if eps is not None and eps > 5 * acc_min:
            # the bound holds on the ruler (near the least acceleration, 0.008 m/s^2 here,
            # the acceleration between the collocation points is of the bound's size)
            assert r.acc_max <= eps * 1.02 + 1e-9, r.key
    assert s["front_acc_max_at_start"] <= 1


def test_a_killed_exact_run_resumes_its_chains_to_the_same_front(exact, tmp_path):
    """A run killed mid-continuation keeps the records that completed (each committed as
    it came); on resume the chains go on from the stored steps, as warm as before: the
    same records, and only the lost ones solved again."""
    import shutil
    import sqlite3

    out, _, recs = exact
    cut = tmp_path / "killed"
    shutil.copytree(out, cut)
    lost = 3  # the last records to complete: what a kill at that moment leaves undone
    with sqlite3.connect(cut / "evaluations.sqlite") as db:
        keys = [k for (k,) in db.execute("SELECT key FROM evaluations ORDER BY wall_at")]
        db.executemany("DELETE FROM evaluations WHERE key = ?", [(k,) for k in keys[-lost:]])
        db.execute("UPDATE meta SET value = '0' WHERE name = 'finished'")
    s = resume_study(cut, workers=1, plots=False)
    assert s["evaluations_new"] == lost and s["evaluations_total"] == len(recs)
    with RunStore.open(cut) as st_:
        again = {r.key: (r.J, r.acc_max, r.iterations, r.warm_key) for r in st_.records()}
    assert again == {r.key: (r.J, r.acc_max, r.iterations, r.warm_key) for r in recs}


def test_exact_ends_beat_the_fixed_design_ends(exact, weighted):
    """The exact front optimizes the design too: its least J and least acc_max are at
    most those of the trimmed approach's anchors (single-objective optima over a subset
    of its decision variables; 2 % for the ruler)."""
    _, _, recs = exact
    E = np.array([r.objectives for r in recs if r.success])
    _, wrecs = weighted
    assert E[:, 0].min() <= wrecs["anchor-J"].J * 1.02
    assert E[:, 1].min() <= wrecs["anchor-acc"].acc_max * 1.02


def _non_dominated(E: np.ndarray) -> np.ndarray:
    """The rows of ``E`` (minimized objectives) that no other row dominates."""
    keep = [not np.any(np.all(E <= e, axis=1) & np.any(E < e, axis=1)) for e in E]
    return E[keep]


def _igd(F: np.ndarray, E: np.ndarray) -> float:
    """IGD written out: the mean over the exact front's non-dominated points of the
    distance to the nearest point of ``F``, both scaled by the front's min and range."""
    E = _non_dominated(E)
    lo, span = E.min(axis=0), np.ptp(E, axis=0)
    e, f = (E - lo) / span, (F - lo) / span
    return float(np.mean([np.min(np.hypot(*(f - x).T)) for x in e]))


@pytest.fixture(scope="module")
def nsga2_exact(tiny, tmp_path_factory):
    """``ocp-nsga2`` with its exact front, in one process: its folder and summary."""
    out = tmp_path_factory.mktemp("runs") / "nsga2"
    s = run_study(
        tiny, "ocp-nsga2", out, workers=1, pop=4, generations=1, points=4, exact_front=True
    )
    return out, s


def test_pareto_measures_itself_against_the_exact_front(nsga2_exact):
    """``ocp-nsga2`` with ``exact_front``: RUN/exact is a finished exact run, the summary
    gives the gap to it, and the front figure is drawn.  The gap is the IGD written out
    from both stores; on known fronts :func:`front_gap` gives 0 (the exact front itself)
    and the shift (the front moved by 1 % of its J range).  The run's IGD is positive
    (one generation of 4 designs plus the fixed-design anchors does not reach a front
    that optimizes the design too; measured 0.27) and at most that of its anchors alone
    (more evaluations never move the nearest point away)."""
    out, s = nsga2_exact
    assert s["exact_run_dir"] == str(out / "exact")
    with RunStore.open(out / "exact") as ex:
        assert ex.finished and len(ex.records()) == 4 + 1  # the nadir solve beside
        exact_recs = ex.records()
    with RunStore.open(out) as st_:
        recs = [r for r in st_.records() if r.success]
    E = np.array([r.objectives for r in exact_recs if r.success])
    F = np.array([r.objectives for r in recs])
    assert len(recs) == s["evaluations_total"] == 3 + 4 and len(E) == 5
    assert s["igd_to_exact"] == pytest.approx(_igd(F, E), rel=1e-9)
    anchors = np.array([r.objectives for r in recs if r.key in ANCHOR_KEYS])
    assert 0.0 < s["igd_to_exact"] <= _igd(anchors, E) * (1 + 1e-12)
    P = _non_dominated(E)
    dominating = [
        r.key
        for r, f in zip(recs, F, strict=True)
        if np.any(np.all(f <= P, axis=1) & np.any(f < P, axis=1))
    ]
    assert s["dominating_exact"] == dominating
    # known answers on the real exact front: 0 to itself, and a shift of 1 % of its J
    # range where every point's nearest shifted point is its own (spacing above 2 %)
    assert front_gap(exact_recs, exact_recs).igd == pytest.approx(0.0, abs=1e-12)
    p = (P - P.min(axis=0)) / np.ptp(P, axis=0)
    spacing = np.hypot(*(p[:, None, :] - p[None, :, :]).T)
    assert len(P) >= 3 and np.min(spacing[~np.eye(len(P), dtype=bool)]) > 0.02
    dJ = 0.01 * np.ptp(P[:, 0])
    shifted = [_rec(f"s{i}", J + dJ, a) for i, (J, a) in enumerate(P)]
    assert front_gap(shifted, exact_recs).igd == pytest.approx(0.01, rel=1e-9)
    assert (out / "front.png").stat().st_size > 0
    assert json.loads((out / "summary.json").read_text()) == s


def _objectives(folder) -> dict[str, tuple[float, float]]:
    with RunStore.open(folder, read_only=True) as st_:
        return {r.key: (r.J, r.acc_max) for r in st_.records()}


def test_pareto_on_workers_shares_them_with_its_exact_front(tiny, nsga2_exact, tmp_path):
    """With two workers the exact front runs on the NSGA-II run's own pool while the main
    process writes that run's solutions and figures: the same evaluations as in one
    process, every file written, the front drawn beside the exact front."""
    one, _ = nsga2_exact
    kw = {"pop": 4, "generations": 1, "points": 4, "exact_front": True}
    s = run_study(tiny, "ocp-nsga2", tmp_path / "two", workers=2, **kw)
    for sub in ("", "exact"):
        assert _objectives(tmp_path / "two" / sub) == _objectives(one / sub)
    # the exact front's trajectories, written on the workers, are the one process's
    one_files = sorted((one / "exact" / "pareto").iterdir())
    assert len(one_files) >= 4
    for f in one_files:
        assert (tmp_path / "two" / "exact" / "pareto" / f.name).read_bytes() == f.read_bytes()
    two = tmp_path / "two"
    for name in ("front.png", "parallel.png", "hypervolume.png", "solution.csv", "pareto"):
        assert (two / name).exists(), name
    assert (two / "exact" / "front.png").exists() and (two / "exact" / "summary.json").exists()
    assert s["exact_run_dir"] == str(two / "exact") and s["igd_to_exact"] > 0.0
