"""The Kriging aerodynamic database: build, cache, KrigingAero, validation, trim, plots."""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ocp.aero.build import build_database, get_database, make_source, source_warp
from ocp.aero.cache import CACHE_ENV, cache_dir, cache_key, source_fingerprint
from ocp.aero.database import AeroDatabase, DatabaseSettings
from ocp.aero.jsbsim_source import JSBSimAeroSource
from ocp.aero.kriging_aero import KrigingAero, database_aircraft
from ocp.aero.plots import plot_coefficient_curves, plot_database_loo, plot_error_map
from ocp.aero.sources import CallableSource
from ocp.aero.validation import error_map, validate_database
from ocp.landing.config import with_aero_box
from ocp.landing.envelope import default_envelope
from ocp.landing.problem import LandingOptions
from ocp.model.aero_box import AeroBox

REPO = Path(__file__).resolve().parents[3]
DATCOM = Path(__file__).resolve().parents[4] / "shared" / "data" / "datcom" / "B-737.out"
SMALL = {"n_initial": 15, "n_max": 25, "target_loo_pct": 0.01}  # the budget binds


class CountingSource:
    """Wraps a source and counts the points it evaluates."""

    def __init__(self, inner) -> None:
        self.inner, self.name, self.box, self.calls = inner, inner.name, inner.box, 0

    def evaluate(self, X):
        self.calls += len(np.atleast_2d(X))
        return self.inner.evaluate(X)

    def dynamic_derivatives(self):
        return self.inner.dynamic_derivatives()

    def fingerprint(self) -> str:
        return source_fingerprint(self.inner)


def _smooth_fn(a, m, d):
    return (
        0.2 + 5.0 * a + 0.4 * d,
        0.03 + 0.05 * (0.2 + 5 * a) ** 2 + 0.1 * d**2,
        -0.05 - 1.2 * a - 1.5 * d + 0.3 * np.sin(2 * a),
    )


SMOOTH_BOX = AeroBox(alpha=(-0.1, 0.25), mach=(0.2, 0.2), delta_e=(-0.3, 0.3))


@pytest.fixture(autouse=True)
def _no_user_cache(tmp_path, monkeypatch):
    """Never touch the user's cache: every test gets its own cache root."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))


@pytest.fixture(scope="module")
def src() -> JSBSimAeroSource:
    return JSBSimAeroSource()


@pytest.fixture(scope="module")
def small_db(src) -> AeroDatabase:
    return build_database(src, **SMALL)


@pytest.fixture(scope="module")
def db60(src, tmp_path_factory) -> AeroDatabase:
    """The default database (30 + 5 x 6 samples), about 5 s."""
    return get_database(src, directory=tmp_path_factory.mktemp("cache60"))


@pytest.fixture(scope="module")
def ac():
    from ocp.jsbsim.b737 import load_jsbsim_737

    return load_jsbsim_737()


# ------------------------------------------------------------------------------ build
def test_build_records_and_interpolates(small_db, src):
    db = small_db
    assert db.n_samples == 25 and db.X.shape == (25, 3) and db.Y.shape == (25, 3)
    assert db.rounds[0].n_samples == 15 and db.rounds[-1].n_samples == 25
    assert db.stop_reason in ("budget", "target")
    assert np.all(db.box.contains(db.X))
    exact = src.evaluate(db.X)
    Y = np.column_stack([exact[c] for c in ("CL", "CD", "Cm")])
    np.testing.assert_allclose(db.Y, Y, rtol=0, atol=1e-10)  # rounded to SOURCE_DECIMALS
    # an interpolant (nugget 1e-10 here): the means reproduce the samples
    assert max(db.nugget) <= 1e-9
    err = np.abs(db.predict(db.X) - db.Y) / np.ptp(db.Y, axis=0)
    assert err.max() < 1e-5
    aero = db.aero()
    CL, CD, Cm = aero.static(db.X[:, 0], db.X[:, 1], db.X[:, 2])
    np.testing.assert_allclose(np.column_stack([CL, CD, Cm]), db.predict(db.X), atol=1e-12)
    assert db.dynamic == src.dynamic_derivatives()
    assert len(db.loo_rmse_pct) == 3 and all(v > 0 for v in db.condition_number)
    assert "LOO RMSE" in db.summary()


def test_bad_settings_and_box(src):
    with pytest.raises(ValueError, match="n_max"):
        build_database(src, n_initial=20, n_max=10)
    with pytest.raises(ValueError, match="target_loo_pct"):
        build_database(src, target_loo_pct=0.0)
    with pytest.raises(ValueError, match="kernel"):
        build_database(src, kernel="cubic")
    big = AeroBox(alpha=(-0.5, 0.2), mach=src.box.mach, delta_e=src.box.delta_e)
    with pytest.raises(ValueError, match="not inside the box"):
        build_database(src, box=big, **SMALL)
    fixed = AeroBox(alpha=(0.1, 0.1), mach=(0.2, 0.2), delta_e=(0.0, 0.0))
    with pytest.raises(ValueError, match="no free coordinate"):
        build_database(src, box=fixed, **SMALL)


def test_fixed_coordinate_is_dropped():
    src = CallableSource(
        "smooth", _smooth_fn, SMOOTH_BOX, {"CLq": 4.0, "Cmq": -20.0, "CLadot": 1.5, "Cmadot": -6.0}
    )
    db = build_database(src, n_initial=12, n_max=22, k_per_round=5)
    assert db.free == (True, False, True)
    assert db.model.n_features_in_ == 2
    assert np.all(db.X[:, 1] == 0.2)
    aero = db.aero()
    # the exported function still takes (alpha, mach, delta_e) and ignores the fixed Mach
    assert aero.static(0.05, 0.2, 0.1) == aero.static(0.05, 0.7, 0.1)
    rep = validate_database(db, src, n_grid=30)
    assert rep["machs"] == [0.2]
    for c in ("CL", "CD", "Cm"):
        assert rep["outputs"][c]["grid_rmse_pct"] < 0.05, c  # smooth function: tiny error
    # dynamic terms: CLq, Cmq, Cmadot added; CLadot dropped
    CL0, CD0, Cm0 = aero(0.05, 0.2, 0.1, 0.0, 0.0, None)
    CL1, CD1, Cm1 = aero(0.05, 0.2, 0.1, 0.01, 0.02, None)
    assert CL1 - CL0 == pytest.approx(4.0 * 0.01)
    assert CD1 == CD0
    assert Cm1 - Cm0 == pytest.approx(-20.0 * 0.01 - 6.0 * 0.02)
    assert aero.dynamic_derivatives()["CLadot"] == 0.0


# ------------------------------------------------------------------------------ accuracy
def test_grid_error_of_default_jsbsim_database(db60, src):
    """The accuracy targets on the default database (hinge warp at the 737's breakpoints):
    grid RMSE CD <= 0.3 % and max <= 1.5 %, CL and Cm RMSE <= 0.1 %, cond(R) < 1e10.
    Measured (JSBSim 1.3.3, seed 0, stops on the LOO target at 35 samples): CL 0.050 %,
    CD 0.093 % (max 0.53 %), Cm 0.018 %."""
    assert db60.n_samples <= 60 and db60.settings.warp == "auto"
    assert db60.model.warp is not None and db60.model.warp.n_hinges == 4
    rep = validate_database(db60, src, n_grid=50)
    out = rep["outputs"]
    assert out["CD"]["grid_rmse_pct"] <= 0.3
    assert out["CD"]["grid_max_err_pct"] <= 1.5
    assert out["CL"]["grid_rmse_pct"] <= 0.1
    assert out["Cm"]["grid_rmse_pct"] <= 0.1
    for c in ("CL", "CD", "Cm"):
        assert 0.0 < out[c]["loo_rmse_pct"] < 1.0
        assert 1.0 < out[c]["cond"] < 1e10


def test_without_warp_the_kinks_cost_accuracy(src, tmp_path):
    """The knob: the same budget without the hinge features misses the CD target by 3x
    (measured CD grid RMSE 0.90 %, max 4.5 %; 0.093 % / 0.53 % with the warp)."""
    db = get_database(src, DatabaseSettings(warp="none"), directory=tmp_path)
    assert db.model.warp is None and db.n_samples == 60
    out = validate_database(db, src, n_grid=50)["outputs"]
    assert out["CD"]["grid_rmse_pct"] > 0.6 and out["CD"]["grid_max_err_pct"] > 3.0


def test_jsbsim_breakpoints_and_warp(src):
    """The 737's corners: CLalpha at alpha 0 and 0.23 rad, CD0 at -0.26, 0 and 0.26 rad,
    |delta_e| at 0, CDmach at Mach 0.79 and 1.1; inside the default box (alpha -8..16
    deg, Mach 0.15..0.30) the alpha corners but -0.26 and delta_e = 0."""
    bps = src.breakpoints()
    assert set(bps) == {0, 1, 2}
    np.testing.assert_allclose(bps[1], (0.79, 1.1))
    np.testing.assert_allclose(bps[0], (-0.26, 0.0, 0.23, 0.26))
    assert bps[2] == (0.0,)
    warp = source_warp(src, src.box)
    assert warp.columns == (0, 0, 0, 2)
    np.testing.assert_allclose(warp.breakpoints, (0.0, 0.23, 0.26, 0.0))
    # a fixed Mach is dropped from the fitted inputs: delta_e becomes column 1
    box = AeroBox(alpha=(-0.1, 0.1), mach=(0.2, 0.2), delta_e=(-0.3, 0.3))
    warp = source_warp(src, box)
    assert warp.columns == (0, 1) and warp.breakpoints == (0.0, 0.0)
    # a source without breakpoints() gets no warp
    smooth = CallableSource("smooth", _smooth_fn, SMOOTH_BOX, {})
    assert source_warp(smooth, SMOOTH_BOX) is None


def test_envelope_errors_are_taken_along_the_points(small_db, src):
    """trajectory_* figures are the errors at the given points (clipped to the box, the
    clipped ones counted), in percent of the grid's exact range."""
    pts = np.array([[0.02, 0.2, -0.05], [0.05, 0.21, 0.0], [0.9, 0.2, 0.0]])  # last: alpha out
    rep = validate_database(small_db, src, n_grid=10, envelope=pts)
    assert rep["envelope_points"] == 3 and rep["envelope_outside_box"] == 1
    clipped = np.clip(pts, small_db.box.lower, small_db.box.upper)
    exact = src.evaluate(clipped)
    err = small_db.predict(clipped) - np.column_stack([exact[c] for c in ("CL", "CD", "Cm")])
    grid = error_map(small_db, src, n_grid=10)
    for i, c in enumerate(("CL", "CD", "Cm")):
        expect = 100.0 * np.sqrt(np.mean(err[:, i] ** 2)) / grid.exact_range[i]
        assert rep["outputs"][c]["trajectory_rmse_pct"] == pytest.approx(expect, rel=1e-9)
    with pytest.raises(ValueError, match="envelope must have shape"):
        validate_database(small_db, src, n_grid=10, envelope=np.zeros((4, 2)))


@pytest.mark.slow
def test_default_envelope_error_of_the_default_database(db60, src):
    """Along the default optimum (1201 points every 0.05 s) the default database is within
    0.1 % of range (measured CL 0.023 %, CD 0.037 %, Cm 0.004 %; without the warp CD is
    0.73 % off there, the 3.4 m of the JSBSim replay)."""
    env = default_envelope()
    assert env.shape[1] == 3 and env.shape[0] > 1000
    assert np.all(src.box.contains(env))
    out = validate_database(db60, src, n_grid=20, envelope=env)["outputs"]
    for c in ("CL", "CD", "Cm"):
        assert out[c]["trajectory_rmse_pct"] < 0.1, (c, out[c])


def test_error_map_shapes(small_db, src):
    em = error_map(small_db, src, n_grid=7, mach=0.2)
    assert em.exact.shape == em.predicted.shape == em.std.shape == (7, 7, 3)
    assert em.alpha[0] == pytest.approx(src.box.alpha[0]) and em.mach == 0.2
    assert np.all(em.std >= 0.0) and np.all(np.isfinite(em.error))
    with pytest.raises(ValueError, match="outside the database's Mach range"):
        error_map(small_db, src, n_grid=7, mach=0.5)


# ------------------------------------------------------------------------------ cache
def test_cache_round_trip_does_not_call_the_source(src, tmp_path):
    counting = CountingSource(src)
    db = get_database(counting, DatabaseSettings(**SMALL))
    assert counting.calls == 25
    path = cache_dir() / f"{db.key}.npz"
    assert path.is_file() and path.is_relative_to(tmp_path)
    again = get_database(counting, DatabaseSettings(**SMALL))
    assert counting.calls == 25  # loaded, not rebuilt
    X = np.random.default_rng(1).uniform(src.box.lower, src.box.upper, size=(40, 3))
    m1, s1 = db.predict(X, return_std=True)
    m2, s2 = again.predict(X, return_std=True)
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_array_equal(db.X, again.X)
    assert again.rounds == db.rounds and again.settings == db.settings
    assert again.loo_rmse_pct == db.loo_rmse_pct and again.box == db.box
    a1, a2 = db.aero(), again.aero()
    assert a1(0.05, 0.2, -0.1, 0.01, 0.0, None) == a2(0.05, 0.2, -0.1, 0.01, 0.0, None)
    get_database(counting, DatabaseSettings(**SMALL), rebuild=True)
    assert counting.calls == 50
    get_database(counting, DatabaseSettings(**SMALL), cache=False)
    assert counting.calls == 75


def test_get_database_takes_the_settings_object(src, tmp_path):
    with pytest.raises(TypeError, match=r"^settings must be a DatabaseSettings, got int$"):
        get_database(src, 30, directory=tmp_path)


def test_corrupt_cache_file_is_rebuilt(src):
    counting = CountingSource(src)
    db = get_database(counting, DatabaseSettings(**SMALL))
    path = cache_dir() / f"{db.key}.npz"
    path.write_bytes(b"not a database")
    with pytest.warns(UserWarning, match="rebuilding"):
        get_database(counting, DatabaseSettings(**SMALL))
    assert counting.calls == 50
    assert AeroDatabase.load(path).key == db.key
    with pytest.raises(ValueError, match="not an aero database"):
        AeroDatabase.load(path.with_name("x.npz"))


def test_cache_key_changes_with_settings(src):
    base = DatabaseSettings()
    k0 = cache_key(src, base)
    assert k0 == cache_key(JSBSimAeroSource(), DatabaseSettings())
    changes = [
        {"n_initial": 20},
        {"n_max": 80},
        {"k_per_round": 4},
        {"target_loo_pct": 0.2},
        {"seed": 1},
        {"kernel": "matern52"},
    ]
    keys = {cache_key(src, DatabaseSettings(**{**base.__dict__, **c})) for c in changes}
    assert len(keys) == len(changes) and k0 not in keys
    sub = AeroBox(alpha=(-0.1, 0.2), mach=src.box.mach, delta_e=src.box.delta_e)
    assert cache_key(src, base, box=sub) != k0
    assert cache_key(src, base, fingerprint="other data") != k0
    assert cache_key(JSBSimAeroSource(h_agl_m=300.0), base) != k0


def test_default_cache_is_outside_the_repo(monkeypatch, tmp_path):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "landing-opt" / "aero"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "landing-opt" / "aero"
    assert not cache_dir().is_relative_to(REPO)


def test_fingerprint_follows_callable_code():
    a = CallableSource("f", _smooth_fn, SMOOTH_BOX)
    b = CallableSource("f", lambda a, m, d: _smooth_fn(a, m, 2 * d), SMOOTH_BOX)
    assert source_fingerprint(a) == source_fingerprint(CallableSource("f", _smooth_fn, SMOOTH_BOX))
    assert source_fingerprint(a) != source_fingerprint(b)


# ------------------------------------------------------------------------------ KrigingAero
def test_kriging_aero_floats_numpy_sx_mx(small_db):
    aero = small_db.aero()
    pts = [
        (0.05, 0.2, -0.1, 0.01, 0.02),
        (-0.1, 0.27, 0.25, -0.02, 0.0),
        (0.2, 0.16, 0.0, 0.0, -0.01),
    ]
    floats = np.array([aero(*p, None) for p in pts])
    arr = np.array(aero(*(np.array(c) for c in zip(*pts, strict=True)), None)).T
    np.testing.assert_allclose(arr, floats, rtol=0, atol=1e-14)
    for sym in (ca.SX, ca.MX):
        z = sym.sym("z", 5)
        out = aero(z[0], z[1], z[2], z[3], z[4], None)
        assert all(isinstance(o, sym) for o in out)
        f = ca.Function("f", [z], [ca.vertcat(*out)])
        got = np.array([np.asarray(f(p)).ravel() for p in pts])
        np.testing.assert_allclose(got, floats, rtol=0, atol=1e-13)
    # a 2-D grid broadcasts
    A, D = np.meshgrid(np.linspace(-0.1, 0.2, 4), np.linspace(-0.2, 0.2, 3))
    CL, CD, Cm = aero(A, 0.2, D, 0.0, 0.0, None)
    assert CL.shape == CD.shape == Cm.shape == (3, 4)
    assert CL[1, 2] == pytest.approx(aero(A[1, 2], 0.2, D[1, 2], 0.0, 0.0, None)[0], abs=1e-14)


def test_exported_derivatives_match_finite_differences(small_db):
    f = small_db.aero().function
    x = ca.SX.sym("x", 3)
    jac = ca.Function("j", [x], [ca.jacobian(ca.vertcat(*f(x[0], x[1], x[2])), x)])
    rng = np.random.default_rng(3)
    box = small_db.box
    for p in rng.uniform(box.lower, box.upper, size=(5, 3)):
        J = np.asarray(jac(p))
        h = 1e-4 * (box.upper - box.lower)
        for j in range(3):
            e = np.zeros(3)
            e[j] = h[j]
            fp = np.array([float(v) for v in f(*(p + e))])
            fm = np.array([float(v) for v in f(*(p - e))])
            np.testing.assert_allclose(J[:, j], (fp - fm) / (2 * h[j]), rtol=1e-4, atol=1e-6)
    assert np.any(np.abs(J[:, 0]) > 0.1)  # CL and Cm really depend on alpha


def test_pickle_rebuilds_the_function(small_db):
    aero = small_db.aero()
    before = aero(0.05, 0.2, -0.1, 0.01, 0.02, None)
    clone = pickle.loads(pickle.dumps(aero))
    assert isinstance(clone, KrigingAero) and clone.__dict__.get("_fn") is None
    assert clone(0.05, 0.2, -0.1, 0.01, 0.02, None) == before


def test_ground_effect_from_the_jsbsim_model(small_db, ac):
    acd = database_aircraft(ac, small_db)
    aero = acd.aero
    assert isinstance(aero, KrigingAero) and aero.ground_effect is not None
    assert "Kriging database" in acd.source and acd.mass_kg == ac.mass_kg
    a, m, d = 0.08, 0.2, -0.1
    far = aero(a, m, d, 0.0, 0.0, 300.0)
    assert far == pytest.approx(aero(a, m, d, 0.0, 0.0, None), abs=1e-12)
    near = np.array(aero(a, m, d, 0.0, 0.0, 3.0))
    inc = np.array(ac.aero(a, m, d, 0.0, 0.0, 3.0)) - np.array(ac.aero(a, m, d, 0.0, 0.0, None))
    assert inc[0] > 0.05  # lift increase in ground effect
    np.testing.assert_allclose(near - np.array(far), inc, atol=1e-12)
    plain = database_aircraft(ac, small_db, ground_effect=False).aero
    assert plain(a, m, d, 0.0, 0.0, 3.0) == pytest.approx(far, abs=1e-12)
    with pytest.raises(ValueError, match="ground_effect=True needs a JSBSim"):
        database_aircraft(ac.with_aero(plain), small_db, ground_effect=True)


def test_database_box_travels_with_the_aircraft(small_db, ac):
    """``database_aircraft`` sets ``aero_box``; the OCP bounds are read from it."""
    assert ac.aero_box is None
    assert with_aero_box(LandingOptions(), ac) == LandingOptions()
    acd = database_aircraft(ac, small_db)
    assert acd.aero_box == small_db.box and "aero_box" not in acd.metadata
    opts = with_aero_box(LandingOptions(), acd)
    box = small_db.box
    assert (opts.alpha_box, opts.mach_box, opts.delta_e_box) == (box.alpha, box.mach, box.delta_e)


def test_trim_close_to_the_symbolic_jsbsim_model(db60, ac):
    """Measured (default database, 35 samples, seed 0): d_alpha -0.007 deg, d_elevator
    2.1e-4 rad, d_throttle 7e-6; over seeds 0-5 at most 0.0073 deg, 2.1e-4 rad, 1.3e-4
    (without warping, 60 samples: up to 6.6e-4 rad and 5.7e-3 of throttle)."""
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.trim import trim_glide

    gamma = math.radians(-3.0)
    ref = trim_glide(LongitudinalDynamics(ac), 72.0, gamma, 300.0)
    tr = trim_glide(LongitudinalDynamics(database_aircraft(ac, db60)), 72.0, gamma, 300.0)
    assert np.all(np.isfinite(tr.state)) and tr.residual_norm < 1e-8
    assert abs(math.degrees(tr.alpha - ref.alpha)) < 0.05
    assert abs(tr.delta_e - ref.delta_e) < 0.002
    assert abs(tr.throttle - ref.throttle) < 1e-3  # the throttle follows the CD error


# ------------------------------------------------------------------------------ plots
def test_plots_are_written(small_db, src, tmp_path):
    p1 = tmp_path / "loo.png"
    plot_database_loo(small_db, p1)
    fig = plot_error_map(small_db, src, tmp_path / "map.png", n_grid=12)
    assert len(fig.axes) >= 3
    fig = plot_coefficient_curves(small_db, src, tmp_path / "curves.svg", n=30)
    assert len(fig.axes) == 3 and len(fig.axes[0].lines) == 6  # 3 elevators x (exact, mean)
    for name in ("loo.png", "map.png", "curves.svg"):
        assert (tmp_path / name).stat().st_size > 1000
    with pytest.raises(ValueError, match=".png or .svg"):
        plot_database_loo(small_db, tmp_path / "x.pdf")


# ------------------------------------------------------------------------------ DATCOM
@pytest.mark.skipif(not DATCOM.is_file(), reason="shared DATCOM data absent")
def test_datcom_database():
    src, box = make_source("datcom", DATCOM)
    assert np.degrees(box.alpha) == pytest.approx((-16.0, 19.0))
    assert np.degrees(box.delta_e) == pytest.approx((-30.0, 30.0))
    assert box.mach == (0.2, 0.2)
    db = build_database(src, box=box, gradient="off", **SMALL)
    assert db.free == (True, False, True) and db.model.n_features_in_ == 2
    rep = validate_database(db, src, n_grid=40)
    # measured with 25 samples, ordinary Kriging: grid RMSE CL 0.11 %, CD 1.1 %, Cm 0.29 %
    assert rep["outputs"]["CL"]["grid_rmse_pct"] < 0.3
    assert rep["outputs"]["CD"]["grid_rmse_pct"] < 2.0
    assert rep["outputs"]["Cm"]["grid_rmse_pct"] < 0.6
    aero = db.aero()
    assert db.dynamic["CLadot"] != 0.0 and aero.dynamic_derivatives()["CLadot"] == 0.0
    CL0 = aero(0.05, 0.2, 0.1, 0.0, 0.0, None)[0]
    assert aero(0.05, 0.2, 0.1, 0.0, 0.5, None)[0] == CL0  # no alpha_dot in CL
    with pytest.raises(ValueError, match="alpha_range_deg"):
        make_source("datcom", DATCOM, alpha_range_deg=(-30.0, 10.0))
    with pytest.raises(ValueError, match="delta_e range"):
        make_source("datcom", DATCOM, delta_range_deg=(-50.0, 10.0))


@pytest.mark.parametrize("warp", ["auto", "none"])
def test_scenario_aero_warp_reaches_the_database(tmp_path, monkeypatch, warp):
    from ocp.config import ConfigError
    from ocp.scenario import load_scenario

    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    toml = tmp_path / "s.toml"
    toml.write_text(f'[aero]\nn_initial = 12\nn_max = 12\nwarp = "{warp}"\ncache = false\n')
    db = load_scenario(toml).database()
    assert db.settings.warp == warp
    assert (db.model.warp is None) == (warp == "none")
    toml.write_text('[aero]\nwarp = "spline"\n')
    with pytest.raises(ConfigError, match="aero.warp"):
        load_scenario(toml)
