"""Bad configuration gives one line naming the key, the value and the allowed range."""

from __future__ import annotations

import json
import math
from dataclasses import fields

import pytest

from moo.studies.runs import RunSettings
from ocp.config import (
    ConfigError,
    Key,
    field_values,
    key_of,
    parse_dataclass,
    parse_table,
    schema_of,
)
from ocp.landing.config import OCPConfig, ocp_config, ocp_schema
from ocp.landing.design import DEFAULT_DESIGN_BOX, DesignBox, design_box_from_config
from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOptions
from ocp.model.aircraft import aircraft_from_toml
from ocp.model.objectives import ObjectiveSpec
from ocp.model.wind import KWMicroburst
from ocp.model.wind_models import MieleWindshear, OsegueraBowles
from ocp.scenario import AeroSpec, ApproachSpec, load_scenario
from ocp.solver.nlp import SolverOptions
from tests.conftest import EXAMPLE_AIRCRAFT


def _write(tmp_path, text: str, name: str = "s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_units_are_converted_to_si():
    v = parse_table(
        {"a": "3 deg", "b": {"value": 140, "unit": "kt"}},
        {"a": Key(0.0, "rad", -1, 1), "b": Key(0.0, "m/s", 0, 200)},
        "t",
    )
    assert v["a"] == pytest.approx(math.radians(3.0))
    assert v["b"] == pytest.approx(140 * 1852 / 3600)


def test_unknown_key_is_named(tmp_path):
    p = _write(tmp_path, "[approach]\nairspeeed = 140\n")
    with pytest.raises(ConfigError) as e:
        load_scenario(p)
    msg = str(e.value)
    assert "approach.airspeeed" in msg and "unknown key" in msg and "airspeed" in msg
    assert "\n" not in msg


def test_wrong_unit_is_named(tmp_path):
    p = _write(tmp_path, '[approach]\nairspeed = "140 deg"\n')
    with pytest.raises(ConfigError, match=r"approach\.airspeed: wrong unit 'deg'"):
        load_scenario(p)


def test_out_of_range_names_value_and_range(tmp_path):
    p = _write(tmp_path, '[approach]\nglide_slope = "25 deg"\n')
    with pytest.raises(ConfigError) as e:
        load_scenario(p)
    msg = str(e.value)
    assert "approach.glide_slope" in msg and "25" in msg and "[0, 10] deg" in msg
    assert str(p) in msg


def test_range_check_in_another_unit(tmp_path):
    # 1000 ft is 304.8 m, inside [10, 3000] m; 20000 ft is not.
    assert load_scenario(_write(tmp_path, '[approach]\nh0 = "1000 ft"\n')).approach.h0 == (
        pytest.approx(304.8)
    )
    pattern = r"approach\.h0: value 20000(\.0)? ft out of range; allowed \[10, 3000\] m"
    with pytest.raises(ConfigError, match=pattern):
        load_scenario(_write(tmp_path, '[approach]\nh0 = "20000 ft"\n'))


def test_wind_errors_are_named(tmp_path):
    p = _write(tmp_path, '[wind]\nmodel = "microburst"\nKW = "-5 m/s"\n')
    with pytest.raises(ConfigError, match=r"wind\.KW"):
        load_scenario(p)
    p = _write(tmp_path, '[wind]\nmodel = "tornado"\n')
    with pytest.raises(ConfigError, match=r"wind\.model"):
        load_scenario(p)


def test_invalid_toml_reports_line(tmp_path):
    p = _write(tmp_path, "[approach]\nairspeed = = 3\n")
    with pytest.raises(ConfigError, match=r"line 2"):
        load_scenario(p)


def test_unknown_table(tmp_path):
    with pytest.raises(ConfigError, match="approch: unknown table"):
        load_scenario(_write(tmp_path, "[approch]\nh0 = 300\n"))


def test_user_aircraft_toml_errors(tmp_path):
    text = EXAMPLE_AIRCRAFT.read_text().replace("mass = 50000.0", "mass = -3.0")
    pattern = r"aircraft\.mass: value -3\.0 kg out of range; allowed \[1, 1e\+06\] kg"
    with pytest.raises(ConfigError, match=pattern):
        aircraft_from_toml(_write(tmp_path, text, "a.toml"))
    text = EXAMPLE_AIRCRAFT.read_text().replace("tau_up = 1.0", 'tau_up = "1 m"')
    with pytest.raises(ConfigError, match=r"aircraft\.thrust\.tau_up: wrong unit 'm'"):
        aircraft_from_toml(_write(tmp_path, text, "b.toml"))


def test_cli_reports_config_error_in_one_line(tmp_path, capsys):
    from moo.cli.app import main

    p = _write(tmp_path, "[approach]\nairspeed = 5\n")
    assert main(["simulate", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "approach.airspeed" in err and "[60, 400] kt" in err


def test_cli_simulate_json_keys(tmp_path, capsys):
    from moo.cli.app import main

    assert main(["simulate", "--out", str(tmp_path / "sim"), "--json", "--no-plots"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ("J", "acc_max", "t_final_s", "h_final_m", "max_glide_dev_m", "trim"):
        assert key in out
    assert set(out["trim"]) == {"alpha_deg", "theta_deg", "elevator_rad", "throttle"}
    # The 737 trims on a 3-degree glide at 140 kt with flaps full and gear down at about
    # alpha 4.4 deg (JSBSim's own trim at 1500 ft: 4.6 deg), throttle about 0.47.
    assert 3.5 < out["trim"]["alpha_deg"] < 5.5
    assert 0.35 < out["trim"]["throttle"] < 0.6
    # The trim controls held through the microburst fly into the ground (x about 2.9 km,
    # t about 47 s, docs/reference/equations.md): the flight ends there, recorded as a crash.
    assert out["crashed"] is True and out["h_final_m"] == 0.0
    assert 40.0 < out["t_final_s"] == out["contact_time_s"] < 55.0
    assert 2500.0 < out["contact_x_m"] < 3500.0
    assert out["still_air"]["crashed"] is False and out["still_air"]["h_final_m"] > 50.0
    assert (tmp_path / "sim" / "trajectory_wind.csv").exists()
    # The microburst with fixed controls is far worse than still air.
    assert out["acc_max"] > 10 * out["still_air"]["acc_max"]


# ------------------------------------------------------------------ tunables


def test_tunable_default_is_si_and_declared_once():
    ap = ApproachSpec()
    assert ap.glide_slope == pytest.approx(math.radians(3.0))
    assert ap.airspeed == pytest.approx(140 * 1852 / 3600)
    spec = key_of({f.name: f for f in fields(ApproachSpec)}["glide_slope"])
    assert (spec.default, spec.unit, spec.lo, spec.hi) == (3.0, "deg", 0.0, 10.0)


@pytest.mark.parametrize(
    ("cls", "fixed"),
    [
        (ApproachSpec, {}),
        (AeroSpec, {}),
        (ObjectiveSpec, {"reference_angle": None}),
        (LandingOptions, {}),
        (SolverOptions, {"jit_background": True}),
        (OCPConfig, {}),
        (DesignBox, {}),
        (RunSettings, {"method": "ocp-nsga2"}),
        (KWMicroburst, {}),
        (OsegueraBowles, {}),
        (MieleWindshear, {}),
    ],
)
def test_empty_table_gives_the_dataclass_defaults(cls, fixed):
    assert parse_dataclass(cls, {}, "t", **fixed) == cls(**fixed)


def test_a_scenario_compiles_in_the_background_the_dataclass_does_not():
    assert parse_dataclass(SolverOptions, {}, "solver").jit_background is True
    assert SolverOptions().jit_background is False
    off = parse_dataclass(SolverOptions, {"jit_background": "off"}, "solver")
    assert off.jit_background is False


def test_choices_map_to_values_and_open_lower_bound():
    assert SolverOptions().jit is None
    assert parse_dataclass(SolverOptions, {"jit": "on"}, "solver").jit is True
    assert parse_dataclass(SolverOptions, {"jit": "off"}, "solver").jit is False
    with pytest.raises(ConfigError, match=r"solver\.jit: value 'yes' not allowed"):
        parse_dataclass(SolverOptions, {"jit": "yes"}, "solver")
    key = Key(1.0, "m", 0.0, 10.0, lo_open=True)
    assert parse_table({"a": "1 ft"}, {"a": key}, "t")["a"] == pytest.approx(0.3048)
    with pytest.raises(ConfigError, match=r"t\.a: value 0 m out of range; allowed \(0, 10\] m"):
        parse_table({"a": 0}, {"a": key}, "t")


def test_tuple_tunables_read_several_keys():
    assert {"w_min", "w_max", "hv_J_min", "hv_J_max", "hv_acc_max"} <= set(schema_of(RunSettings))
    v = parse_table({"w_min": 0.2, "hv_J_max": 1e6}, schema_of(RunSettings), "moo")
    kw = field_values(RunSettings, v)
    assert kw["w_bounds"] == (0.2, 1.0) and kw["hv"] == (1e-4, 1e6, 10.0)
    assert DEFAULT_DESIGN_BOX == DesignBox() == design_box_from_config(None)
    box = design_box_from_config({"alpha0_min": "0.05 rad", "mach0_max": 0.25})
    assert box.lower[0] == 0.05 and box.upper[1] == 0.25


def test_ocp_table_is_the_union_of_its_dataclasses():
    keys = set(ocp_schema())
    assert keys == set(schema_of(OCPConfig)) | set(schema_of(LandingOptions))
    assert {"intervals", "mode", "eps", "V_min", "horizon", "J_ref"} <= keys
    assert "duration" not in keys  # from [approach]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[ocp]\nV_min = 120\n", "ocp.V_min: must be below ocp.V_max"),
        ("[aero]\nn_initial = 40\nn_max = 30\n", "aero.n_max: must be at least aero.n_initial"),
        ("[ocp]\neps = '2 kt'\n", r"ocp.eps: wrong unit 'kt' for a value in m/s\^2"),
        ("[ocp]\nacc_ref = 0\n", r"ocp.acc_ref: value 0 m/s\^2 out of range"),
    ],
)
def test_cross_key_checks_and_units(tmp_path, text, message):
    with pytest.raises(ConfigError, match=message):
        ocp_config(load_scenario(_write(tmp_path, text)))


def test_ocp_config_values(tmp_path):
    text = "[ocp]\nmode = 'epsilon'\neps = 2.5\nhorizon = 'distance'\ndistance = '2 km'\n"
    text += "[solver]\njit = 'off'\nmax_iter = 7\n[solver.ipopt]\nmu_init = 0.1\n"
    cfg = ocp_config(load_scenario(_write(tmp_path, text)))
    assert cfg.objective == Objective.bound(2.5)
    assert cfg.options.horizon == "distance" and cfg.options.distance == 2000.0
    assert cfg.options.duration == 60.0
    assert cfg.solver.jit is False and cfg.solver.max_iter == 7
    assert cfg.solver.ipopt_options == {"mu_init": 0.1}
    assert cfg.solver.nlp == "ipopt" and cfg.solver.fatrop_options == {}


def test_fatrop_and_its_raw_options(tmp_path):
    text = "[solver]\nnlp = 'fatrop'\nmax_iter = 9\n[solver.fatrop]\nbound_push = 0.001\n"
    cfg = ocp_config(load_scenario(_write(tmp_path, text)))
    assert cfg.solver.nlp == "fatrop" and cfg.solver.fatrop_options == {"bound_push": 0.001}
    opts = cfg.solver.fatrop_casadi(mu_init=1e-3)["fatrop"]
    assert opts["max_iter"] == 9 and opts["bound_push"] == 0.001 and opts["mu_init"] == 1e-3
    assert opts["tol"] == cfg.solver.tol
