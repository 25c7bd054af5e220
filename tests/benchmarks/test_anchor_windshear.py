"""The plain-CasADi windshear anchor (benchmarks/anchor_windshear.py) is the NLP that
landing-opt builds for the same problem, and its stage-ordered twin
(benchmarks/fatrop_windshear.py) has the same optimum; no timing is asserted."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from ocp.examples.abort_landing import build_nlp, initial_guess

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name: str):
    if str(BENCH) not in sys.path:
        sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def project():
    nlp = build_nlp(12, "radau")
    return nlp, nlp.solve(np.array([1.0]), initial_guess())


def test_anchor_is_the_project_nlp(project):
    aw = _load("anchor_windshear")
    nlp, res = project
    a = aw.build(12)
    assert (a["n_w"], a["n_g"]) == (nlp.n_z, nlp.n_g)
    np.testing.assert_allclose(a["args"]["x0"], nlp.pack_guess(initial_guess()), atol=1e-12)
    np.testing.assert_array_equal(a["args"]["lbx"], nlp._lbz)
    np.testing.assert_array_equal(a["args"]["ubx"], nlp._ubz)
    r = aw.solve(a)
    assert r["status"] == res.status == "Solve_Succeeded"
    assert r["iterations"] == res.iterations
    assert r["h_min_ft"] == pytest.approx(float(res.v[0]), abs=1e-6)


def test_stage_ordered_twin_has_the_same_optimum(project):
    fw = _load("fatrop_windshear")
    _, res = project
    st = fw.stage_nlp(12)
    for name, solver in fw.solvers(st).items():
        sol = solver(**st["args"])
        assert solver.stats()["success"], name
        h = float(sol["x"][-1]) * fw.aw.V_SCALE
        assert h == pytest.approx(float(res.v[0]), abs=1e-3), name
