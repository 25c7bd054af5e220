"""CallableSource and TableSource (CSV): round trips, interpolation, errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ocp.aero.base import AeroSource
from ocp.aero.sources import CallableSource, TableSource, check_points
from ocp.model.aero_box import AeroBox

BOX = AeroBox(
    alpha=(math.radians(-10), math.radians(20)),
    mach=(0.1, 0.3),
    delta_e=(math.radians(-20), math.radians(20)),
)


def _linear(alpha, mach, delta):
    """A linear model (degrees inside, so coefficients read naturally)."""
    a, d = np.degrees(alpha), np.degrees(delta)
    cl = 0.2 + 0.1 * a + 0.5 * mach + 0.01 * d
    return cl, 0.02 + 0.001 * a + 0.0005 * d, -0.03 * a - 0.02 * d


def _quadratic_cd(alpha, mach, delta):
    a, d = np.degrees(alpha), np.degrees(delta)
    return 0.02 + 0.0004 * a**2 + 0.0001 * d**2


def _write_csv(path: Path, rows: list[dict], header: list[str]) -> Path:
    lines = [",".join(header)]
    lines += [",".join(f"{r[h]:.17g}" for h in header) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _grid_rows(mach_values=(0.2,)) -> list[dict]:
    rows = []
    for a in np.arange(-10.0, 20.1, 5.0):
        for m in mach_values:
            for d in np.arange(-20.0, 20.1, 10.0):
                cl, _, cm = _linear(math.radians(a), m, math.radians(d))
                cd = _quadratic_cd(math.radians(a), m, math.radians(d))
                rows.append(dict(alpha_deg=a, mach=m, delta_e_deg=d, CL=cl, CD=cd, Cm=cm))
    return rows


HEADER = ["alpha_deg", "mach", "delta_e_deg", "CL", "CD", "Cm"]


# ------------------------------------------------------------------ CallableSource


def test_callable_source_values_and_shapes():
    s = CallableSource("lin", _linear, BOX, dynamic={"Cmq": -20.0})
    assert isinstance(s, AeroSource)
    X = np.array([[0.0, 0.2, 0.0], [math.radians(10), 0.1, math.radians(-10)]])
    r = s.evaluate(X)
    assert set(r) == {"CL", "CD", "Cm"} and all(v.shape == (2,) for v in r.values())
    assert r["CL"] == pytest.approx([0.3, 0.2 + 1.0 + 0.05 - 0.1])
    assert s.dynamic_derivatives() == {"CLq": 0.0, "Cmq": -20.0, "CLadot": 0.0, "Cmadot": 0.0}


def test_callable_source_broadcasts_scalars_and_checks_output():
    s = CallableSource("const", lambda a, m, d: (1.0, 0.05, 0.0), BOX)
    assert s.evaluate(np.zeros((3, 3)) + [0, 0.2, 0])["CD"].tolist() == [0.05] * 3
    bad = CallableSource("bad", lambda a, m, d: (a, a), BOX)
    with pytest.raises(ValueError, match="must return"):
        bad.evaluate([[0.0, 0.2, 0.0]])
    nan = CallableSource("nan", lambda a, m, d: (a, a * np.nan, a), BOX)
    with pytest.raises(ValueError, match="non-finite CD at point 0"):
        nan.evaluate([[0.0, 0.2, 0.0]])
    with pytest.raises(ValueError, match="unknown dynamic derivative 'Cmqq'"):
        CallableSource("x", _linear, BOX, dynamic={"Cmqq": 1.0})


def test_out_of_box_names_first_point_in_degrees():
    s = CallableSource("lin", _linear, BOX)
    X = np.array(
        [
            [0.0, 0.2, 0.0],
            [0.0, 0.2, 0.0],
            [math.radians(30), 0.2, math.radians(5)],
            [math.radians(40), 0.2, 0.0],
        ]
    )
    with pytest.raises(
        ValueError,
        match=r"lin: point 2 \(alpha=30 deg, mach=0.2, "
        r"delta_e=5 deg\) is outside the valid box alpha "
        r"\[-10, 20\] deg",
    ):
        s.evaluate(X)
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        check_points(np.zeros((2, 2)), BOX, "lin")
    with pytest.raises(ValueError, match="point 0"):
        check_points([[np.nan, 0.2, 0.0]], BOX, "lin")


# ------------------------------------------------------------------ TableSource


def test_csv_grid_round_trip(tmp_path):
    p = _write_csv(tmp_path / "grid.csv", _grid_rows(), HEADER)
    s = TableSource.from_csv(p)
    assert isinstance(s, AeroSource) and s.gridded and s.name == "csv:grid.csv"
    assert np.degrees(s.box.alpha) == pytest.approx((-10, 20))
    assert s.box.mach == (0.2, 0.2)
    assert np.degrees(s.box.delta_e) == pytest.approx((-20, 20))
    # at the data points: exact
    rows = _grid_rows()
    X = np.array(
        [[math.radians(r["alpha_deg"]), r["mach"], math.radians(r["delta_e_deg"])] for r in rows]
    )
    got = s.evaluate(X)
    for k in ("CL", "CD", "Cm"):
        np.testing.assert_allclose(got[k], [r[k] for r in rows], atol=1e-12)
    # between points: linear data reproduced exactly, convex CD lies above the truth and
    # between the neighbours
    rng = np.random.default_rng(0)
    a = rng.uniform(-10, 20, 50)
    d = rng.uniform(-20, 20, 50)
    Q = np.column_stack([np.radians(a), np.full(50, 0.2), np.radians(d)])
    got = s.evaluate(Q)
    cl, _, cm = _linear(Q[:, 0], 0.2, Q[:, 2])
    np.testing.assert_allclose(got["CL"], cl, atol=1e-12)
    np.testing.assert_allclose(got["Cm"], cm, atol=1e-12)
    true_cd = _quadratic_cd(Q[:, 0], 0.2, Q[:, 2])
    assert np.all(got["CD"] >= true_cd - 1e-12)
    assert np.max(got["CD"] - true_cd) < 0.0004 * 2.5**2 + 0.0001 * 5**2 + 1e-12
    assert s.dynamic_derivatives()["CLq"] == 0.0


def test_csv_mach_grid_and_radian_columns(tmp_path):
    rows = _grid_rows(mach_values=(0.1, 0.2, 0.3))
    for r in rows:
        r["alpha_rad"] = math.radians(r["alpha_deg"])
        r["delta_e_rad"] = math.radians(r["delta_e_deg"])
    header = ["CL", "mach", "alpha_rad", "CD", "delta_e_rad", "Cm", "note"]
    for r in rows:
        r["note"] = 0.0
    p = _write_csv(tmp_path / "rad.csv", rows, header)
    s = TableSource.from_csv(p, name="t")
    assert s.box.mach == (0.1, 0.3) and s.box.free.all() and s.gridded
    q = np.array([[math.radians(3.0), 0.17, math.radians(-7.0)]])
    assert s.evaluate(q)["CL"][0] == pytest.approx(_linear(q[0, 0], 0.17, q[0, 2])[0], abs=1e-12)


def test_csv_scattered_and_missing_mach_column(tmp_path):
    rng = np.random.default_rng(1)
    a = np.concatenate([[-10, -10, 20, 20], rng.uniform(-10, 20, 40)])
    d = np.concatenate([[-20, 20, -20, 20], rng.uniform(-20, 20, 40)])
    lines = ["# scattered test table", "alpha_deg,delta_e_deg,CL,CD,Cm"]
    for ai, di in zip(a, d, strict=True):
        cl, cd, cm = _linear(math.radians(ai), 0.25, math.radians(di))
        lines.append(f"{ai:.17g},{di:.17g},{cl:.17g},{cd:.17g},{cm:.17g}")
    p = tmp_path / "scat.csv"
    p.write_text("\n".join(lines) + "\n")
    s = TableSource.from_csv(p, mach=0.25)
    assert not s.gridded and s.box.mach == (0.25, 0.25)
    Q = np.column_stack([np.radians([0.0, 15.0]), [0.25, 0.25], np.radians([5.0, -12.0])])
    exp = _linear(Q[:, 0], 0.25, Q[:, 2])
    for k, e in zip(("CL", "CD", "Cm"), exp, strict=True):
        np.testing.assert_allclose(s.evaluate(Q)[k], e, atol=1e-10)
    with pytest.raises(ValueError, match="missing column.*mach"):
        TableSource.from_csv(p)


def test_scattered_outside_hull_is_an_error():
    P = np.radians(
        [
            [0.0, 0, 0.0],
            [10.0, 0, 0.0],
            [0.0, 0, 10.0],
            [10.0, 0, 10.0],
            [5.0, 0, 5.0],
            [10.0, 0, 9.0],
        ]
    )
    P[:, 1] = 0.2
    P = P[[0, 1, 2, 4, 5]]  # drop the (10, 10) corner: its neighbourhood is outside the hull
    s = TableSource("hull", P, {"CL": P[:, 0], "CD": P[:, 0], "Cm": P[:, 2]})
    with pytest.raises(ValueError, match=r"hull: point 0 \(alpha=9.9 deg.*convex hull"):
        s.evaluate(np.array([[math.radians(9.9), 0.2, math.radians(9.95)]]))


def test_pchip_grid_method(tmp_path):
    p = _write_csv(tmp_path / "grid.csv", _grid_rows(), HEADER)
    s = TableSource.from_csv(p, method="pchip")
    q = np.array([[math.radians(2.5), 0.2, math.radians(5.0)]])
    lin = TableSource.from_csv(p).evaluate(q)["CD"][0]
    true = _quadratic_cd(q[0, 0], 0.2, q[0, 2])
    assert abs(s.evaluate(q)["CD"][0] - true) < abs(lin - true)
    with pytest.raises(ValueError, match="method='spline'"):
        TableSource.from_csv(p, method="spline")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda L: L.__setitem__(3, L[3].replace(L[3].split(",")[3], "abc", 1)),
            r"bad\.csv:4: column 'CL': cannot parse 'abc' as a number",
        ),
        (lambda L: L.__setitem__(2, L[2] + ",7"), r"bad\.csv:3: expected 6 fields"),
        (
            lambda L: L.__setitem__(5, ",".join(L[5].split(",")[:-1])),
            r"bad\.csv:6: expected 6 fields .* got 5",
        ),
        (
            lambda L: L.__setitem__(4, L[4].replace(L[4].split(",")[4], "nan", 1)),
            r"bad\.csv:5: column 'CD': value nan is not finite",
        ),
        (
            lambda L: L.__setitem__(0, L[0].replace("CD", "Cdrag")),
            r"bad\.csv:1: missing column\(s\) CD",
        ),
        (
            lambda L: (
                L.__setitem__(0, L[0] + ",alpha_rad")
                or [L.__setitem__(i, L[i] + ",0") for i in range(1, len(L))]
            ),
            r"bad\.csv:1: give exactly one of \('alpha_deg', 'alpha_rad'\)",
        ),
        (
            lambda L: L.insert(1, "# comment") or L.append(L[2]),
            r"duplicate point at line 38 \(same as line 3\)",
        ),
    ],
)
def test_bad_csv_rows(tmp_path, edit, message):
    good = _write_csv(tmp_path / "good.csv", _grid_rows(), HEADER)
    L = good.read_text().splitlines()
    edit(L)
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(L) + "\n")
    with pytest.raises(ValueError, match=message):
        TableSource.from_csv(p)


def test_empty_csv(tmp_path):
    p = tmp_path / "e.csv"
    p.write_text("alpha_deg,mach,delta_e_deg,CL,CD,Cm\n\n")
    with pytest.raises(ValueError, match="no data rows"):
        TableSource.from_csv(p)
