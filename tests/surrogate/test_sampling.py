"""Tests of surrogate.sampling."""

import numpy as np
import pytest

from surrogate import latin_hypercube, scale_from_unit, scale_to_unit

BOX = np.array([[-1.0, 2.0], [10.0, 20.0], [0.0, 1e-3]])


@pytest.mark.parametrize("optimization", [None, "random-cd"])
def test_lhs_in_box_and_stratified(optimization):
    n = 17
    X = latin_hypercube(n, BOX, seed=3, optimization=optimization)
    assert X.shape == (n, 3)
    assert np.all(X >= BOX[:, 0]) and np.all(X <= BOX[:, 1])
    strata = np.floor(scale_to_unit(X, BOX) * n).astype(int)
    for j in range(3):  # exactly one point per stratum in every input
        assert sorted(strata[:, j].tolist()) == list(range(n))


def test_lhs_seeded():
    a = latin_hypercube(10, BOX, seed=5)
    b = latin_hypercube(10, BOX, seed=5)
    c = latin_hypercube(10, BOX, seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_scale_round_trip():
    U = np.random.default_rng(0).uniform(size=(7, 3))
    X = scale_from_unit(U, BOX)
    np.testing.assert_allclose(scale_to_unit(X, BOX), U, rtol=0, atol=1e-12)
    np.testing.assert_allclose(X[:, 1], 10.0 + 10.0 * U[:, 1])


@pytest.mark.parametrize(
    "bounds, match",
    [
        ([[0.0, 1.0], [2.0, 2.0]], "lower must be < upper"),
        ([[0.0, np.nan]], "finite"),
        ([[0.0, 1.0, 2.0]], "shape"),
    ],
)
def test_bad_bounds(bounds, match):
    with pytest.raises(ValueError, match=match):
        latin_hypercube(4, bounds)


def test_bad_n_and_option():
    with pytest.raises(ValueError, match="n=0"):
        latin_hypercube(0, BOX)
    with pytest.raises(ValueError, match="optimization"):
        latin_hypercube(4, BOX, optimization="lloyd")
