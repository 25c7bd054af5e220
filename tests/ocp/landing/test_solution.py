"""The solution's convenience methods (``LandingSolution.resimulate`` and ``.plot``) and
the top-level entry points ``ocp.load_scenario`` / ``ocp.build_landing_ocp``, on the tiny
analytic scenario (symbolic 737, 30 s, 12 intervals)."""

from __future__ import annotations

import dataclasses
import pickle
import tomllib

import pytest

import ocp
from ocp.landing.solution import resimulate
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY


@pytest.fixture(scope="module")
def solved():
    setup = ocp.build_landing_ocp(scenario_from_dict(tomllib.loads(TINY), "tiny"))
    return setup, setup.solve()


def test_top_level_entry_points():
    assert ocp.build_landing_ocp.__module__ == "ocp.landing.recipe"
    assert ocp.load_scenario().approach.airspeed > 0
    assert {"build_landing_ocp", "load_scenario", "LandingSolution"} <= set(ocp.__all__)


def test_resimulate_method_is_the_function(solved):
    setup, sol = solved
    assert sol.success, sol.status
    by_method = sol.resimulate()
    by_function = resimulate(setup.ocp, sol)
    assert by_method.max_dh_m == pytest.approx(by_function.max_dh_m, rel=1e-9, abs=1e-12)
    assert by_method.max_dV_mps == pytest.approx(by_function.max_dV_mps, rel=1e-9, abs=1e-12)
    assert by_method.max_dh_m < 1.0


def test_plot_writes_the_figure(solved, tmp_path):
    _, sol = solved
    path = sol.plot(tmp_path / "approach.png", title="tiny")
    assert path.exists() and path.stat().st_size > 10_000


def test_a_solution_without_its_setup_says_what_to_do(solved):
    setup, sol = solved
    for bare in (pickle.loads(pickle.dumps(sol)), dataclasses.replace(sol)):
        assert bare.J == sol.J
        with pytest.raises(ValueError, match="resimulate\\(ocp, solution\\)"):
            bare.resimulate()
        assert bare.resimulate(setup.ocp).max_dh_m == pytest.approx(sol.resimulate().max_dh_m)
