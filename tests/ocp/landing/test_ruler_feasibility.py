"""One feasibility rule on the ruler for every method: the landing OCP's path constraints
(altitude floor, angle of attack, airspeed, Mach, attitude, power) checked on the 0.05 s
grid for OCP plans as for GA designs, with the same normalization and tolerance."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

from moo.evaluations.run_store import EvalRecord
from moo.evaluations.simulated import FixedControlEvaluator
from moo.evaluations.tasks import EvalTask, ProblemSpec
from moo.studies.compare import ruler_feasible
from ocp.landing.config import ocp_config
from ocp.landing.design import design_box_from_config
from ocp.landing.objective import Objective
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.ruler import (
    PATH_TERMS,
    RULER_FEASIBILITY_TOL,
    FineGrid,
    path_violations,
)
from ocp.landing.solution import make_solution
from ocp.scenario import scenario_from_dict
from tests.conftest import TINY

BOUNDS = dict(h_floor=15.0, alpha_range=(-0.1, 0.2), V_range=(55.0, 110.0), mach_range=(0.1, 0.4))


def _flight(n: int = 5, **change: np.ndarray) -> dict[str, np.ndarray]:
    base = dict(
        h=np.full(n, 100.0),
        alpha=np.full(n, 0.05),
        V=np.full(n, 70.0),
        mach=np.full(n, 0.2),
        theta=np.zeros(n),
        q=np.zeros(n),
        power=np.full(n, 0.5),
    )
    return {**base, **change}


def test_path_violations_known_answers():
    ok = path_violations(**_flight(), **BOUNDS)
    assert set(ok) == set(PATH_TERMS) and all(v == 0.0 for v in ok.values())
    h = np.array([100.0, 50.0, 10.0, 30.0, 100.0])  # 5 m below the 15 m floor
    assert path_violations(**_flight(h=h), **BOUNDS)["altitude"] == pytest.approx(0.5)
    a = np.array([0.05, 0.22, 0.05, -0.13, 0.0])  # 0.03 rad below the lower bound
    assert path_violations(**_flight(alpha=a), **BOUNDS)["alpha"] == pytest.approx(3.0)
    V = np.array([70.0, 110.2, 70.0, 54.9, 70.0])
    assert path_violations(**_flight(V=V), **BOUNDS)["airspeed"] == pytest.approx(0.2)
    q = np.array([0.0, 1.005, 0.0, 0.0, 0.0])
    assert path_violations(**_flight(q=q), **BOUNDS)["attitude"] == pytest.approx(0.5)
    p = np.array([0.5, 0.5, -0.002, 0.5, 0.5])
    assert path_violations(**_flight(power=p), **BOUNDS)["power"] == pytest.approx(0.2)
    bad = path_violations(**_flight(mach=np.array([0.2, np.nan, 0.2, 0.2, 0.2])), **BOUNDS)
    assert bad["mach"] == pytest.approx(1000.0)


@pytest.fixture(scope="module")
def paper():
    sc = scenario_from_dict(tomllib.loads(TINY))
    cfg = ocp_config(sc)
    cfg = dataclasses.replace(cfg, options=dataclasses.replace(cfg.options, entry="paper"))
    return sc, cfg, build_landing_ocp(sc, config=cfg)


def test_ocp_plan_and_ga_design_meet_the_same_rule(paper):
    """The paper's design flown with held controls by the GA methods' ruler and the OCP
    plan holding the same controls flown by the OCP methods' ruler: the same violations
    (held controls stall in the microburst: alpha and airspeed leave their bounds), and
    with the altitude floor raised 20 m above the lowest point flown the same known
    altitude term (2 scales of 10 m)."""
    sc, cfg, setup = paper
    tr = setup.flight.trim
    design = (tr.alpha + np.radians(0.5), tr.mach + 0.01, tr.theta + np.radians(0.5), tr.delta_e)
    box = design_box_from_config(sc.raw.get("design"))
    ev = FixedControlEvaluator(ProblemSpec("fixed-control", dict(sc.raw), sc.source, box))
    task = EvalTask("d", 0, 0, np.array(design))
    ga = ev.evaluate_batch([task], ruler=True)[0]
    # on the GA's own step the paper's evaluator does not see the path constraints
    assert ev.evaluate_batch([task], ruler=False)[0].success
    p = setup.params(design, objective=Objective.j_only())
    solved = setup.ocp.solve(p)
    x0 = np.concatenate([p[:7], [design[3], tr.throttle]])
    held = dataclasses.replace(
        solved, x_nodes=np.vstack([x0, solved.x_nodes[1:]]), u_nodes=np.zeros_like(solved.u_nodes)
    )
    m = FineGrid(setup.ocp).measure(make_solution(setup.ocp, held))
    assert not m.feasible and not ga.success and ga.status.startswith("path: ")
    assert ga.extra["ruler_feasible"] is False
    nonzero = {k: v for k, v in m.violations.items() if v > 0}
    assert {"alpha", "airspeed"} <= set(nonzero)
    assert set(nonzero) == set(ga.extra["ruler_violations"])
    for k, v in nonzero.items():
        assert ga.extra["ruler_violations"][k] == pytest.approx(v, rel=1e-6), k
    # raise the floor on both rulers
    floor = float(np.min(m.trajectory["h"])) + 20.0
    opts = dataclasses.replace(cfg.options, h_floor=floor)
    high = build_landing_ocp(sc, config=dataclasses.replace(cfg, options=opts))
    v_ocp = FineGrid(high.ocp).violations(m.trajectory)
    ruler = ev.landing(True)
    ruler.options = dataclasses.replace(ruler.options, h_floor=floor)
    ga2 = ev.evaluate_batch([task], ruler=True)[0]
    assert v_ocp["altitude"] == pytest.approx(2.0, abs=1e-6)
    assert ga2.extra["ruler_violations"]["altitude"] == pytest.approx(2.0, abs=1e-6)
    assert m.violations["altitude"] == 0.0 and sum(v_ocp.values()) > RULER_FEASIBILITY_TOL


def test_the_comparison_counts_the_ruler_rule():
    def rec(extra: dict) -> EvalRecord:
        return EvalRecord("k", 0, 0, np.zeros(5), 1.0, 1.0, "ok", True, extra=extra)

    assert not ruler_feasible(rec({"ruler_feasible": False})).success
    assert ruler_feasible(rec({"ruler_feasible": True})).success
    assert ruler_feasible(rec({})).success  # written before the rule: as it is
    failed = dataclasses.replace(rec({"ruler_feasible": True}), success=False)
    assert not ruler_feasible(failed).success
