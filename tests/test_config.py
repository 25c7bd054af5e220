"""Bad configuration gives one line naming the key, the value and the allowed range."""

from __future__ import annotations

import json
import math

import pytest
from conftest import EXAMPLE_AIRCRAFT

from ocp.config import ConfigError, Key, parse_table
from ocp.model.aircraft import aircraft_from_toml
from ocp.scenario import load_scenario


def _write(tmp_path, text: str, name: str = "s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_units_are_converted_to_si():
    v = parse_table({"a": "3 deg", "b": {"value": 140, "unit": "kt"}}, {
        "a": Key(0.0, "rad", -1, 1), "b": Key(0.0, "m/s", 0, 200)}, "t")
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
    assert out["t_final_s"] == pytest.approx(60.0)
    assert (tmp_path / "sim" / "trajectory_wind.csv").exists()
    # The microburst with fixed controls is far worse than still air.
    assert out["acc_max"] > 10 * out["still_air"]["acc_max"]
