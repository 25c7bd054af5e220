"""Gradient-enhanced Kriging in the aero database (setting ``gradient``): sources with
exact derivatives, the per-output LOO choice, the export, the cache key, bad values."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ocp.aero.base import gradient_use, source_gradient
from ocp.aero.build import build_database, get_database, make_source
from ocp.aero.cache import CACHE_ENV, cache_dir, cache_key, source_fingerprint
from ocp.aero.database import AeroDatabase, DatabaseSettings
from ocp.aero.jsbsim_source import JSBSimAeroSource
from ocp.aero.sources import CallableSource
from ocp.aero.validation import validate_database
from ocp.model.aero_box import COEFFICIENTS, AeroBox

DATCOM = Path(__file__).resolve().parents[4] / "shared" / "data" / "datcom" / "B-737.out"
BOX = AeroBox(alpha=(-0.1, 0.25), mach=(0.2, 0.2), delta_e=(-0.3, 0.3))
N = {"n_initial": 12, "n_max": 12}  # the Latin hypercube only: same samples in every mode


def _analytic(a, m, d):
    """Smooth coefficients written with CasADi operations (numbers and SX alike)."""
    return (
        0.3 + 5.0 * a + 0.4 * d - 8.0 * a**3 + 0.1 * ca.sin(6.0 * a),
        0.03 + 0.05 * (0.2 + 5.0 * a) ** 2 + 0.1 * d**2,
        -0.05 - 1.2 * a - 1.5 * d + 0.3 * ca.sin(4.0 * a) * ca.cos(3.0 * d),
    )


def _analytic_numpy(a, m, d):
    """:func:`_analytic` on NumPy arrays (a source without derivatives)."""
    return (
        0.3 + 5.0 * a + 0.4 * d - 8.0 * a**3 + 0.1 * np.sin(6.0 * a),
        0.03 + 0.05 * (0.2 + 5.0 * a) ** 2 + 0.1 * d**2,
        -0.05 - 1.2 * a - 1.5 * d + 0.3 * np.sin(4.0 * a) * np.cos(3.0 * d),
    )


@pytest.fixture(autouse=True)
def _no_user_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))


@pytest.fixture(scope="module")
def analytic() -> CallableSource:
    return CallableSource("analytic", _analytic, BOX, gradient="casadi")


@pytest.fixture(scope="module")
def built(analytic) -> dict[str, AeroDatabase]:
    return {g: build_database(analytic, gradient=g, **N) for g in ("off", "auto", "on")}


def _grid_rmse(db: AeroDatabase, src) -> np.ndarray:
    X = np.random.default_rng(11).uniform(db.box.lower, db.box.upper, size=(400, 3))
    ex = src.evaluate(X)
    E = np.column_stack([ex[c] for c in COEFFICIENTS])
    return np.sqrt(np.mean((db.predict(X) - E) ** 2, axis=0)) / np.ptp(E, axis=0)


def test_sources_declare_their_derivatives(analytic):
    X = np.array([[0.1, 0.2, 0.1], [0.0, 0.2, -0.2]])
    ex, ref = analytic.evaluate(X), _analytic_numpy(X[:, 0], X[:, 1], X[:, 2])
    for k, c in enumerate(COEFFICIENTS):
        np.testing.assert_allclose(ex[c], ref[k], rtol=1e-14, atol=1e-15)
    g = analytic.gradient(X)
    # d Cm / d alpha and d delta_e at the first point, by hand
    assert g["Cm"][0, 0] == pytest.approx(-1.2 + 1.2 * np.cos(0.4) * np.cos(0.3))
    assert g["Cm"][0, 2] == pytest.approx(-1.5 - 0.9 * np.sin(0.4) * np.sin(0.3))
    assert np.all(g["CL"][:, 1] == 0.0)  # no Mach dependence
    assert source_gradient(analytic) is not None
    plain = CallableSource("plain", lambda a, m, d: (a, a * a, -a), BOX)
    assert source_gradient(plain) is None and not plain.has_gradient
    with pytest.raises(ValueError, match="no exact derivatives"):
        plain.gradient(X)
    assert source_gradient(JSBSimAeroSource()) is None
    explicit = CallableSource(
        "explicit",
        lambda a, m, d: (a, a * a, -a),
        BOX,
        gradient=lambda a, m, d: (np.ones((a.size, 3)), np.zeros(3), np.zeros((a.size, 3))),
    )
    with pytest.raises(ValueError, match=r"dCD of shape \(3,\)"):
        explicit.gradient(X)
    with pytest.raises(ValueError, match="gradient='yes'"):
        CallableSource("bad", _analytic, BOX, gradient="yes")
    # the fingerprint follows the gradient, and a source without one keeps its old one
    assert source_fingerprint(analytic) != source_fingerprint(
        CallableSource("analytic", _analytic, BOX)
    )


def test_gek_is_chosen_where_it_wins(built, analytic):
    db = built["auto"]
    sel = db.selection
    assert sel is not None and db.settings.gradient == "auto"
    for k, name in enumerate(sel.choice):
        other = "gek" if name == "kriging" else "kriging"
        assert sel.loo_rmse_pct[name][k] <= sel.loo_rmse_pct[other][k]
        assert db.loo_rmse_pct[k] == sel.loo_rmse_pct[name][k]
    # smooth functions, exact slopes at 12 samples: GEK wins every output, by far
    assert db.output_models == ("gek", "gek", "gek")
    off = _grid_rmse(built["off"], analytic)
    auto = _grid_rmse(db, analytic)
    assert np.all(auto < 0.2 * off), (auto, off)
    assert "model gek" in db.summary() and "gek" in db.summary()
    rep = validate_database(db, analytic, n_grid=20)
    assert rep["outputs"]["CL"]["loo_rmse_pct"] == db.loo_rmse_pct[0]


def test_exported_gek_function_has_exact_derivatives(built):
    db = built["auto"]
    f = db.aero().function
    x = ca.SX.sym("x", 3)
    jac = ca.Function("j", [x], [ca.jacobian(ca.vertcat(*f(x[0], x[1], x[2])), x)])
    rng = np.random.default_rng(3)
    h = 1e-4 * (BOX.upper - BOX.lower)
    P = rng.uniform(BOX.lower, BOX.upper, size=(5, 3))
    for p in P:
        J = np.asarray(jac(p))
        for j in (0, 2):  # Mach is fixed in the box
            e = np.zeros(3)
            e[j] = h[j]
            fp = np.array([float(v) for v in f(*(p + e))])
            fm = np.array([float(v) for v in f(*(p - e))])
            np.testing.assert_allclose(J[:, j], (fp - fm) / (2 * h[j]), rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(
        np.column_stack([np.asarray(v).ravel() for v in f.map(5)(*P.T[:, None, :])]),
        db.predict(P),
        rtol=0,
        atol=1e-10,
    )
    # gradient-enhanced: the exported slopes at the samples are the source's
    grad = db.selection.models["gek"].dy_train_  # (n, 3 outputs, 2 free inputs)
    for i in range(3):
        J = np.asarray(jac(db.X[i]))[:, [0, 2]]
        np.testing.assert_allclose(J, grad[i], rtol=1e-4, atol=1e-4 * np.abs(grad).max())


def test_off_is_ordinary_kriging(built, analytic):
    off, auto, on = built["off"], built["auto"], built["on"]
    assert off.selection is None and off.output_models == ("kriging",) * 3
    np.testing.assert_array_equal(off.X, auto.X)  # the same samples in every mode
    X = np.random.default_rng(5).uniform(BOX.lower, BOX.upper, size=(50, 3))
    free = np.asarray(off.free)
    np.testing.assert_array_equal(off.predict(X), off.model.predict(X[:, free]))
    np.testing.assert_array_equal(
        off.predict(X), auto.selection.models["kriging"].predict(X[:, free])
    )
    assert on.output_models == ("gek", "gek", "gek")
    assert on.selection.loo_rmse_pct == auto.selection.loo_rmse_pct
    # a source without derivatives: "auto" is "off", same key, same database
    plain = CallableSource("plain", _analytic_numpy, BOX)
    a = build_database(plain, **N)
    o = build_database(plain, gradient="off", **N)
    assert a.selection is None and a.settings.gradient == "off"
    np.testing.assert_array_equal(a.predict(X), o.predict(X))


def test_a_rough_gek_output_is_left_to_kriging(analytic, monkeypatch):
    import ocp.aero.build as build
    from surrogate import NotSmoothError, SmoothnessReport

    def rough_cd(model):  # the smoothness check of the GEK model fails for CD only
        return SmoothnessReport(
            max_error=np.array([0.0, 1e-6, 0.0]), step=1e-6, n_points=32, tol=1e-8
        )

    monkeypatch.setattr(build, "check_smoothness", rough_cd)
    db = build_database(analytic, **N)
    assert db.output_models == ("gek", "kriging", "gek")
    assert db.selection.loo_rmse_pct["gek"][1] < db.selection.loo_rmse_pct["kriging"][1]
    assert db.loo_rmse_pct[1] == db.selection.loo_rmse_pct["kriging"][1]
    assert "output 1: gek not a candidate (its CasADi mean is not smooth" in db.summary()
    with pytest.raises(NotSmoothError, match="gradient='on': CD: its CasADi mean is not smooth"):
        build_database(analytic, gradient="on", **N)


def test_cache_key_and_round_trip(analytic):
    base = DatabaseSettings()
    jsb = JSBSimAeroSource()
    # no derivatives: the key does not depend on the setting (the keys built before it)
    assert cache_key(jsb, base) == cache_key(jsb, DatabaseSettings(gradient="off"))
    keys = {cache_key(analytic, DatabaseSettings(gradient=g)) for g in ("auto", "on", "off")}
    assert len(keys) == 3
    db = get_database(analytic, DatabaseSettings(**N))
    assert db.selection is not None and (cache_dir() / f"{db.key}.npz").is_file()
    again = get_database(analytic, DatabaseSettings(**N))
    assert again.build_time_s == db.build_time_s  # loaded, not rebuilt
    assert again.output_models == db.output_models and again.settings == db.settings
    assert again.selection.loo_rmse_pct == db.selection.loo_rmse_pct
    assert again.selection.notes == db.selection.notes
    X = np.random.default_rng(2).uniform(BOX.lower, BOX.upper, size=(30, 3))
    m1, s1 = db.predict(X, return_std=True)
    m2, s2 = again.predict(X, return_std=True)
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(s1, s2)
    assert again.aero()(0.05, 0.2, -0.1, 0.0, 0.0, None) == db.aero()(0.05, 0.2, -0.1, 0.0, 0.0)


def test_bad_values_are_refused(analytic, tmp_path):
    from ocp.config import ConfigError
    from ocp.scenario import load_scenario

    with pytest.raises(ValueError, match=r"^gradient='yes': allowed 'auto', 'on' or 'off'$"):
        build_database(analytic, gradient="yes", **N)
    with pytest.raises(ValueError, match="gradient='yes'"):
        DatabaseSettings(gradient="yes")
    with pytest.raises(ValueError, match="gives no exact derivatives"):
        build_database(JSBSimAeroSource(), gradient="on", **N)
    with pytest.raises(ValueError, match="gives no exact derivatives"):
        gradient_use(JSBSimAeroSource(), "on")
    toml = tmp_path / "s.toml"
    toml.write_text('[aero]\ngradient = "maybe"\n')
    with pytest.raises(ConfigError) as exc:
        load_scenario(toml)
    msg = str(exc.value)
    assert "\n" not in msg and "aero.gradient" in msg and "'maybe'" in msg
    assert "'auto', 'on', 'off'" in msg
    toml.write_text('[aero]\ngradient = "on"\n')  # the default source is JSBSim
    with pytest.raises(ConfigError, match="aero.gradient: value 'on' needs a source"):
        load_scenario(toml)


@pytest.mark.skipif(not DATCOM.is_file(), reason="shared DATCOM data absent")
def test_datcom_database_with_gradients():
    src, box = make_source("datcom", DATCOM)
    assert source_gradient(src) is not None
    n = {"n_initial": 20, "n_max": 20}
    off = build_database(src, box=box, gradient="off", **n)
    auto = build_database(src, box=box, **n)
    np.testing.assert_array_equal(off.X, auto.X)
    sel = auto.selection
    assert sel is not None and auto.settings.gradient == "auto"
    for k, name in enumerate(sel.choice):
        assert sel.loo_rmse_pct[name][k] == min(v[k] for v in sel.loo_rmse_pct.values())
    np.testing.assert_allclose(sel.loo_rmse_pct["kriging"], off.loo_rmse_pct)
    r_off = validate_database(off, src, n_grid=30)["outputs"]
    r_auto = validate_database(auto, src, n_grid=30)["outputs"]
    for k, c in enumerate(COEFFICIENTS):
        if sel.choice[k] == "gek":  # where the LOO chose it, it is also better on the grid
            assert r_auto[c]["grid_rmse_pct"] < r_off[c]["grid_rmse_pct"], c
        else:
            assert r_auto[c]["grid_rmse_pct"] == r_off[c]["grid_rmse_pct"], c
    assert "gek" in sel.choice


@pytest.mark.skipif(not DATCOM.is_file(), reason="shared DATCOM data absent")
@pytest.mark.parametrize("gradient", ["auto", "off"])
def test_scenario_gradient_reaches_the_database(tmp_path, gradient):
    from ocp.scenario import load_scenario

    toml = tmp_path / "s.toml"
    toml.write_text(
        f'[aero]\nsource = "datcom"\nfile = "{DATCOM}"\nn_initial = 12\nn_max = 12\n'
        f'gradient = "{gradient}"\ncache = false\n'
    )
    db = load_scenario(toml).database()
    assert db.settings.gradient == gradient
    assert (db.selection is None) == (gradient == "off")
