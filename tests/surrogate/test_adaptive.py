"""Tests of surrogate.adaptive (adaptive refinement loop)."""

import numpy as np
import pytest

from surrogate import AdaptiveSampler, RoundRecord, latin_hypercube

BOX = [[0.0, 2.0], [-1.0, 1.0]]


def branin_like(X):
    return np.c_[np.sin(3 * X[:, 0]) * np.cos(2 * X[:, 1]), np.exp(0.5 * X[:, 0] - X[:, 1] ** 2)]


@pytest.fixture(scope="module")
def run_target():
    records = []
    sampler = AdaptiveSampler(
        branin_like,
        BOX,
        n_initial=8,
        batch_size=3,
        max_samples=60,
        target_loo_pct=0.5,
        criterion="variance",
        seed=2,
    )
    return sampler.run(progress=records.append), records


def test_loop_reduces_loo_and_stops_at_target(run_target):
    res, records = run_target
    assert res.stop_reason == "target"
    first, last = res.rounds[0], res.rounds[-1]
    assert max(first.loo_rmse_pct) > 0.5 >= max(last.loo_rmse_pct)
    assert all(max(r.loo_rmse_pct) > 0.5 for r in res.rounds[:-1])  # stopped at first hit
    assert [r.n_samples for r in res.rounds] == list(range(8, last.n_samples + 1, 3))
    assert records == list(res.rounds) and isinstance(records[0], RoundRecord)
    assert all(r.condition_number < 1e10 for r in res.rounds)
    # true error decreased too
    Xt = latin_hypercube(2000, BOX, seed=5)
    err = np.sqrt(np.mean((res.model.predict(Xt) - branin_like(Xt)) ** 2, axis=0))
    assert np.all(err < 0.01 * np.ptp(branin_like(Xt), axis=0))


def test_no_duplicates_and_min_distance(run_target):
    res, _ = run_target
    u = (res.X - np.array(BOX)[:, 0]) / np.ptp(np.array(BOX), axis=1)
    d = np.linalg.norm(u[:, None] - u[None], axis=2) + np.eye(len(u))
    assert d[8:].min() >= 1e-2  # added points respect min_distance


@pytest.mark.parametrize("criterion", ["accuracy", "ei"])
def test_budget_stop_and_determinism(criterion):
    kw = dict(
        n_initial=6, batch_size=3, max_samples=10, criterion=criterion, seed=4, n_candidates=300
    )
    a = AdaptiveSampler(branin_like, BOX, **kw).run()
    b = AdaptiveSampler(branin_like, BOX, **kw).run()
    assert a.stop_reason == "budget"
    assert [r.n_samples for r in a.rounds] == [6, 9, 10]
    np.testing.assert_array_equal(a.X, b.X)
    c = AdaptiveSampler(branin_like, BOX, **{**kw, "seed": 5}).run()
    assert not np.array_equal(a.X, c.X)


def test_bad_arguments_and_bad_source():
    with pytest.raises(ValueError, match="max_samples=4"):
        AdaptiveSampler(branin_like, BOX, n_initial=6, max_samples=4).run()
    with pytest.raises(ValueError, match="criterion='best'"):
        AdaptiveSampler(branin_like, BOX, criterion="best").run()

    def nan_source(X):
        y = branin_like(X)
        y[2] = np.nan
        return y

    with pytest.raises(ValueError, match=r"NaN/inf.*rows \[2\]"):
        AdaptiveSampler(nan_source, BOX, n_initial=5, max_samples=5).run()
