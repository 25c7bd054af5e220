"""``landing-opt aero build|validate|plot`` (registered through moo.cli._EXTENSIONS)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

import moo.cli.app
from moo.cli.aero import register
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.trajectory import Trajectory

DATCOM = Path(__file__).resolve().parents[3] / "shared" / "data" / "datcom" / "B-737.out"
SMALL = ["--n-initial", "12", "--n-max", "17"]

# Accuracy of the SMALL databases (seed 0, 12 + 5 samples, 20 x 20 grid at the middle Mach),
# measured: (LOO RMSE, grid RMSE, grid max error) in percent of each coefficient's range.
# The bounds are 1.5 x these: a refit on another BLAS moves them by a few percent, a broken
# database does not pass (predicting with length scales 1.5 x the fitted ones gives grid
# max errors of 17, 16 and 45 %, all under the former 50 % bound).
MEASURED_PCT = {
    # with the hinge warp at the 737's table breakpoints (warp "auto", the default)
    "jsbsim": {
        "CL": (0.330, 0.158, 0.670),
        "CD": (0.602, 0.532, 2.67),
        "Cm": (0.831, 0.063, 0.227),
    },
    "datcom": {"CL": (1.45, 0.34, 1.53), "CD": (5.55, 1.84, 10.04), "Cm": (0.71, 0.56, 1.92)},
}
MARGIN = 1.5
KEYS = {
    "loo_rmse_pct",
    "grid_rmse_pct",
    "grid_max_err_pct",
    "cond",
    "trajectory_rmse_pct",
    "trajectory_max_err_pct",
}


@pytest.fixture
def envelope_csv(tmp_path) -> str:
    """A short synthetic flight (alpha 2..8 deg, Mach 0.20..0.22, elevator -0.1..0 rad),
    so that validate does not solve the default OCP for its envelope."""
    t = np.linspace(0.0, 10.0, 21)
    outputs = np.zeros((t.size, len(OUTPUT_NAMES)))
    outputs[:, OUTPUT_NAMES.index("alpha")] = np.radians(np.linspace(2.0, 8.0, t.size))
    outputs[:, OUTPUT_NAMES.index("mach")] = np.linspace(0.20, 0.22, t.size)
    controls = np.column_stack([np.linspace(-0.1, 0.0, t.size), np.full(t.size, 0.5)])
    traj = Trajectory(t, np.zeros((t.size, 7)), controls, outputs)
    return str(traj.to_csv(tmp_path / "flight.csv"))


def _check_accuracy(outputs: dict, measured: dict) -> None:
    assert set(outputs) == set(measured) == {"CL", "CD", "Cm"}
    for c, o in outputs.items():
        assert set(o) == KEYS, c
        loo, rmse, mx = measured[c]
        assert 0.0 < o["loo_rmse_pct"] <= MARGIN * loo, (c, o)
        assert 0.0 < o["grid_rmse_pct"] <= MARGIN * rmse, (c, o)
        assert o["grid_rmse_pct"] <= o["grid_max_err_pct"] <= MARGIN * mx, (c, o)
        assert o["cond"] >= 1.0, c
        assert 0.0 < o["trajectory_rmse_pct"] <= o["trajectory_max_err_pct"], (c, o)
        assert o["trajectory_max_err_pct"] <= MARGIN * mx, (c, o)  # inside the grid's box


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LANDING_OPT_CACHE", str(tmp_path / "cache"))


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = moo.cli.main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_register_on_a_plain_parser():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="command", required=True)
    register(sub, lambda sp: None)
    args = p.parse_args(
        [
            "aero",
            "validate",
            "--source",
            "datcom",
            "--file",
            "x.out",
            "--alpha-range",
            "-8",
            "16",
            "--delta-range",
            "-30",
            "30",
            "--json",
        ]
    )
    assert args.source == "datcom" and args.alpha_range == [-8.0, 16.0]
    assert args.n_initial == 30 and args.n_max == 60 and args.seed == 0 and args.json
    with pytest.raises(SystemExit):
        p.parse_args(["aero", "build", "--source", "xfoil"])


def test_validate_json_keys(capsys, envelope_csv):
    rc, out, _ = _run(
        capsys, "aero", "validate", "--json", "--n-grid", "20", "--envelope", envelope_csv, *SMALL
    )
    assert rc == 0
    obj = json.loads(out.strip().splitlines()[-1])
    assert set(obj) == {"source", "n_samples", "outputs", "envelope_points"}
    assert obj["envelope_points"] == 201  # 10 s every 0.05 s
    assert obj["n_samples"] == 17 and obj["source"].startswith("JSBSim 737")
    _check_accuracy(obj["outputs"], MEASURED_PCT["jsbsim"])


def test_build_caches_and_reloads(capsys, tmp_path):
    rc, out, _ = _run(capsys, "aero", "build", "--json", *SMALL)
    assert rc == 0
    first = json.loads(out.strip().splitlines()[-1])
    path = Path(first["path"])
    assert path.is_file() and path.is_relative_to(tmp_path / "cache" / "aero")
    assert first["n_samples"] == 17 and first["key"] in path.name
    rc, out, _ = _run(capsys, "aero", "build", "--json", *SMALL)
    again = json.loads(out.strip().splitlines()[-1])
    assert again == first  # same file, same build time: loaded, not rebuilt
    rc, out, _ = _run(capsys, "aero", "build", "--json", "--seed", "1", *SMALL)
    assert json.loads(out.strip().splitlines()[-1])["key"] != first["key"]
    rc, out, _ = _run(capsys, "aero", "build", *SMALL)
    assert rc == 0 and "LOO RMSE" in out and "cache file" in out


def test_bad_options_exit_2(capsys):
    rc, _, err = _run(capsys, "aero", "build", "--alpha-range", "-30", "10", *SMALL)
    assert rc == 2 and "alpha range" in err and "outside" in err
    rc, _, err = _run(capsys, "aero", "build", "--source", "datcom", *SMALL)
    assert rc == 2 and "--file" in err
    rc, _, err = _run(capsys, "aero", "build", "--n-initial", "20", "--n-max", "10")
    assert rc == 2 and "n_max" in err


def test_plot_writes_files(capsys, tmp_path):
    rc, out, _ = _run(
        capsys, "aero", "plot", "--json", "--out", str(tmp_path / "figs"), "--n-grid", "10", *SMALL
    )
    assert rc == 0
    files = json.loads(out.strip().splitlines()[-1])["files"]
    assert set(files) == {"loo", "error_map", "curves"}
    for f in files.values():
        assert Path(f).is_file() and Path(f).stat().st_size > 1000


@pytest.mark.skipif(not DATCOM.is_file(), reason="shared DATCOM data absent")
def test_validate_datcom(capsys, envelope_csv):
    rc, out, _ = _run(
        capsys,
        "aero",
        "validate",
        "--source",
        "datcom",
        "--file",
        str(DATCOM),
        "--envelope",
        envelope_csv,
        "--json",
        "-v",
        "--n-grid",
        "20",
        "--gradient",
        "off",  # MEASURED_PCT is ordinary Kriging's
        *SMALL,
    )
    assert rc == 0
    assert "Mach 0.2" in out
    obj = json.loads(out.strip().splitlines()[-1])
    assert obj["source"] == "datcom:B-737.out@M0.2" and obj["n_samples"] == 17
    _check_accuracy(obj["outputs"], MEASURED_PCT["datcom"])


def test_gradient_option(capsys):
    rc, _, err = _run(capsys, "aero", "build", "--gradient", "on", *SMALL)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "gives no exact derivatives" in err
    rc, out, _ = _run(capsys, "aero", "build", "--json", "--gradient", "off", *SMALL)
    assert rc == 0
    outputs = json.loads(out.strip().splitlines()[-1])["outputs"]
    assert {o["model"] for o in outputs.values()} == {"kriging"}
    assert all("loo_rmse_pct_by_model" not in o for o in outputs.values())
    if not DATCOM.is_file():
        return
    datcom = ["--source", "datcom", "--file", str(DATCOM)]
    rc, out, _ = _run(capsys, "aero", "build", "--json", *datcom, *SMALL)
    assert rc == 0
    outputs = json.loads(out.strip().splitlines()[-1])["outputs"]
    for o in outputs.values():
        figs = o["loo_rmse_pct_by_model"]
        assert set(figs) == {"kriging", "gek"} and o["loo_rmse_pct"] == figs[o["model"]]
        assert figs[o["model"]] == min(figs.values())
