"""The solution's convenience methods (``LandingSolution.resimulate`` and ``.plot``) and
the top-level entry points ``ocp.load_scenario`` / ``ocp.build_landing_ocp``, on the tiny
analytic scenario (symbolic 737, 30 s, 12 intervals)."""

from __future__ import annotations

import dataclasses
import pickle
import tomllib

import numpy as np
import pytest

import ocp
from ocp.landing.solution import control_history, resimulate
from ocp.model.simulate import ControlHistory
from ocp.scenario import scenario_from_dict
from ocp.validate.replay import plan_controls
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


def test_control_history_reproduces_the_collocated_controls(solved):
    """The one NLP-result-to-controls conversion passes through the controls of the solved
    result at its nodes and collocation points, and the replay's history of the plan's
    trajectory (rates recovered from its samples) is the same history."""
    _, sol = solved
    res = sol.result
    hist = control_history(res)
    np.testing.assert_allclose(hist(res.t_nodes), res.x_nodes[:, 7:9], rtol=0.0, atol=1e-10)
    np.testing.assert_allclose(hist(res.t_points), res.x_points[:, 7:9], rtol=0.0, atol=1e-9)
    assert res.t_points.size > res.t_nodes.size  # interior points checked too
    replayed = plan_controls(sol.trajectory, per_interval=10)
    np.testing.assert_allclose(replayed.t, hist.t, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(replayed.u, hist.u, rtol=0.0, atol=1e-9)


def test_from_rates_integrates_linear_rates_exactly():
    """Rates linear in each interval: the history is the exact quadratic integral."""
    t = np.array([0.0, 1.0, 3.0])
    rates = np.array([[0.1, -0.2], [0.3, 0.0], [-0.1, 0.4]])
    c0 = np.array([-0.1, 0.5])
    c1 = c0 + 0.5 * (rates[0] + rates[1]) * 1.0
    c2 = c1 + 0.5 * (rates[1] + rates[2]) * 2.0
    hist = ControlHistory.from_rates(t, np.vstack([c0, c1, c2]), rates, per_interval=4)
    assert hist.t.size == 2 * 4 + 1
    s = 1.5  # inside the second interval, on a sample: 1 + 2 * (1 / 4)
    exact = c1 + rates[1] * (s - 1.0) + (rates[2] - rates[1]) * (s - 1.0) ** 2 / (2 * 2.0)
    np.testing.assert_allclose(hist(s), exact, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(hist(3.0), c2, rtol=0.0, atol=1e-15)
    with pytest.raises(ValueError, match="from_rates"):
        ControlHistory.from_rates(t, np.vstack([c0, c1, c2]), rates[:2])
