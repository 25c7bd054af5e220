"""Per-output choice between ordinary and gradient-enhanced Kriging (surrogate.selection):
the LOO comparison, prediction, the one CasADi export, and GEK persistence."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from surrogate import (
    GradientKriging,
    Kriging,
    OutputSelection,
    latin_hypercube,
    load_model,
    loo_report,
    save_model,
    select_by_loo,
    to_casadi,
)

BOX = [[-1.0, 2.0], [0.0, 3.0]]


def _f(X: np.ndarray) -> np.ndarray:
    """Two outputs: a wavy one (gradients help) and a plane (nothing to gain)."""
    wavy = np.sin(2.0 * X[:, 0]) + 0.3 * X[:, 1] ** 2 + 0.2 * X[:, 0] * X[:, 1]
    return np.column_stack([wavy, 1.0 + 0.5 * X[:, 0] - 0.25 * X[:, 1]])


def _df(X: np.ndarray) -> np.ndarray:
    d_wavy = np.column_stack(
        [2.0 * np.cos(2.0 * X[:, 0]) + 0.2 * X[:, 1], 0.6 * X[:, 1] + 0.2 * X[:, 0]]
    )
    d_plane = np.tile([0.5, -0.25], (X.shape[0], 1))
    return np.stack([d_wavy, d_plane], axis=1)


@pytest.fixture(scope="module")
def fitted():
    X = latin_hypercube(12, BOX, seed=3)
    ok = Kriging(kernel="auto", bounds=BOX).fit(X, _f(X))
    gek = GradientKriging(bounds=BOX, trend="auto").fit(X, _f(X), _df(X))
    return X, ok, gek


def test_choice_follows_the_loo_figures(fitted) -> None:
    _, ok, gek = fitted
    sel = select_by_loo({"kriging": ok, "gek": gek})
    rep = loo_report(ok)
    np.testing.assert_allclose(sel.loo_rmse_pct["kriging"], rep.rmse_pct)
    np.testing.assert_allclose(sel.loo_max_pct["kriging"], rep.max_pct)
    np.testing.assert_allclose(sel.loo_rmse_pct["gek"], gek.loo_rmse_pct())
    for k, name in enumerate(sel.choice):
        other = "gek" if name == "kriging" else "kriging"
        assert sel.loo_rmse_pct[name][k] <= sel.loo_rmse_pct[other][k]
    # the wavy output: the gradients are worth far more than the values alone
    assert sel.choice[0] == "gek"
    assert sel.loo_rmse_pct["gek"][0] < 0.2 * sel.loo_rmse_pct["kriging"][0]
    assert len(sel.summary()) == 2 and "*gek" in sel.summary()[0]
    forced = select_by_loo({"kriging": ok, "gek": gek}, force="kriging")
    assert forced.choice == ("kriging", "kriging")
    assert forced.loo_rmse_pct == sel.loo_rmse_pct  # the figures are kept either way
    tie = select_by_loo({"kriging": ok, "again": ok})
    assert tie.choice == ("kriging", "kriging")  # ties: the first model


def test_prediction_and_export_take_each_output_from_its_model(fitted) -> None:
    X, ok, gek = fitted
    sel = OutputSelection({"kriging": ok, "gek": gek}, ("gek", "kriging"))
    Xt = latin_hypercube(30, BOX, seed=9)
    mean, std = sel.predict(Xt, return_std=True)
    np.testing.assert_array_equal(mean[:, 0], gek.predict(Xt)[:, 0])
    np.testing.assert_array_equal(mean[:, 1], ok.predict(Xt)[:, 1])
    np.testing.assert_array_equal(std[:, 1], ok.predict(Xt, return_std=True)[1][:, 1])
    np.testing.assert_array_equal(
        sel.condition_number_, [gek.condition_number_[0], ok.condition_number_[1]]
    )
    f = to_casadi(sel)  # smoothness-checked
    np.testing.assert_allclose(np.asarray(f(Xt.T)).T, mean, rtol=0, atol=1e-10)
    x = ca.SX.sym("x", 2)
    jac = ca.Function("j", [x], [ca.jacobian(f(x), x)])
    h = 1e-4  # larger steps: truncation O(h^2); smaller ones: the weights' rounding noise
    for p in Xt[:5]:
        J = np.asarray(jac(p))
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            fd = (np.asarray(f(p + e)) - np.asarray(f(p - e))).ravel() / (2 * h)
            np.testing.assert_allclose(J[:, j], fd, rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="mean only"):
        to_casadi(sel, with_std=True)


def test_bad_selections_are_refused(fitted) -> None:
    _, ok, gek = fitted
    with pytest.raises(ValueError, match="choice names model"):
        OutputSelection({"kriging": ok}, ("gek", "kriging"))
    with pytest.raises(ValueError, match="outputs"):
        OutputSelection({"kriging": ok}, ("kriging",))
    with pytest.raises(ValueError, match="force='spline'"):
        select_by_loo({"kriging": ok}, force="spline")


def test_gek_save_load_round_trip(fitted, tmp_path) -> None:
    _, _, gek = fitted
    p = save_model(gek, tmp_path / "gek.npz", with_function=True)
    back = load_model(p)
    assert isinstance(back, GradientKriging)
    Xt = latin_hypercube(25, BOX, seed=4)
    m1, s1 = gek.predict(Xt, return_std=True)
    m2, s2 = back.predict(Xt, return_std=True)
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_array_equal(back.loo_residuals_, gek.loo_residuals_)
    assert back.trends_ == gek.trends_
    assert [k.name for k in back.kernels_] == [k.name for k in gek.kernels_]
    np.testing.assert_array_equal(
        np.asarray(back.to_casadi()(Xt.T)), np.asarray(gek.to_casadi()(Xt.T))
    )


def test_excluded_outputs_are_left_to_the_others(fitted) -> None:
    _, ok, gek = fitted
    sel = select_by_loo({"kriging": ok, "gek": gek}, excluded={"gek": {0: "not smooth"}})
    assert sel.choice[0] == "kriging"  # although GEK's LOO is lower there
    assert sel.loo_rmse_pct["gek"][0] < sel.loo_rmse_pct["kriging"][0]
    assert sel.notes == ("output 0: gek not a candidate (not smooth)",)
    with pytest.raises(ValueError, match="reference model 'kriging' cannot be excluded"):
        select_by_loo({"kriging": ok, "gek": gek}, excluded={"kriging": {1: "why"}})
    with pytest.raises(ValueError, match=r"force='gek': excluded for output\(s\) \[0\]"):
        select_by_loo({"kriging": ok, "gek": gek}, force="gek", excluded={"gek": {0: "x"}})
