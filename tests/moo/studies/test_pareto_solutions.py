"""A Pareto run writes the optimal trajectories of its front; JSBSim replays them all."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from moo.studies.pareto_solutions import front_sample, knee_index
from moo.studies.runs import run_study
from ocp.model.trajectory import Trajectory
from ocp.scenario import load_scenario
from tests.conftest import TINY


def test_knee_of_a_front():
    # Five points of a front, not in J order.  Ranks (0 .. 1 per objective) put the knee at
    # the middle point (J = 50: rank distance 0.71 against 0.79 and 1.0 for the others),
    # which is unique; the raw objectives would pick (1, 5), single argsorts row 0 or 4.
    F = np.array([[100.0, 0.5], [0.1, 9.0], [1000.0, 0.1], [50.0, 4.0], [1.0, 5.0]])
    assert knee_index(F) == 3
    order = np.array([4, 2, 0, 3, 1])
    assert knee_index(F[order]) == int(np.flatnonzero(order == 3)[0])


def test_pareto_run_writes_front_trajectories_and_validates(tmp_path):
    from moo.studies.validate import validate_run

    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    out = tmp_path / "run"
    s = run_study(
        load_scenario(path), "ocp-nsga2", out, workers=1, plots=False, pop=6, generations=2, seed=3
    )
    files = sorted((out / "pareto").glob("*.csv"))
    assert len(files) == s["n_pareto"] >= 1
    keys = [row["key"] for row in csv.DictReader((out / "pareto.csv").open())]
    assert sorted(f.stem for f in files) == sorted(keys)
    # Each trajectory is its evaluation's optimum re-flown on the ruler (0.05 s): its J
    # (recomputed here by ocp.model.objectives, reference elevator the trimmed approach's,
    # as the trimmed entry defines J) and acc_max are the stored objectives.
    from ocp.landing.recipe import flight_setup
    from ocp.model.objectives import objectives

    sc = load_scenario(path)
    de_ref = flight_setup(sc).trim.delta_e
    rows = {r["key"]: r for r in csv.DictReader((out / "pareto.csv").open())}
    for f in files:
        traj = Trajectory.from_csv(f)
        assert traj.t[-1] > 29.0 and np.max(np.diff(traj.t)) <= 0.05 + 1e-9
        o = objectives(traj, sc.objective, delta_e0=de_ref)
        assert o.J == pytest.approx(float(rows[f.stem]["J"]), rel=1e-4)  # CSV: 10 digits
        assert o.acc_max == pytest.approx(float(rows[f.stem]["acc_max"]), rel=1e-6)
    assert (out / "solution.csv").exists()
    result = validate_run(out, all_points=True, plots=False)
    assert len(result.rows) == len(files) + 1
    assert result.chosen.max_dV_mps < 2.0

    # A stored solution that cannot be read is a defect to report, not a design quietly
    # left without its trajectory.
    import sqlite3

    from moo.evaluations.run_store import RunStore
    from moo.studies.pareto_solutions import write_pareto_solutions
    from moo.studies.settings import load_settings, problem_spec

    with sqlite3.connect(out / "evaluations.sqlite") as db:
        db.execute("UPDATE evaluations SET warm = ? WHERE key = ?", (b"not a solution", keys[0]))
    with RunStore.open(out, read_only=True) as st:
        with pytest.raises(RuntimeError, match=f"trajectory of {keys[0]}: error: "):
            write_pareto_solutions(st, problem_spec(load_settings(out)))


def test_front_sample_keeps_the_ends_and_the_knee():
    # A convex front of 1000 points, J from 1e-3 to 1e3, shuffled.
    rng = np.random.default_rng(0)
    J = np.logspace(-3, 3, 1000)
    F = np.column_stack([J, 1.0 / (1.0 + np.log10(J) + 3.0)])[rng.permutation(1000)]
    idx = front_sample(F, 21)
    assert len(idx) in (21, 22) and np.all(np.diff(idx) > 0)
    chosen = set(idx.tolist())
    assert {int(np.argmin(F[:, 0])), int(np.argmax(F[:, 0])), knee_index(F)} <= chosen
    # spread along the front: no gap in J rank wider than two steps of the even spacing
    ranks = np.sort(np.argsort(np.argsort(F[:, 0]))[idx])
    assert np.max(np.diff(ranks)) <= 2 * 999 / 20 + 1
    np.testing.assert_array_equal(front_sample(F[:21], 21), np.arange(21))
    with pytest.raises(ValueError, match="limit: 2"):
        front_sample(F, 2)


def test_a_ga_front_gets_a_bounded_number_of_trajectories(tmp_path, monkeypatch):
    """Past the limit only a spread of the front gets trajectory files; the knee of the
    whole front is still ``solution.csv``; ``pareto.csv`` lists the whole front."""
    import moo.studies.pareto_solutions as ps

    monkeypatch.setattr(ps, "MAX_PARETO_TRAJECTORIES", 3)
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.replace('KW = "15 m/s"', 'KW = "0 m/s"'))  # still air: feasible
    out = tmp_path / "run"
    s = run_study(
        load_scenario(path), "ga-baseline", out, workers=1, plots=False, pop=40, generations=10
    )
    rows = list(csv.DictReader((out / "pareto.csv").open()))
    assert len(rows) == s["n_pareto"] > 3
    files = sorted((out / "pareto").glob("*.csv"))
    assert len(files) in (3, 4)
    F = np.array([[float(r["J"]), float(r["acc_max"])] for r in rows])
    knee = rows[knee_index(F)]["key"]
    assert (out / "solution.csv").read_bytes() == (out / "pareto" / f"{knee}.csv").read_bytes()
