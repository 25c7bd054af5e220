"""Warm starts from a saved solution (``ocp.landing.saved``, ``LandingSetup.solve(warm=)``)
on the tiny analytic scenario (symbolic 737, 30 s, 12 intervals)."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

import ocp
from ocp.landing.saved import SOLUTION_FILE, WarmStartError, load_solution
from ocp.scenario import scenario_from_dict
from ocp.solver.collocation import HermiteSimpson
from tests.conftest import TINY


@pytest.fixture(scope="module")
def tiny():
    return scenario_from_dict(tomllib.loads(TINY), "tiny")


@pytest.fixture(scope="module")
def solved(tiny, tmp_path_factory):
    setup = ocp.build_landing_ocp(tiny)
    cold = setup.solve()
    folder = tmp_path_factory.mktemp("run")
    cold.save(folder)
    return setup, cold, folder


def test_warm_from_a_saved_solution_converges_at_once_to_the_same_J(solved):
    setup, cold, folder = solved
    assert cold.success and cold.iterations >= 20 and cold.warm is None
    for source in (folder, folder / SOLUTION_FILE, str(folder), cold, cold.result):
        warm = setup.solve(warm=source)
        assert warm.success, warm.status
        assert warm.iterations <= 5
        assert warm.J == pytest.approx(cold.J, rel=1e-6, abs=1e-6)
        assert warm.acc_max == pytest.approx(cold.acc_max, rel=1e-6)
        assert warm.warm is not None and warm.warm.abandoned is None
        assert warm.warm.iterations == warm.iterations
    assert setup.solve(warm=folder).warm.to_json() == {
        "from": str(folder),
        "abandoned": None,
        "iterations": setup.solve(warm=folder).iterations,
    }


def test_the_file_holds_what_a_warm_start_needs(solved):
    setup, cold, folder = solved
    saved = load_solution(folder)
    np.testing.assert_array_equal(saved.z, cold.result.z)
    np.testing.assert_array_equal(saved.lam_g, cold.result.lam_g)
    np.testing.assert_array_equal(saved.lam_x, cold.result.lam_x)
    np.testing.assert_array_equal(saved.params, cold.result.params)
    assert saved.param_names == setup.ocp.param_names
    assert saved.describe() == setup.ocp.transcription.describe() == "hermite-simpson(N=12)"
    assert saved.J == cold.J and saved.status == cold.status


def test_an_abandoned_warm_start_is_solved_cold_and_reported(solved):
    setup, cold, folder = solved
    calm = setup.params(wind_scale=0.0)  # another wind: one iteration cannot converge
    sol = setup.solve(calm, warm=folder, warm_max_iter=1)
    assert sol.success and sol.warm is not None
    assert sol.warm.abandoned == "iteration limit" and sol.warm.iterations == 1
    assert sol.J == pytest.approx(setup.solve(calm).J, rel=1e-6)


def test_another_mesh_or_a_foreign_file_is_one_clear_error(solved, tiny, tmp_path):
    setup, cold, folder = solved
    other = ocp.build_landing_ocp(tiny, flight=setup.flight, transcription=HermiteSimpson(10))
    with pytest.raises(WarmStartError, match=r"hermite-simpson\(N=12\).*hermite-simpson\(N=10\)"):
        other.solve(warm=folder)
    with pytest.raises(WarmStartError, match="another problem"):
        other.solve(warm=cold)
    # on the saved transcription the start fits again
    again = ocp.build_landing_ocp(
        tiny, flight=setup.flight, transcription=load_solution(folder).transcription
    )
    assert again.solve(warm=folder).iterations <= 5
    with pytest.raises(WarmStartError, match="no such file"):
        setup.solve(warm=tmp_path / "missing")
    with pytest.raises(WarmStartError, match="not a run folder"):
        setup.solve(warm=tmp_path)
    (tmp_path / "x.npz").write_bytes(b"not numpy")
    with pytest.raises(WarmStartError, match="not a solution file"):
        setup.solve(warm=tmp_path / "x.npz")
    np.savez(tmp_path / "y.npz", z=np.zeros(3))
    with pytest.raises(WarmStartError, match="not a solution file"):
        setup.solve(warm=tmp_path / "y.npz")
