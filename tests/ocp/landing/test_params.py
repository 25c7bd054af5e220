"""The NLP parameters by name (LandingParams, RobustParams, NMPCParams) and the one
Objective behind every public spelling of the objective."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from moo.evaluations.atlas import parse_objective
from moo.evaluations.tasks import ProblemSpec
from ocp.config import ConfigError
from ocp.guidance.nmpc import NMPCParams
from ocp.guidance.robust_plan import ROBUST_PARAM_NAMES, RobustParams
from ocp.landing.config import ocp_config
from ocp.landing.design import DEFAULT_DESIGN_BOX
from ocp.landing.objective import EPS_OFF, Objective
from ocp.landing.problem import PARAM_NAMES, LandingParams
from ocp.scenario import scenario_from_dict

WIND = ("KW", "X1", "XL")


def _params() -> LandingParams:
    """Every field a distinct value, none at a default."""
    return LandingParams(
        x0=(-3000.0, 310.0, 68.0, -3.5, 0.04, 0.001, 0.42),
        delta_e0=-0.07,
        throttle0=0.43,
        wind_scale=0.8,
        objective=Objective.bound(2.5),
        a0=0.052,
        J_ref=1.5e4,
        acc_ref=1.7,
        design=(0.09, 0.2, 0.035, -0.06),
        acc_scale=0.93,
        entry_gamma=-0.051,
        wind={"KW": 15.0, "X1": 800.0, "XL": 3000.0},
    )


# Where every field lives in the NLP's vector: written out here, not derived from the
# code, so that a change of the layout fails this test.
SLOTS = {
    "x0": list(range(7)),
    "delta_e0": [7],
    "throttle0": [8],
    "wind_scale": [9],
    "w": [10],
    "eps": [11],
    "a0": [12],
    "J_ref": [13],
    "acc_ref": [14],
    "design": [15, 16, 17, 18],
    "acc_scale": [19],
    "entry_gamma": [20],
    "KW": [21],
    "X1": [22],
    "XL": [23],
}


def test_pack_then_unpack_round_trips_every_field() -> None:
    lp = _params()
    p = lp.pack(WIND)
    assert p.shape == (len(PARAM_NAMES) + len(WIND),) == (24,)
    back = LandingParams.unpack(p, WIND)
    assert back == lp
    for name in ("x0", "design", "wind", "objective"):
        assert getattr(back, name) == getattr(lp, name)
    # no bound, an acc-only weight: the other objectives round-trip too
    for objective in (Objective.j_only(), Objective.acc_only(), Objective.weighted(0.3)):
        q = replace(lp, objective=objective)
        assert LandingParams.unpack(q.pack(WIND), WIND) == q
    # without wind parameters the vector is PARAM_NAMES alone
    calm = replace(lp, wind={})
    assert LandingParams.unpack(calm.pack(), ()) == calm and calm.pack().size == 21


def _changed(lp: LandingParams) -> dict[str, LandingParams]:
    """One variant per slot owner, each changing one thing."""
    out = {
        "delta_e0": replace(lp, delta_e0=lp.delta_e0 + 0.01),
        "throttle0": replace(lp, throttle0=lp.throttle0 + 0.1),
        "wind_scale": replace(lp, wind_scale=0.3),
        "w": replace(lp, objective=Objective(0.4, lp.objective.eps)),
        "eps": replace(lp, objective=Objective.bound(1.1)),
        "a0": replace(lp, a0=0.06),
        "J_ref": replace(lp, J_ref=2e4),
        "acc_ref": replace(lp, acc_ref=2.0),
        "acc_scale": replace(lp, acc_scale=0.5),
        "entry_gamma": replace(lp, entry_gamma=-0.06),
    }
    for k in WIND:
        out[k] = replace(lp, wind={**lp.wind, k: lp.wind[k] + 1.0})
    return out


def test_each_field_changes_the_vector_at_exactly_its_slots() -> None:
    lp = _params()
    p = lp.pack(WIND)
    for name, other in _changed(lp).items():
        q = other.pack(WIND)
        assert np.flatnonzero(q != p).tolist() == SLOTS[name], name
    for i in range(7):
        x0 = list(lp.x0)
        x0[i] += 1.0
        q = replace(lp, x0=tuple(x0)).pack(WIND)
        assert np.flatnonzero(q != p).tolist() == [SLOTS["x0"][i]]
    for i in range(4):
        d = list(lp.design)
        d[i] += 0.01
        q = replace(lp, design=tuple(d)).pack(WIND)
        assert np.flatnonzero(q != p).tolist() == [SLOTS["design"][i]]
    # the names the NLP builds its functions from sit at the same slots
    names = (*PARAM_NAMES, *WIND)
    assert [names[i] for i in SLOTS["w"] + SLOTS["eps"] + SLOTS["a0"]] == ["w", "eps", "a0"]
    assert [names[i] for i in SLOTS["design"]] == [n for n in names if n.startswith("design_")]
    # off means the NLP's never-binding bound
    assert replace(lp, objective=Objective.j_only()).pack(WIND)[SLOTS["eps"][0]] == EPS_OFF


def test_packing_refuses_wind_values_of_another_model() -> None:
    lp = _params()
    with pytest.raises(ValueError, match="wind parameters"):
        lp.pack(("KW", "X1"))
    with pytest.raises(ValueError, match="entries"):
        LandingParams.unpack(lp.pack(WIND), ())
    with pytest.raises(ValueError, match="acc_scale"):
        replace(lp, acc_scale=0.0)


def test_robust_and_nmpc_parameters_round_trip_at_their_slots() -> None:
    rp = RobustParams((1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0), -0.05, 0.4, 0.6, 0.05, 1e4, 1.0)
    v = rp.pack()
    assert RobustParams.unpack(v) == rp and v.size == len(ROBUST_PARAM_NAMES) == 13
    assert v[[7, 8, 9, 10]].tolist() == [-0.05, 0.4, 0.6, 0.05]
    assert np.flatnonzero(replace(rp, w=0.1).pack() != v).tolist() == [9]
    # the robust plan and the NMPC name the start as the landing OCP does
    assert ROBUST_PARAM_NAMES[:9] == PARAM_NAMES[:9]
    nm = NMPCParams(rp.x0, -0.05, 0.4, Wx0=-8.0, Wh0=1.0, dWx_dx=0.01, dWh_dx=-0.02, x_ref=50.0)
    u = nm.pack()
    assert NMPCParams.unpack(u) == nm and u.size == 14
    assert u[9:].tolist() == [-8.0, 1.0, 0.01, -0.02, 50.0]
    assert np.flatnonzero(replace(nm, Wx0=3.0).pack() != u).tolist() == [9]
    np.testing.assert_array_equal(nm.start, v[:9])


def test_every_spelling_of_the_objective_maps_to_one_objective() -> None:
    # the scenario's [ocp] mode (a TOML key)
    def mode(table: dict) -> Objective:
        return ocp_config(scenario_from_dict({"ocp": table})).objective

    assert mode({}) == Objective.j_only() == Objective(1.0, None)
    assert mode({"mode": "acc"}) == Objective.acc_only() == Objective(0.0, None)
    assert mode({"mode": "weighted", "w": 0.3}) == Objective.weighted(0.3)
    assert mode({"mode": "weighted"}) == Objective.weighted(0.5)  # the default w
    assert mode({"mode": "epsilon", "eps": 2.5}) == Objective.bound(2.5) == Objective(1.0, 2.5)
    with pytest.raises(ConfigError, match="ocp.mode"):
        mode({"mode": "energy"})
    # the atlas's --objective
    assert parse_objective("J") == Objective.j_only()
    assert parse_objective(" acc_max ") == Objective.acc_only()
    assert parse_objective("eps=2.5") == Objective.bound(2.5)
    for bad, msg in (
        ("eps=-1", "eps must be a positive number"),
        ("eps=x", "eps must be a positive number"),
        ("eps=inf", "eps must be a positive number"),
        ("energy", "allowed J, acc_max or eps=VALUE"),
    ):
        with pytest.raises(ConfigError, match=msg) as info:
            parse_objective(bad)
        assert "\n" not in str(info.value)
    # the NSGA-II fifth design variable
    x = np.array([0.1, 0.2, 0.03, -0.05, 0.7])
    spec = ProblemSpec("ocp", {}, "", DEFAULT_DESIGN_BOX, fifth="w")
    assert spec.objective_of(x) == Objective.weighted(0.7) and spec.names[-1] == "w"
    spec = replace(spec, fifth="eps")
    assert spec.objective_of(x) == Objective.bound(0.7) and spec.names[-1] == "eps"
    with pytest.raises(ValueError, match="fifth"):
        ProblemSpec("ocp", {}, "", DEFAULT_DESIGN_BOX, fifth="J")  # type: ignore[arg-type]


def test_objective_values_are_checked_and_normalized() -> None:
    assert Objective.weighted(1.0) == Objective.j_only()  # w = 1 without a bound: J only
    assert Objective.bound(EPS_OFF) == Objective.j_only()  # a bound that never binds
    assert Objective.bound(1.0).bounds_acceleration and Objective.acc_only().bounds_acceleration
    assert not Objective.j_only().bounds_acceleration
    assert Objective.j_only().eps_value == EPS_OFF and Objective.bound(0.8).eps_value == 0.8
    with pytest.raises(ValueError, match="outside"):
        Objective.weighted(1.5)
    with pytest.raises(ValueError, match="positive"):
        Objective.bound(0.0)
    # what a stored evaluation records ("w", "eps") reads back as the same objective
    for o in (Objective.weighted(0.25), Objective.bound(1.3), Objective.j_only()):
        stored = json.loads(json.dumps({"w": o.w, "eps": o.eps}))
        assert Objective(stored["w"], stored["eps"]) == o


@pytest.mark.slow
def test_default_solve_gives_the_recorded_J_and_acc_max(tmp_path, capsys) -> None:
    """The default scenario's ``landing-opt solve --json``: J and acc_max equal the
    reference values to 1e-6 relative (naming the parameters moves no optimum)."""
    from moo.cli.app import main

    assert main(["solve", "--out", str(tmp_path / "run"), "--json", "--no-plots"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["status"] == "Solve_Succeeded"
    assert out["J"] == pytest.approx(8.930705624060112, rel=1e-6)
    assert out["acc_max"] == pytest.approx(1.979754486439573, rel=1e-6)
