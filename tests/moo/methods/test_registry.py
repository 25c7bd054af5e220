"""The methods of a multiobjective run are objects of one registry: what they evaluate,
whether they are seeded, how many evaluations they plan, and an unknown name refused."""

from __future__ import annotations

import pytest

from moo.methods.anchors import ANCHOR_KEYS
from moo.methods.registry import METHOD_REGISTRY, METHODS, method_of
from moo.studies.compare import STOCHASTIC
from moo.studies.settings import make_settings, problem_spec
from ocp.config import ConfigError
from ocp.scenario import load_scenario


@pytest.fixture(scope="module")
def scenario():
    return load_scenario()


def test_every_method_evaluates_its_kind_of_problem(scenario) -> None:
    kinds = {m: problem_spec(make_settings(scenario, m)).kind for m in METHODS}
    assert kinds == {
        "ocp-nsga2": "ocp",
        "eps-sweep": "ocp",
        "weighted-sweep": "ocp",
        "ga-baseline": "fixed-control",
        "ga-kriging": "fixed-control",
        "exact": "exact",
        "ga-control": "ga-control",
    }
    assert problem_spec(make_settings(scenario, "exact")).fifth == "eps"
    assert set(STOCHASTIC) == {"ocp-nsga2", "ga-baseline", "ga-kriging", "ga-control"}


def test_the_planned_evaluations_of_each_method(scenario) -> None:
    kw = dict(pop=8, generations=3, points=5, exact_starts=2)
    n = {m: method_of(m).evaluations(make_settings(scenario, m, **kw)) for m in METHODS}
    s = make_settings(scenario, "ga-kriging", **kw)
    assert n["ocp-nsga2"] == 3 * 8 + len(ANCHOR_KEYS)
    assert n["ga-baseline"] == 3 * 8
    assert n["eps-sweep"] == 5 and n["weighted-sweep"] == 5 + len(ANCHOR_KEYS)
    assert n["exact"] == 2 * 2 + 5 - 2 + 1  # the ends, the eps points, the nadir
    assert n["ga-kriging"] == s.kriging_initial + 3 * s.kriging_infill
    ga = make_settings(scenario, "ga-control")
    assert ga.pop == ga.ga_pop and ga.generations == ga.ga_generations


def test_the_sweeps_run_in_process_and_only_the_ocp_study_has_an_exact_front() -> None:
    assert {m for m, d in METHOD_REGISTRY.items() if d.in_process} == {
        "eps-sweep",
        "weighted-sweep",
    }
    assert [m for m, d in METHOD_REGISTRY.items() if d.exact_front] == ["ocp-nsga2"]
    assert [m for m, d in METHOD_REGISTRY.items() if d.simulated] == [
        "ga-baseline",
        "ga-kriging",
        "ga-control",
    ]


def test_an_unknown_method_is_refused_in_one_line() -> None:
    with pytest.raises(ConfigError, match="method 'nsga3' unknown; allowed ocp-nsga2, "):
        method_of("nsga3")
