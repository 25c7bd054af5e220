"""Tests of the wind models (ocp.model.wind, ocp.model.wind_models) and their figures
(ocp.plots.wind)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from ocp.config import ConfigError
from ocp.model.wind import (
    WIND_MODELS,
    KWMicroburst,
    MieleWindshear,
    NoWind,
    OsegueraBowles,
    WindField,
    wind_from_config,
    wind_model_class,
    wind_schema,
)
from ocp.model.wind_models import (
    FT,
    MIELE_D,
    MIELE_E,
    RADIAL_PEAK_S,
    miele_A,
    miele_B,
    miele_dA,
    miele_dB,
    radial_shape,
)

MODELS: list[WindField] = [
    NoWind(),
    KWMicroburst(),
    KWMicroburst(KW=20.0, X1=-300.0, XL=2500.0, h_top=500.0, w_top=60.0, h_bl=25.0),
    OsegueraBowles(),
    OsegueraBowles(u_max=25.0, R=600.0, zstar=400.0, eps=50.0, x_core=1000.0),
    MieleWindshear(),
    MieleWindshear(k=0.7, x0=400.0),
]
IDS = [m.describe() for m in MODELS]


def _points(seed: int = 0, n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1000.0, 8000.0, n), rng.uniform(1.0, 900.0, n)


# ------------------------------------------------------------------ backends and API


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_float_numpy_casadi_agree(model: WindField) -> None:
    x, h = _points(1)
    wx, wh = model.wind(x, h)
    assert wx.shape == wh.shape == x.shape
    f = model.casadi_function()
    assert f.name() == "wind" and f.name_in() == ["x", "h"]
    xs, hs = ca.SX.sym("x"), ca.SX.sym("h")
    sx = ca.Function("s", [xs, hs], list(model.wind(xs, hs)))
    xm, hm = ca.MX.sym("x"), ca.MX.sym("h")
    mx = ca.Function("m", [xm, hm], list(model.wind(xm, hm)))
    for i in range(0, len(x), 7):
        fx, fh = model.wind(float(x[i]), float(h[i]))
        assert isinstance(fx, float) and isinstance(fh, float)
        assert fx == pytest.approx(wx[i], abs=1e-12) and fh == pytest.approx(wh[i], abs=1e-12)
        for fun in (f, sx, mx):
            cx, ch = fun(x[i], h[i])
            assert float(cx) == pytest.approx(fx, abs=1e-10)
            assert float(ch) == pytest.approx(fh, abs=1e-10)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_broadcasting_and_jacobian_matches_finite_differences(model: WindField) -> None:
    x = np.linspace(-500.0, 7500.0, 9)
    h = np.array([[50.0], [333.0]])
    wx, wh = model.wind(x, h)
    assert wx.shape == (2, 9) and wh.shape == (2, 9)
    jac = model.jacobian(x, h)
    assert jac.shape == (2, 9, 2, 2)
    d = 1e-3
    for k, (dx, dh) in enumerate(((d, 0.0), (0.0, d))):
        px, ph = model.wind(x + dx, h + dh)
        mx_, mh_ = model.wind(x - dx, h - dh)
        np.testing.assert_allclose(jac[..., 0, k], (px - mx_) / (2 * d), atol=1e-6)
        np.testing.assert_allclose(jac[..., 1, k], (ph - mh_) / (2 * d), atol=1e-6)
    assert model.jacobian(1000.0, 200.0).shape == (2, 2)


def test_no_wind_is_zero_everywhere() -> None:
    wx, wh = NoWind().wind(np.linspace(-1e4, 1e4, 11), 300.0)
    assert np.all(wx == 0.0) and np.all(wh == 0.0)
    assert NoWind().describe() == "none()"


def test_describe_names_parameters_and_units() -> None:
    text = KWMicroburst(KW=12.0).describe()
    assert text.startswith("microburst(") and "KW=12 m/s" in text and "XL=4000 m" in text
    assert "k=1," in MieleWindshear().describe()


# ------------------------------------------------------------------ KW/X1/XL microburst


def test_microburst_peaks_equal_kw_and_sit_at_thirds() -> None:
    m = KWMicroburst(KW=15.0, X1=1500.0, XL=4000.0)
    x = np.linspace(0.0, 7000.0, 70001)
    for h in (30.0, 300.0, 600.0):
        wx, _ = m.wind(x, h)
        assert wx.min() == pytest.approx(-15.0, rel=5e-4)  # headwind first
        assert wx.max() == pytest.approx(15.0, rel=5e-4)
        assert x[wx.argmin()] == pytest.approx(1500.0 + 4000.0 / 3.0, abs=0.2)
        assert x[wx.argmax()] == pytest.approx(1500.0 + 8000.0 / 3.0, abs=0.2)
        assert x[wx.argmin()] < x[wx.argmax()]


def test_microburst_antisymmetric_about_core_and_zero_outside() -> None:
    m = KWMicroburst()
    d = np.linspace(0.0, 2500.0, 51)
    h = 250.0
    wl, hl = m.wind(m.x_core - d, h)
    wr, hr = m.wind(m.x_core + d, h)
    np.testing.assert_allclose(wl, -wr, atol=1e-12)
    np.testing.assert_allclose(hl, hr, atol=1e-12)
    assert m.wind(m.x_core, h)[1] < -5.0  # downdraft in the core
    outside = np.array([-1e5, 0.0, m.X1, m.X1 + m.XL, 8000.0, 1e6])
    wx, wh = m.wind(outside, h)
    assert np.all(wx == 0.0) and np.all(wh == 0.0)


def test_microburst_kw_scales_linearly() -> None:
    x, h = _points(2)
    w1 = np.array(KWMicroburst(KW=10.0).wind(x, h))
    w2 = np.array(KWMicroburst(KW=25.0).wind(x, h))
    np.testing.assert_allclose(w2, 2.5 * w1, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("h_bl", [0.0, 25.0])
def test_microburst_continuity_exact(h_bl: float) -> None:
    m = KWMicroburst(h_bl=h_bl)
    x, h = _points(3, 200)
    jac = m.jacobian(x, h)
    div = jac[:, 0, 0] + jac[:, 1, 1]
    assert np.max(np.abs(div)) < 1e-12
    assert np.max(np.abs(jac[:, 0, 0])) > 1e-3  # not trivially zero


def test_microburst_ground_and_saturation() -> None:
    x = np.linspace(1500.0, 5500.0, 41)
    assert np.all(KWMicroburst().wind(x, 0.0)[1] == 0.0)
    wx_bl, wh_bl = KWMicroburst(h_bl=25.0).wind(x, 0.0)
    assert np.max(np.abs(wx_bl)) < 1e-9 and np.max(np.abs(wh_bl)) < 1e-12
    m = KWMicroburst()
    assert m.wind(m.x_core, 3000.0)[1] == pytest.approx(m.wind(m.x_core, 6000.0)[1], rel=1e-9)
    assert abs(m.wind(2833.0, 3000.0)[0]) < 1e-6  # outflow has decayed aloft


def test_microburst_c1_across_edges() -> None:
    m = KWMicroburst()
    for xe in (m.X1, m.X1 + m.XL):
        jl = m.jacobian(xe - 1e-6, 300.0)
        jr = m.jacobian(xe + 1e-6, 300.0)
        np.testing.assert_allclose(jl, jr, atol=1e-9)


def test_microburst_validation_names_parameter() -> None:
    with pytest.raises(ValueError, match=r"KWMicroburst\.XL = -5"):
        KWMicroburst(XL=-5.0)
    with pytest.raises(ValueError, match=r"KWMicroburst\.KW"):
        KWMicroburst(KW=float("nan"))
    with pytest.raises(ValueError, match=r"h_bl"):
        KWMicroburst(h_bl=-1.0)


# ------------------------------------------------------------------ Oseguera-Bowles


def test_radial_shape_smooth_at_zero() -> None:
    q = np.array([0.0, 1e-6, 9.99e-4, 1.001e-3, 0.5, 4.0])
    np.testing.assert_allclose(
        radial_shape(q), -np.expm1(-q) / np.where(q > 0, q, 1) * (q > 0) + (q == 0), rtol=1e-12
    )
    s = ca.SX.sym("q")
    d = ca.Function("d", [s], [ca.jacobian(radial_shape(s), s)])
    assert float(d(0.0)) == pytest.approx(-0.5)
    assert RADIAL_PEAK_S == pytest.approx(1.1209, abs=1e-4)


def test_oseguera_bowles_peak_outflow_radius_and_speed() -> None:
    m = OsegueraBowles(u_max=15.0, R=1000.0, zstar=200.0, eps=30.0, x_core=3500.0)
    x = np.linspace(3500.0, 7000.0, 35001)
    wx, _ = m.wind(x, m.z_peak)
    assert wx.max() == pytest.approx(15.0, rel=1e-8)
    assert (x[wx.argmax()] - 3500.0) / m.R == pytest.approx(1.1209, abs=2e-4)
    hs = np.linspace(1.0, 600.0, 5991)
    wxh, _ = m.wind(3500.0 + RADIAL_PEAK_S * m.R, hs)
    assert hs[wxh.argmax()] == pytest.approx(m.z_peak, abs=0.1)
    # headwind before the core, tailwind after it
    assert m.wind(2500.0, 100.0)[0] < 0.0 < m.wind(4500.0, 100.0)[0]


def test_oseguera_bowles_downdraft_max_on_axis_and_ground_zero() -> None:
    m = OsegueraBowles()
    x = np.linspace(0.0, 7000.0, 1401)
    for h in (50.0, 200.0, 500.0):
        _, wh = m.wind(x, h)
        assert x[wh.argmin()] == pytest.approx(m.x_core)
        assert wh.min() < 0.0
    wx, wh = m.wind(x, 0.0)
    assert np.max(np.abs(wx)) < 1e-12 and np.max(np.abs(wh)) < 1e-12


def test_oseguera_bowles_cylindrical_continuity() -> None:
    m = OsegueraBowles(u_max=20.0, R=800.0, zstar=300.0, eps=40.0)
    r, z = ca.SX.sym("r"), ca.SX.sym("z")
    u, w = m.radial(r, z)
    res = ca.jacobian(r * u, r) / r + ca.jacobian(w, z)
    f = ca.Function("res", [r, z], [res, ca.jacobian(w, z)])
    rng = np.random.default_rng(4)
    for rv, zv in zip(rng.uniform(1.0, 4000.0, 30), rng.uniform(0.0, 1000.0, 30), strict=True):
        res_v, dw = (float(v) for v in f(rv, zv))
        assert abs(res_v) < 1e-12 * max(1.0, abs(dw) * 1e3)
    # the same statement on the along-track slice: dWx/dx + dWh/dh + Wx/(x - xc) = 0
    x = np.linspace(0.0, 7000.0, 57) + 0.5
    h = np.linspace(0.0, 700.0, 57)
    jac = m.jacobian(x, h)
    wx, _ = m.wind(x, h)
    resid = jac[:, 0, 0] + jac[:, 1, 1] + wx / (x - m.x_core)
    assert np.max(np.abs(resid)) < 1e-12


def test_oseguera_bowles_lambda_roundtrip_and_validation() -> None:
    m = OsegueraBowles(u_max=12.0)
    m2 = OsegueraBowles.from_lambda(m.lam, m.R, m.zstar, m.eps, m.x_core)
    assert m2.u_max == pytest.approx(12.0, rel=1e-12)
    # at the core Wx is smooth: slope lam/2 F(h)
    f, _ = m.vertical(100.0)
    assert m.jacobian(m.x_core, 100.0)[0, 0] == pytest.approx(0.5 * m.lam * f, rel=1e-9)
    with pytest.raises(ValueError, match="zstar .* must be greater than eps"):
        OsegueraBowles(zstar=30.0, eps=30.0)
    with pytest.raises(ValueError, match=r"OsegueraBowles\.R"):
        OsegueraBowles(R=0.0)


# ------------------------------------------------------------------ Miele windshear


def test_miele_known_values() -> None:
    assert float(miele_A(2300.0)) == pytest.approx(0.0, abs=1e-12)
    assert float(miele_B(2300.0)) == pytest.approx(-51.0, abs=1e-12)
    assert float(miele_A(500.0)) == pytest.approx(-45.0, abs=1e-12)
    assert float(miele_A(4100.0)) == pytest.approx(45.0, abs=1e-12)
    assert float(miele_A(-100.0)) == -50.0 and float(miele_A(5000.0)) == 50.0
    assert float(miele_B(-100.0)) == 0.0 and float(miele_B(5000.0)) == 0.0
    # SI class at x = 2300 ft, h = 1000 ft
    m = MieleWindshear()
    wx, wh = m.wind(2300.0 * FT, 1000.0 * FT)
    assert wx == pytest.approx(0.0, abs=1e-12)
    assert wh == pytest.approx(-51.0 * FT, rel=1e-12)
    assert m.wind(2300.0 * FT, 0.0)[1] == 0.0  # Wh proportional to h


def test_miele_constants_match_published() -> None:
    # Bulirsch et al. (1991) print 6 digits, ICLOCS carries 10
    assert MIELE_D == pytest.approx(-8.02881e-8, rel=1e-6)
    assert MIELE_E == pytest.approx(6.28083e-11, rel=1e-6)
    assert MIELE_D == pytest.approx(-8.028808625e-8, rel=1e-9)
    assert MIELE_E == pytest.approx(6.280834899e-11, rel=1e-9)


@pytest.mark.parametrize("xj", [0.0, 500.0, 4100.0, 4600.0])
def test_miele_value_and_slope_continuous_at_joins(xj: float) -> None:
    d = 1e-9
    for fun, dfun in ((miele_A, miele_dA), (miele_B, miele_dB)):
        assert float(fun(xj - d)) == pytest.approx(float(fun(xj + d)), abs=1e-8)
        assert float(dfun(xj - d)) == pytest.approx(float(dfun(xj + d)), abs=1e-9)
        # one-sided finite differences from each side agree with each other
        step = 1e-3
        left = (float(fun(xj)) - float(fun(xj - step))) / step
        right = (float(fun(xj + step)) - float(fun(xj))) / step
        assert left == pytest.approx(right, abs=1e-6)


def test_miele_analytic_derivatives_match_ad() -> None:
    s = ca.SX.sym("x")
    fa = ca.Function("a", [s], [ca.jacobian(miele_A(s), s), ca.jacobian(miele_B(s), s)])
    for xv in np.linspace(-200.0, 4800.0, 101):
        da, db = (float(v) for v in fa(xv))
        assert float(miele_dA(xv)) == pytest.approx(da, abs=1e-12)
        assert float(miele_dB(xv)) == pytest.approx(db, abs=1e-12)


def test_miele_k_scaling_and_offset() -> None:
    x, h = _points(5)
    w1 = np.array(MieleWindshear(k=1.0).wind(x, h))
    w2 = np.array(MieleWindshear(k=0.4).wind(x, h))
    np.testing.assert_allclose(w2, 0.4 * w1, rtol=1e-12, atol=1e-15)
    shifted = np.array(MieleWindshear(x0=300.0).wind(x + 300.0, h))
    np.testing.assert_allclose(shifted, w1, atol=1e-9)
    with pytest.raises(ValueError, match=r"MieleWindshear\.k"):
        MieleWindshear(k=-1.0)


# ------------------------------------------------------------------ config


def test_config_defaults_and_models() -> None:
    m = wind_from_config(None)
    assert m == KWMicroburst(KW=15.0, X1=1500.0, XL=4000.0)
    assert isinstance(wind_from_config({"model": "none"}), NoWind)
    ob = wind_from_config({"model": "oseguera_bowles", "R": "1.2 km", "x_core": 3000})
    assert ob == OsegueraBowles(R=1200.0, x_core=3000.0)
    assert wind_from_config({"model": "miele", "k": 0.5}) == MieleWindshear(k=0.5)


def test_config_units_kt() -> None:
    m = wind_from_config({"model": "microburst", "KW": "30 kt", "XL": {"value": 2, "unit": "nmi"}})
    assert isinstance(m, KWMicroburst)
    assert m.KW == pytest.approx(30 * 1852.0 / 3600.0)
    assert m.XL == pytest.approx(3704.0)


@pytest.mark.parametrize(
    ("table", "pattern"),
    [
        ({"model": "microburst", "KX": 3.0}, r"wind\.KX: unknown key"),
        ({"model": "microburst", "KW": "15 deg"}, r"wind\.KW: wrong unit"),
        (
            {"model": "microburst", "KW": 500.0},
            r"wind\.KW: value 500.0 m/s out of range; allowed \[0, 100\] m/s",
        ),
        ({"model": "microburst", "XL": -1.0}, r"wind\.XL"),
        ({"model": "tornado"}, r"wind\.model: value 'tornado' not allowed"),
        ({"model": "miele", "KW": 15.0}, r"wind\.KW: unknown key"),
        ({"model": "oseguera_bowles", "zstar": 20.0, "eps": 30.0}, r"wind: .*zstar"),
    ],
)
def test_config_errors_name_the_key(table: dict, pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern) as info:
        wind_from_config(table)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("model", [m for m in WIND_MODELS if m != "none"])
def test_class_ranges_are_the_config_ranges(model: str) -> None:
    """One declaration: the constructor rejects exactly what the [wind] table rejects."""
    cls = wind_model_class(model)
    assert set(wind_schema(model)) == {f for f in cls().parameters()}
    for name, spec in wind_schema(model).items():
        assert getattr(cls(), name) == spec.default  # SI units: unit = declared unit
        for bad in (spec.lo - 1e-3 * max(1.0, abs(spec.lo)), spec.hi * 1.001 + 1e-3):
            with pytest.raises(ValueError, match=rf"{cls.__name__}\.{name} = "):
                cls(**{name: bad})
            with pytest.raises(ConfigError, match=rf"wind\.{name}: value .* out of range"):
                wind_from_config({"model": model, name: bad})


def test_microburst_h_top_range_is_the_schema_range() -> None:
    KWMicroburst(h_top=1.0, w_top=1.0)
    pattern = r"KWMicroburst\.h_top = 0\.5 out of range; allowed \[1, 100000\] m"
    with pytest.raises(ValueError, match=pattern):
        KWMicroburst(h_top=0.5)


def test_config_prefix_is_used() -> None:
    with pytest.raises(ConfigError, match=r"case\.wind\.KW"):
        wind_from_config({"KW": -1.0}, prefix="case.wind")


# ------------------------------------------------------------------ plots


@pytest.mark.parametrize(("suffix", "kind"), [(".png", "quiver"), (".svg", "streamlines")])
def test_plot_writes_file(tmp_path, suffix: str, kind: str) -> None:
    from ocp.plots.wind import plot_wind_field

    out = plot_wind_field(
        OsegueraBowles(),
        (0.0, 7000.0),
        (0.0, 600.0),
        tmp_path / f"f{suffix}",
        kind=kind,
        glide_path=(0.0, 370.0, -math.radians(3.0)),
        n_grid=40,
    )
    data = out.read_bytes()
    assert len(data) > 5000
    if suffix == ".png":
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
    else:
        assert b"<svg" in data[:2000]


def test_plot_rejects_bad_arguments(tmp_path) -> None:
    from ocp.plots.wind import glide_path_altitude, plot_wind_field

    with pytest.raises(ValueError, match="png or .svg"):
        plot_wind_field(NoWind(), (0, 1), (0, 1), tmp_path / "f.jpg")
    with pytest.raises(ValueError, match="kind"):
        plot_wind_field(NoWind(), (0, 1), (0, 1), tmp_path / "f.png", kind="arrows")
    with pytest.raises(ValueError, match="x_range"):
        plot_wind_field(NoWind(), (1, 0), (0, 1), tmp_path / "f.png")
    h = glide_path_altitude(np.array([0.0, 1000.0]), (0.0, 300.0, math.radians(3.0)))
    assert h[1] == pytest.approx(300.0 - 1000.0 * math.tan(math.radians(3.0)))


def test_regions() -> None:
    assert NoWind().region() is None
    assert KWMicroburst(X1=100.0, XL=900.0).region() == (100.0, 1000.0)
    assert OsegueraBowles(R=500.0, x_core=2000.0).region() == (500.0, 3500.0)
    lo, hi = MieleWindshear(x0=10.0).region()
    assert lo == 10.0 and hi == pytest.approx(10.0 + 4600 * FT)
