"""DATCOM reader and DatcomSource.

The values are checked by hand against the real Boeing 737 output (expected numbers read
off ``shared/data/datcom/B-737.out``, line numbers cited); those tests skip, one by one,
when the shared data is absent.  The reader's error handling and the column-by-position
rules are checked on a small synthetic report built here (made-up numbers in DATCOM's
printed layout), so they run everywhere.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from ocp.aero.base import AeroSource
from ocp.aero.datcom import DatcomParseError, read_datcom
from ocp.aero.sources import DatcomSource

DATA = Path(__file__).resolve().parents[4] / "shared" / "data" / "datcom"
B737 = DATA / "B-737.out"


@pytest.fixture(scope="module")
def out():
    if not B737.is_file():
        pytest.skip(f"real DATCOM report {B737} not available (shared data, not in the repo)")
    return read_datcom(B737)


@pytest.fixture(scope="module")
def src(out):
    return DatcomSource(out)


def _row(values: np.ndarray, alpha: np.ndarray, a: float) -> float:
    (i,) = np.flatnonzero(np.isclose(alpha, a))
    return float(values[i])


def _write(tmp_path: Path, lines: list[str]) -> Path:
    p = tmp_path / "bad.out"
    p.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return p


# ------------------------------------------------------------------ synthetic report
# A for006 report in DATCOM's printed layout (carriage control in column 0, fixed-width
# columns, values centred under their labels, blanks where DATCOM prints a value at the
# first alpha only, NA/NDM), with made-up numbers: 5 alphas, 3 deflections.

ALPHAS = (-4.0, 0.0, 4.0, 8.0, 12.0)
DELTAS = (-10.0, 0.0, 10.0)
_BANNER = (
    "1" + " " * 30 + "AUTOMATED STABILITY AND CONTROL METHODS PER APRIL 1976 VERSION OF DATCOM"
)
_COND_LABELS = (
    (4, "MACH"),
    (14, "ALTITUDE"),
    (25, "VELOCITY"),
    (37, "PRESSURE"),
    (50, "TEMPERATURE"),
    (65, "REYNOLDS"),
)
_REF_LABELS = ((84, "AREA"), (95, "LONG."), (105, "LAT."), (114, "HORIZ"), (125, "VERT"))
_STATIC = (
    (5, "ALPHA"),
    (14, "CD"),
    (23, "CL"),
    (32, "CM"),
    (41, "CN"),
    (50, "CA"),
    (59, "XCP"),
    (70, "CLA"),
    (83, "CMA"),
    (96, "CYB"),
    (109, "CNB"),
    (122, "CLB"),
)
_DYNAMIC = (
    (6, "ALPHA"),
    (17, "CLQ"),
    (30, "CMQ"),
    (45, "CLAD"),
    (58, "CMAD"),
    (70, "CLP"),
    (83, "CYP"),
    (96, "CNP"),
    (109, "CNR"),
    (122, "CLR"),
)
_FLAP = (
    (8, "DELTA"),
    (18, "D(CL)"),
    (28, "D(CM)"),
    (40, "D(CL MAX)"),
    (53, "D(CD MIN)"),
    (72, "(CLA)D"),
    (84, "(CH)A"),
    (96, "(CH)D"),
)
_CDI_CENTRES = (20, 30, 40)


def _line(first: str, items: Sequence[tuple[int, str | None]]) -> str:
    """``first`` in column 0, each text centred on its column (None: left blank)."""
    buf = [" "] * 140
    buf[0] = first
    for c, text in items:
        if text:
            s = c - len(text) // 2
            buf[s : s + len(text)] = text
    return "".join(buf).rstrip()


def _e(v: float) -> str:
    return f"{v:.3E}"


def synthetic_tables(cl_shift: float = 0.0) -> dict[str, np.ndarray]:
    """The numbers printed in the synthetic report (rounded as printed)."""
    a = np.array(ALPHAS)
    d = np.array(DELTAS)
    return {
        "CD": np.round(0.02 + 4e-4 * a**2, 3),
        "CL": np.round(0.05 + 0.08 * a + cl_shift, 3),
        "CM": np.round(0.08 - 0.02 * a, 4),
        "CLA": np.round(4.5 - 0.05 * a, 3),
        "CMA": np.round(-1.2 - 0.01 * a, 3),
        "CLB": np.round(-0.13 - 0.001 * a, 4),
        "CLAD": np.round(1.9 + 0.02 * a, 3),
        "CMAD": np.round(-5.8 - 0.05 * a, 3),
        "D(CL)": np.round(0.006 * d, 3),
        "D(CM)": np.round(-0.017 * d, 4),
        "D(CD MIN)": np.round(9e-6 * d**2, 5),
        "CDI": np.round(1e-4 * (a[:, None] + 6.0) * (d[None, :] / 10.0 + 1.5), 6),
    }


def _condition(mach: float) -> list[str]:
    values = (
        f"{mach:.3f}".lstrip("0"),
        "1500.00",
        "222.11",
        "2.0040E+03",
        "513.321",
        "2.0121E+07",
        "1329.900",
        "14.300",
        "93.000",
        "41.300",
        ".000",
    )
    centres = [c for c, _ in _COND_LABELS + _REF_LABELS]
    return [
        " " + "-" * 23 + "  FLIGHT CONDITIONS  " + "-" * 24 + "    REFERENCE DIMENSIONS",
        _line(" ", [*_COND_LABELS, (84, "REF."), (110, "REFERENCE LENGTH")]),
        _line(" ", [(4, "NUMBER"), (65, "NUMBER"), *_REF_LABELS]),
        _line(" ", [(14, "FT"), (25, "FT/SEC"), (37, "LB/FT**2"), (50, "DEG R"), (65, "1/FT")]),
        _line("0", list(zip(centres, values, strict=True))),
    ]


def synthetic_report(mach: float = 0.2, cl_shift: float = 0.0, end: bool = True) -> list[str]:
    """Lines of a synthetic report: static, dynamic and flap pages, END OF JOB."""
    t = synthetic_tables(cl_shift)
    lines = [
        _BANNER,
        _line(" ", [(60, "CHARACTERISTICS AT ANGLE OF ATTACK AND IN SIDESLIP")]),
        _line(" ", [(60, "WING-BODY-VERTICAL TAIL-HORIZONTAL TAIL CONFIGURATION")]),
        _line(" ", [(60, "SYNTHETIC TEST CASE")]),
        " ",
        *_condition(mach),
        _line("0", [(95, "-----DERIVATIVE (PER RADIAN)-----")]),
        _line("0", _STATIC),
        "0",
    ]
    for i, a in enumerate(ALPHAS):
        last = i == len(ALPHAS) - 1
        row = (
            f"{a:.1f}",
            f"{t['CD'][i]:.3f}",
            f"{t['CL'][i]:.3f}",
            f"{t['CM'][i]:.4f}",
            f"{t['CL'][i]:.3f}",
            "-.010",
            ".250",
            _e(t["CLA"][i]),
            "NA" if last else _e(t["CMA"][i]),
            _e(-0.95) if i == 0 else None,
            _e(0.18) if i == 0 else None,
            _e(t["CLB"][i]),
        )
        lines.append(_line(" ", list(zip([c for c, _ in _STATIC], row, strict=True))))
    lines.append("0*** NA PRINTED WHEN METHOD NOT APPLICABLE")
    lines += [
        _BANNER,
        _line(" ", [(60, "DYNAMIC DERIVATIVES")]),
        _line(" ", [(60, "WING-BODY-VERTICAL TAIL-HORIZONTAL TAIL CONFIGURATION")]),
        _line(" ", [(60, "SYNTHETIC TEST CASE")]),
        " ",
        *_condition(mach),
        _line(" ", [(60, "DYNAMIC DERIVATIVES (PER RADIAN)")]),
        _line("0", [(20, "-------PITCHING-------"), (50, "-----ACCELERATION------")]),
        _line("0", _DYNAMIC),
        "0",
    ]
    for i, a in enumerate(ALPHAS):
        row = (
            f"{a:.2f}",
            _e(9.1) if i == 0 else None,
            _e(-17.0) if i == 0 else None,
            _e(t["CLAD"][i]),
            _e(t["CMAD"][i]),
            _e(-0.35),
            _e(0.01 * a),
            _e(-0.005 * a),
            _e(-0.28),
            _e(0.14),
        )
        lines.append(_line(" ", list(zip([c for c, _ in _DYNAMIC], row, strict=True))))
    lines += [
        _BANNER,
        _line(" ", [(60, "CHARACTERISTICS OF HIGH LIFT AND CONTROL DEVICES")]),
        _line(" ", [(60, "TAIL PLAIN TRAILING-EDGE FLAP CONFIGURATION")]),
        _line(" ", [(60, "SYNTHETIC TEST CASE")]),
        *_condition(mach),
        _line(
            "0",
            [(30, "---INCREMENTS DUE TO DEFLECTION---"), (84, "---DERIVATIVES (PER DEGREE)---")],
        ),
        _line("0", _FLAP),
        "",
        "",
    ]
    for j, d in enumerate(DELTAS):
        row = (
            f"{d:.1f}",
            f"{t['D(CL)'][j]:.3f}",
            f"{t['D(CM)'][j]:.4f}",
            ".036",
            f"{t['D(CD MIN)'][j]:.5f}",
            "NDM",
            _e(-2.4e-3) if j == 0 else None,
            _e(-5.0e-3),
        )
        lines.append(_line(" ", list(zip([c for c, _ in _FLAP], row, strict=True))))
    lines += [
        "0  *** NOTE * HINGE MOMENT DERIVATIVES ARE BASED ON TWICE THE AREA-MOMENT",
        "",
        _line(
            "0", [(50, "--- INDUCED DRAG COEFFICIENT INCREMENT , D(CDI) , DUE TO DEFLECTION ---")]
        ),
        _line(
            "0", [(10, "DELTA ="), *zip(_CDI_CENTRES, (f"{d:.1f}" for d in DELTAS), strict=True)]
        ),
        _line(" ", [(5, "ALPHA")]),
        "0",
    ]
    for i, a in enumerate(ALPHAS):
        cells = [f"{v:.2E}" for v in t["CDI"][i]]
        lines.append(_line(" ", [(5, f"{a:.1f}"), *zip(_CDI_CENTRES, cells, strict=True)]))
    lines.append("0***NDM PRINTED WHEN NO DATCOM METHODS EXIST")
    if end:
        lines.append("1 END OF JOB.")
    return lines


def _index(lines: list[str], predicate, after: int = 0) -> int:
    """First index >= ``after`` whose line satisfies ``predicate``."""
    return next(i for i in range(after, len(lines)) if predicate(lines[i]))


def _header_index(lines: list[str], *labels: str, after: int = 0) -> int:
    return _index(lines, lambda t: set(labels) <= set(t[1:].split()), after)


def _data_row(lines: list[str], header: int, alpha: float) -> int:
    """Index of the data row (blank carriage control) of ``alpha`` under ``header``."""

    def is_row(t: str) -> bool:
        first = t.split()[:1]
        return (
            t[:1] == " "
            and bool(first)
            and re.fullmatch(r"-?[\d.]+", first[0]) is not None
            and float(first[0]) == alpha
        )

    return _index(lines, is_row, header + 1)


def _spans(text: str) -> list[tuple[int, int, str]]:
    return [(m.start(), m.end(), m.group()) for m in re.finditer(r"\S+", text)]


@pytest.fixture()
def synthetic(tmp_path) -> Path:
    return _write(tmp_path, synthetic_report())


# ------------------------------------------------------------------ reader: synthetic values


def test_synthetic_report_reads_back(synthetic):
    o = read_datcom(synthetic)
    t = synthetic_tables()
    assert len(o.static) == len(o.dynamic) == len(o.flaps) == 1
    c = o.static[0].condition
    assert (c.mach, c.altitude, c.sref, c.cbar, c.bref, c.x_mrc, c.z_mrc) == (
        0.2,
        1500.0,
        1329.9,
        14.3,
        93.0,
        41.3,
        0.0,
    )
    assert (c.velocity, c.pressure, c.temperature, c.reynolds) == (
        222.11,
        2004.0,
        513.321,
        2.0121e7,
    )
    s = o.static[0]
    assert s.configuration == "WING-BODY-VERTICAL TAIL-HORIZONTAL TAIL CONFIGURATION"
    assert s.case_id == "SYNTHETIC TEST CASE" and s.derivative_unit == "RADIAN"
    assert s.table.columns == tuple(lab for _, lab in _STATIC)
    assert s.alpha_deg.tolist() == list(ALPHAS)
    for k in ("CD", "CL", "CM", "CLA", "CLB"):
        np.testing.assert_array_equal(s[k], t[k], err_msg=k)
    np.testing.assert_array_equal(s["CMA"][:-1], t["CMA"][:-1])
    assert math.isnan(s["CMA"][-1])  # NA
    # printed at the first alpha only: blank (NaN) below, and CLB does not slide left
    assert s["CYB"][0] == -0.95 and s["CNB"][0] == 0.18
    assert np.all(np.isnan(s["CYB"][1:])) and np.all(np.isnan(s["CNB"][1:]))
    assert s.downwash is None
    d = o.dynamic[0]
    assert d.unit == "RADIAN" and d.alpha_deg.tolist() == list(ALPHAS)
    assert d["CLQ"][0] == 9.1 and d["CMQ"][0] == -17.0
    assert np.sum(np.isfinite(d["CLQ"])) == np.sum(np.isfinite(d["CMQ"])) == 1
    np.testing.assert_array_equal(d["CLAD"], t["CLAD"])
    np.testing.assert_array_equal(d["CMAD"], t["CMAD"])
    f = o.flaps[0]
    assert f.configuration == "TAIL PLAIN TRAILING-EDGE FLAP CONFIGURATION"
    assert f.derivative_unit == "DEGREE" and f.delta_deg.tolist() == list(DELTAS)
    assert f.increments.columns == tuple(lab for _, lab in _FLAP)
    for k in ("D(CL)", "D(CM)", "D(CD MIN)"):
        np.testing.assert_array_equal(f[k], t[k], err_msg=k)
    assert np.all(np.isnan(f["(CLA)D"]))  # NDM
    assert f["(CH)A"][0] == -2.4e-3 and np.all(np.isnan(f["(CH)A"][1:]))
    assert f.cdi_alpha_deg.tolist() == list(ALPHAS) and f.cdi_delta_deg.tolist() == list(DELTAS)
    np.testing.assert_array_equal(f.cdi, t["CDI"])


def test_synthetic_source_equals_tables_at_grid_points(synthetic):
    src = DatcomSource.from_file(synthetic)
    t = synthetic_tables()
    A, D = np.meshgrid(ALPHAS, DELTAS, indexing="ij")
    X = np.column_stack([np.radians(A.ravel()), np.full(A.size, 0.2), np.radians(D.ravel())])
    r = src.evaluate(X)
    np.testing.assert_allclose(
        r["CL"], (t["CL"][:, None] + t["D(CL)"][None, :]).ravel(), atol=1e-12
    )
    np.testing.assert_allclose(
        r["CD"], (t["CD"][:, None] + t["D(CD MIN)"][None, :] + t["CDI"]).ravel(), atol=1e-12
    )
    np.testing.assert_allclose(
        r["Cm"], (t["CM"][:, None] + t["D(CM)"][None, :]).ravel(), atol=1e-12
    )
    assert src.dynamic_derivatives()["CLadot"] == pytest.approx(t["CLAD"][1])  # alpha 0


def _check_gradient_by_central_differences(src: DatcomSource, X: np.ndarray) -> None:
    g = src.gradient(X)
    h = 1e-6
    for j in (0, 2):  # alpha, delta_e (Mach is fixed in one DATCOM case: column 0)
        e = np.zeros(3)
        e[j] = h
        up, dn = src.evaluate(X + e), src.evaluate(X - e)
        for k in ("CL", "CD", "Cm"):
            fd = (up[k] - dn[k]) / (2 * h)
            np.testing.assert_allclose(g[k][:, j], fd, atol=1e-6, err_msg=f"{k} d/dx{j}")
    for k in ("CL", "CD", "Cm"):
        assert g[k].shape == (len(X), 3) and np.all(g[k][:, 1] == 0.0)


def test_synthetic_source_gradient_matches_finite_differences(synthetic):
    src = DatcomSource.from_file(synthetic)
    rng = np.random.default_rng(4)
    lo, hi = np.array(src.box.lower), np.array(src.box.upper)
    X = lo + rng.uniform(0.05, 0.95, size=(40, 3)) * (hi - lo)
    _check_gradient_by_central_differences(src, X)


# ------------------------------------------------------------------ reader: values


def test_cases_and_flight_condition(out):
    assert len(out.static) == len(out.dynamic) == len(out.flaps) == 1
    c = out.static[0].condition
    assert (c.mach, c.altitude, c.sref, c.cbar, c.bref, c.x_mrc) == (
        0.2,
        1500.0,
        1329.9,
        14.3,
        93.0,
        41.3,
    )
    assert c.length_unit == "FT"
    assert c.sref_m2 == pytest.approx(1329.9 * 0.3048**2)
    assert c.reynolds == pytest.approx(2.0121e7)
    s = out.static[0]
    assert s.configuration == "WING-BODY-VERTICAL TAIL-HORIZONTAL TAIL CONFIGURATION"
    assert "Boeing B-737" in s.case_id
    assert s.line == 392


def test_static_hand_values(out):
    s = out.static[0]
    a = s.alpha_deg
    assert a.size == 20 and a[0] == -16.0 and a[-1] == 24.0
    assert s.table.columns[:9] == ("ALPHA", "CD", "CL", "CM", "CN", "CA", "XCP", "CLA", "CMA")
    assert _row(s["CL"], a, 0.0) == 0.037  # line 411
    assert _row(s["CL"], a, 10.0) == 0.786  # line 416
    assert _row(s["CM"], a, -4.0) == 0.2370  # line 409
    assert _row(s["CD"], a, 8.0) == 0.035  # line 414
    assert _row(s["CLA"], a, -16.0) == 3.303  # line 406
    assert _row(s["CMA"], a, 12.0) == -2.113  # line 417
    assert s.derivative_unit == "RADIAN"  # DERIV RAD card, "DERIVATIVE (PER RADIAN)"
    assert _row(s.downwash["EPSLON"], s.downwash["ALPHA"], 0.0) == 0.388  # line 433


def test_blank_columns_assigned_by_position(out):
    s = out.static[0]
    # line 407: "-8.0 .033 -.561 .4066 -.561 -.045 -.725 4.124E+00 -2.506E+00 (blank)
    # (blank) -1.339E-01" -- CLB must not slide into the CYB column.
    a = s.alpha_deg
    assert math.isnan(_row(s["CYB"], a, -8.0))
    assert math.isnan(_row(s["CNB"], a, -8.0))
    assert _row(s["CLB"], a, -8.0) == -0.1339
    assert _row(s["CYB"], a, -16.0) == -0.9548  # printed at the first alpha only
    d = out.dynamic[0]
    # line 464: CLQ and CMQ blank, CLAD = 1.834, CMAD = -5.608
    assert math.isnan(_row(d["CLQ"], d.alpha_deg, -8.0))
    assert _row(d["CLAD"], d.alpha_deg, -8.0) == 1.834
    assert _row(d["CMAD"], d.alpha_deg, -8.0) == -5.608
    f = out.flaps[0]
    # line 585: (CH)A blank, (CH)D = -5.325E-03
    assert math.isnan(_row(f["(CH)A"], f.delta_deg, -30.0))
    assert _row(f["(CH)D"], f.delta_deg, -30.0) == -5.325e-3


def test_na_and_ndm_are_nan(out):
    s = out.static[0]
    assert math.isnan(_row(s["CMA"], s.alpha_deg, 20.0))  # "NA" on line 422
    assert _row(s["CMA"], s.alpha_deg, 19.0) == -2.883
    assert np.all(np.isnan(out.flaps[0]["(CLA)D"]))  # "NDM" on every row


def test_dynamic_hand_values(out):
    d = out.dynamic[0]
    assert d.unit == "RADIAN"
    assert d["CLQ"][0] == 9.127 and d["CMQ"][0] == -17.05  # line 463
    assert np.sum(np.isfinite(d["CMQ"])) == 1
    assert _row(d["CLAD"], d.alpha_deg, 0.0) == 2.005  # line 468
    assert _row(d["CMAD"], d.alpha_deg, 0.0) == -6.131


def test_flap_hand_values(out):
    f = out.flaps[0]
    assert f.configuration == "TAIL PLAIN TRAILING-EDGE FLAP CONFIGURATION"
    assert f.increments.columns[:5] == ("DELTA", "D(CL)", "D(CM)", "D(CL MAX)", "D(CD MIN)")
    assert f.delta_deg.tolist() == [-40, -30, -20, -10, 0, 10, 20, 30, 40]
    assert _row(f["D(CL)"], f.delta_deg, 20.0) == 0.106  # line 590
    assert _row(f["D(CM)"], f.delta_deg, -40.0) == 0.4017  # line 584
    assert _row(f["D(CL MAX)"], f.delta_deg, 30.0) == 0.084  # line 591
    assert _row(f["D(CD MIN)"], f.delta_deg, 10.0) == 0.00090  # line 589
    assert _row(f["(CH)A"], f.delta_deg, -40.0) == -2.441e-3
    assert f.derivative_unit == "DEGREE"
    assert f.cdi.shape == (20, 9)
    assert f.cdi[0, 0] == 2.08e-2  # line 599, alpha -16, delta -40
    i10 = int(np.flatnonzero(f.cdi_alpha_deg == 10.0)[0])
    assert f.cdi[i10, -1] == 1.42e-2  # line 609, alpha 10, delta 40
    assert f.cdi[5, 4] == 5.29e-7  # line 604, alpha 0, delta 0


# ------------------------------------------------------------------ reader: errors
# (on the synthetic report: the expected line numbers are found in the text written)


def test_truncated_inside_static_table(tmp_path):
    lines = synthetic_report()
    cut = _data_row(lines, _header_index(lines, "ALPHA", "CD", "CL", "CM"), 4.0) + 1
    p = _write(tmp_path, lines[:cut])  # stops after the alpha = 4 row
    with pytest.raises(DatcomParseError, match=rf"bad\.out:{cut}: file ends inside the static"):
        read_datcom(p)


def test_truncated_mid_row_of_dynamic_table(tmp_path):
    lines = synthetic_report()
    k = _data_row(lines, _header_index(lines, "ALPHA", "CLQ", "CMQ"), 4.0)
    half = lines[k][: _spans(lines[k])[1][1]]  # ALPHA and CLAD: the row stops mid-way
    p = _write(tmp_path, lines[:k] + [half])
    with pytest.raises(DatcomParseError) as err:
        read_datcom(p)
    assert err.value.line == k + 1 and "dynamic-derivative" in str(err.value)
    assert str(p) in str(err.value)


def test_truncated_before_end_of_job(tmp_path):
    lines = synthetic_report(end=False)
    n = len(lines)
    with pytest.raises(DatcomParseError, match=rf":{n}: file ends without '1 END OF JOB"):
        read_datcom(_write(tmp_path, lines))
    assert read_datcom(_write(tmp_path, [*lines, "1 END OF JOB."])).static


def test_non_numeric_token(tmp_path):
    lines = synthetic_report()
    k = _data_row(lines, _header_index(lines, "ALPHA", "CD", "CL", "CM"), 0.0)
    cm = _spans(lines[k])[3][2]  # CM at alpha 0: "0.0800"
    bad = cm[:-2] + "x" + cm[-1]
    lines[k] = lines[k].replace(cm, bad)
    msg = rf":{k + 1}: non-numeric value '{re.escape(bad)}' in column 'CM'"
    with pytest.raises(DatcomParseError, match=msg):
        read_datcom(_write(tmp_path, lines))


def test_value_between_columns(tmp_path):
    lines = synthetic_report()
    h = _header_index(lines, "ALPHA", "CD", "CL", "CM")
    spans = {t: (s, e) for s, e, t in _spans(lines[h])}
    gap = (spans["CYB"][1] + spans["CNB"][0]) // 2 - 1  # 4 characters from both labels
    assert gap - spans["CYB"][1] > 3 and spans["CNB"][0] - (gap + 2) > 3
    k = _data_row(lines, h, 0.0)  # CYB and CNB blank on this row
    row = list(lines[k])
    row[gap : gap + 2] = "99"
    lines[k] = "".join(row)
    msg = rf":{k + 1}: value '99' at columns {gap + 1}-{gap + 2} lines up with no header column"
    with pytest.raises(DatcomParseError, match=msg):
        read_datcom(_write(tmp_path, lines))


def test_two_values_under_one_column(tmp_path):
    lines = synthetic_report()
    h = _header_index(lines, "ALPHA", "CD", "CL", "CM")
    cyb = next((s, e) for s, e, t in _spans(lines[h]) if t == "CYB")
    k = _data_row(lines, h, 0.0)
    row = list(lines[k])
    row[cyb[0] - 2 : cyb[1] + 2] = "1.0 2.0"  # two tokens, both under the CYB label
    lines[k] = "".join(row)
    with pytest.raises(DatcomParseError, match=rf":{k + 1}: two values under column 'CYB'"):
        read_datcom(_write(tmp_path, lines))


def test_dropped_cdi_row(tmp_path):
    lines = synthetic_report()
    d = _index(lines, lambda t: "DELTA" in t and "=" in t)
    del lines[_data_row(lines, d + 1, 0.0)]  # the alpha = 0 row of D(CDI)
    n = len(ALPHAS) - 1
    with pytest.raises(DatcomParseError, match=rf":{d + 1}: D\(CDI\) alphas \({n} rows\)"):
        read_datcom(_write(tmp_path, lines))


def test_not_datcom(tmp_path):
    p = tmp_path / "x.out"
    p.write_text("hello\nworld\n")
    with pytest.raises(DatcomParseError, match=r"x\.out:1: not a Digital DATCOM"):
        read_datcom(p)


# ------------------------------------------------------------------ DatcomSource


def test_source_box_and_protocol(src):
    assert isinstance(src, AeroSource)
    assert np.degrees(src.box.alpha) == pytest.approx((-16.0, 24.0))
    assert src.box.mach == (0.2, 0.2)
    assert np.degrees(src.box.delta_e) == pytest.approx((-40.0, 40.0))
    assert src.cbar_m == pytest.approx(14.3 * 0.3048)


def test_source_equals_tables_at_grid_points(src, out):
    s, f = out.static[0], out.flaps[0]
    A, D = np.meshgrid(s.alpha_deg, f.delta_deg, indexing="ij")
    X = np.column_stack([np.radians(A.ravel()), np.full(A.size, 0.2), np.radians(D.ravel())])
    r = src.evaluate(X)
    for k in ("CL", "CD", "Cm"):
        assert r[k].shape == (A.size,)
    CL = (s["CL"][:, None] + f["D(CL)"][None, :]).ravel()
    CD = (s["CD"][:, None] + f["D(CD MIN)"][None, :] + f.cdi).ravel()
    CM = (s["CM"][:, None] + f["D(CM)"][None, :]).ravel()
    np.testing.assert_allclose(r["CL"], CL, atol=1e-12)
    np.testing.assert_allclose(r["CD"], CD, atol=1e-12)
    np.testing.assert_allclose(r["Cm"], CM, atol=1e-12)
    # spot check by hand: alpha 10, delta 20 -> CL = .786 + .106
    x = np.radians([[10.0, 0.0, 20.0]])
    x[0, 1] = 0.2
    assert src.evaluate(x)["CL"][0] == pytest.approx(0.892, abs=1e-12)


def test_source_gradient_matches_finite_differences(src):
    rng = np.random.default_rng(5)
    lo, hi = np.array(src.box.lower), np.array(src.box.upper)
    X = lo + rng.uniform(0.05, 0.95, size=(60, 3)) * (hi - lo)
    _check_gradient_by_central_differences(src, X)


def test_source_between_neighbours(src, out):
    s, f = out.static[0], out.flaps[0]
    a = s.alpha_deg
    mid = 0.5 * (a[:-1] + a[1:])
    X = np.column_stack([np.radians(mid), np.full(mid.size, 0.2), np.zeros(mid.size)])
    r = src.evaluate(X)
    for key, col, shift in (("CL", "CL", 0.0), ("Cm", "CM", f["D(CM)"][4])):
        lo = np.minimum(s[col][:-1], s[col][1:]) + shift
        hi = np.maximum(s[col][:-1], s[col][1:]) + shift
        assert np.all((r[key] >= lo - 1e-12) & (r[key] <= hi + 1e-12)), key
        assert not np.allclose(r[key], lo) and not np.allclose(r[key], hi)
    d = f.delta_deg
    dm = 0.5 * (d[:-1] + d[1:])
    X = np.column_stack([np.zeros(dm.size), np.full(dm.size, 0.2), np.radians(dm)])
    dcl = src.evaluate(X)["CL"] - 0.037
    lo = np.minimum(f["D(CL)"][:-1], f["D(CL)"][1:])
    hi = np.maximum(f["D(CL)"][:-1], f["D(CL)"][1:])
    assert np.all((dcl >= lo - 1e-12) & (dcl <= hi + 1e-12))


def test_source_dynamic_derivatives(src, out):
    dyn = src.dynamic_derivatives()
    assert dyn == {"CLq": 9.127, "Cmq": -17.05, "CLadot": 2.005, "Cmadot": -6.131}
    other = DatcomSource(out, 0.2, dynamic_alpha=math.radians(2.0))
    assert other.dynamic_derivatives()["CLadot"] == pytest.approx(2.047)  # line 469


@pytest.mark.parametrize(
    ("point", "text"),
    [
        ((25.0, 0.2, 0.0), "alpha=25 deg"),
        ((0.0, 0.3, 0.0), "mach=0.3"),
        ((0.0, 0.2, 45.0), "delta_e=45 deg"),
    ],
)
def test_source_out_of_box(src, point, text):
    X = np.array([[0.0, 0.2, 0.0], [math.radians(point[0]), point[1], math.radians(point[2])]])
    with pytest.raises(ValueError, match=rf"point 1 \(.*{text}.* outside the valid box"):
        src.evaluate(X)


def test_source_case_selection_and_alpha_range(out):
    with pytest.raises(ValueError, match="0 DATCOM cases match mach=0.5"):
        DatcomSource(out, 0.5)
    s = DatcomSource(out, 0.2, altitude=1500 * 0.3048, alpha_range_deg=(-16.0, 19.0))
    assert math.degrees(s.box.alpha[1]) == pytest.approx(19.0)
    with pytest.raises(ValueError, match="alpha_range_deg"):
        DatcomSource(out, alpha_range_deg=(-20.0, 10.0))


def test_source_cdi_cell_centres_within_corners(src, out):
    f = out.flaps[0]
    a, d, z = f.cdi_alpha_deg, f.cdi_delta_deg, f.cdi
    am, dm = np.meshgrid(0.5 * (a[:-1] + a[1:]), 0.5 * (d[:-1] + d[1:]), indexing="ij")
    got = src._cdi(np.radians(am.ravel()), np.radians(dm.ravel())).reshape(am.shape)
    corners = np.stack([z[:-1, :-1], z[1:, :-1], z[:-1, 1:], z[1:, 1:]])
    assert np.all(got >= corners.min(axis=0) - 1e-15)
    assert np.all(got <= corners.max(axis=0) + 1e-15)
    # smooth in delta: no kink at an interior grid delta (C1 PCHIP), finite differences
    h = 1e-6
    x = np.radians(np.array([5.0, 5.0, 5.0]))
    dd = np.radians(np.array([10.0 - 1e-3, 10.0, 10.0 + 1e-3]))
    left = (src._cdi(x, dd)[1] - src._cdi(x, dd - h)[1]) / h
    right = (src._cdi(x, dd + h)[1] - src._cdi(x, dd)[1]) / h
    assert left == pytest.approx(right, rel=1e-3, abs=1e-6)


def test_fortran_exponent_and_overflow_fields(tmp_path):
    lines = synthetic_report()
    k = _data_row(lines, _header_index(lines, "ALPHA", "CD", "CL", "CM"), ALPHAS[0])
    cla, cma = _spans(lines[k])[7][2], _spans(lines[k])[8][2]  # "4.700E+00", "-1.160E+00"
    lines[k] = lines[k].replace(cla, " " + cla.replace("E", "")).replace(cma, "*" * len(cma))
    s = read_datcom(_write(tmp_path, lines)).static[0]
    assert s["CLA"][0] == float(cla)
    assert math.isnan(s["CMA"][0])


def test_two_mach_cases(tmp_path):
    lines = synthetic_report(0.2, end=False) + synthetic_report(0.3, cl_shift=-0.1)
    out = read_datcom(_write(tmp_path, lines))
    assert [c.mach for c in out.conditions] == [0.2, 0.3]
    with pytest.raises(ValueError, match="2 DATCOM cases match mach=None"):
        DatcomSource(out)
    s3 = DatcomSource(out, mach=0.3)
    assert s3.box.mach == (0.3, 0.3) and s3.flap is out.flaps[1]
    x = np.array([[math.radians(ALPHAS[0]), 0.3, 0.0]])
    cl = synthetic_tables()["CL"][0]
    assert s3.evaluate(x)["CL"][0] == pytest.approx(cl - 0.1, abs=1e-12)
    assert DatcomSource(out, mach=0.2).evaluate(x * [1, 0, 1] + [0, 0.2, 0])["CL"][0] == cl
