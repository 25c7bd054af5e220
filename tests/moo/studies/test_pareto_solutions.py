"""A Pareto run writes the optimal trajectories of its front; JSBSim replays them all."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from moo.studies.pareto_solutions import knee_index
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
