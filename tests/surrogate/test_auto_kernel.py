"""Tests of Kriging(kernel="auto"): per-output choice of kernel and nugget mode by LOO."""

import numpy as np
import pytest

from surrogate import Kriging, latin_hypercube, load_model, loo_report, save_model, to_casadi

BOX = np.array([[-1.0, 1.0], [0.0, 2.0]])


def mixed(X):
    """Output 0 analytic (Gaussian kernel wins), output 1 with a kink (|x| ridge)."""
    return np.c_[np.sin(1.5 * X[:, 0]) + 0.3 * X[:, 1] ** 2, np.abs(X[:, 0] - 0.1) + 0.2 * X[:, 1]]


@pytest.fixture(scope="module")
def auto_model():
    X = latin_hypercube(40, BOX, seed=2, optimization="random-cd")
    return Kriging(kernel="auto", optimize_nugget="auto", bounds=BOX).fit(X, mixed(X))


def test_auto_records_candidates_and_keeps_lowest_loo(auto_model):
    for k, rep in enumerate(auto_model.fit_report_.outputs):
        assert len(rep.selection) == 4
        starred = [s for s in rep.selection if s.startswith("*")]
        assert len(starred) == 1 and rep.kernel in starred[0]
        scores = [float(s.split("LOO RMSE ")[1].split(" %")[0]) for s in rep.selection]
        assert min(scores) == float(starred[0].split("LOO RMSE ")[1].split(" %")[0])
        # the recorded score is the model's own closed-form LOO RMSE
        assert loo_report(auto_model).rmse_pct[k] == pytest.approx(min(scores), rel=1e-3)
        assert auto_model.kernels_[k].name == rep.kernel
        assert ("MLE nugget" in starred[0]) == rep.nugget_optimized
    assert "LOO RMSE" in auto_model.fit_report_.summary()


def test_auto_chooses_per_output(auto_model):
    names = [kern.name for kern in auto_model.kernels_]
    assert names == ["gaussian", "matern52"]  # smooth vs kinked output
    with pytest.raises(AttributeError, match="different kernels"):
        _ = auto_model.kernel_
    assert np.all(auto_model.condition_number_ < 1e10)


def test_auto_better_than_fixed_gaussian_on_kink():
    X = latin_hypercube(40, BOX, seed=2, optimization="random-cd")
    Xt = latin_hypercube(400, BOX, seed=9)
    yt = mixed(Xt)[:, 1]
    err = {}
    for kern in ("gaussian", "auto"):
        m = Kriging(
            kernel=kern, optimize_nugget="auto" if kern == "auto" else False, bounds=BOX
        ).fit(X, mixed(X)[:, 1])
        err[kern] = np.sqrt(np.mean((m.predict(Xt) - yt) ** 2))
    assert err["auto"] < 0.8 * err["gaussian"]


def test_auto_model_export_persistence_and_with_data(auto_model, tmp_path):
    Xt = latin_hypercube(30, BOX, seed=5)
    f = to_casadi(auto_model)
    np.testing.assert_allclose(np.asarray(f.map(30)(Xt.T)).T, auto_model.predict(Xt), atol=1e-10)
    m2 = load_model(save_model(auto_model, tmp_path / "m"))
    assert [k.name for k in m2.kernels_] == ["gaussian", "matern52"]
    np.testing.assert_array_equal(m2.predict(Xt), auto_model.predict(Xt))
    assert m2.fit_report_.outputs[1].selection == auto_model.fit_report_.outputs[1].selection
    X = auto_model.X_train_
    m3 = auto_model.with_data(X[:-1], auto_model.y_train_[:-1])
    assert [k.name for k in m3.kernels_] == ["gaussian", "matern52"]
    np.testing.assert_allclose(m3.length_scale_, auto_model.length_scale_)


def test_auto_validation():
    # The cost of "auto" against one fit (target < 8x + 0.2 s, about 3x measured) is
    # measured by benchmarks/bench_surrogate_timing.py, not asserted here.
    X = latin_hypercube(60, BOX, seed=3)
    y = mixed(X)
    with pytest.raises(ValueError, match="kernel='auto' needs optimizer='L-BFGS-B'"):
        Kriging(kernel="auto", optimizer=None).fit(X, y)
    with pytest.raises(ValueError, match="not supported"):
        Kriging(kernel="cubic").fit(X, y)


def test_auto_with_optimize_nugget_only_mle_candidates():
    X = latin_hypercube(25, BOX, seed=4)
    m = Kriging(kernel="auto", optimize_nugget=True).fit(X, mixed(X)[:, 0])
    rep = m.fit_report_.outputs[0]
    assert len(rep.selection) == 2 and rep.nugget_optimized
    m = Kriging(kernel="auto").fit(X, mixed(X)[:, 0])  # interpolating candidates only
    rep = m.fit_report_.outputs[0]
    assert len(rep.selection) == 2 and not rep.nugget_optimized
    assert m.nugget_[0] < 1e-8  # floor or the closed-form conditioning nugget
    m = Kriging(kernel="matern52", optimize_nugget="auto").fit(X, mixed(X)[:, 1])
    assert len(m.fit_report_.outputs[0].selection) == 2 and m.kernels_[0].name == "matern52"
    with pytest.raises(ValueError, match="optimize_nugget"):
        Kriging(optimize_nugget="yes").fit(X, mixed(X))
