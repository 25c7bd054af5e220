"""Metrics of the multiobjective layer: dominance, hypervolume, IGD."""

from __future__ import annotations

import numpy as np
import pytest

from moo.metrics.fronts import (
    Normalization,
    dominates_front,
    hypervolume,
    hypervolume_2d,
    hypervolume_history,
    igd,
    pareto_mask,
)


def test_pareto_mask_drops_dominated_and_nan():
    F = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 3.0], [4.0, 1.0], [np.nan, 0.0], [2.0, 3.0]])
    np.testing.assert_array_equal(pareto_mask(F), [True, True, False, True, False, True])


def test_hypervolume_2d_hand_computed():
    # Staircase of (0.2, 0.6), (0.4, 0.3), (0.7, 0.1) under ref (1, 1):
    # (1-0.2)(1-0.6) + (1-0.4)(0.6-0.3) + (1-0.7)(0.3-0.1) = 0.32 + 0.18 + 0.06 = 0.56
    F = np.array([[0.4, 0.3], [0.2, 0.6], [0.7, 0.1], [0.8, 0.8], [1.2, 0.05]])
    assert hypervolume_2d(F, (1.0, 1.0)) == pytest.approx(0.56)


def test_hypervolume_in_normalized_space_matches_hand_value():
    norm = Normalization(J_min=1.0, J_max=1e4, acc_hi=10.0)
    # J = 10 -> f1 = 0.25, J = 100 -> 0.5; acc 6 -> 0.6, 2 -> 0.2.
    F = np.array([[10.0, 6.0], [100.0, 2.0]])
    # (1 - 0.25)(1 - 0.6) + (1 - 0.5)(0.6 - 0.2) = 0.3 + 0.2
    assert hypervolume(F, norm) == pytest.approx(0.5)
    assert norm.reference_point == (1e4, 10.0)
    assert hypervolume(np.array([[2e4, 1.0]]), norm) == 0.0  # beyond the reference point


def test_hypervolume_history_is_monotone_and_skips_failures():
    F = np.array([[1e3, 5.0], [np.nan, np.nan], [10.0, 3.0], [1e6, 9.0]])
    counts, hv = hypervolume_history(F)
    np.testing.assert_array_equal(counts, [1, 2, 3, 4])
    assert hv[0] == hv[1] and hv[2] > hv[1] and hv[3] == hv[2]


def test_hypervolume_history_equals_the_hypervolume_of_every_prefix():
    """The incremental areas against the sweep of each prefix, on points that tie in
    one objective, repeat, fall outside the box or fail."""
    rng = np.random.default_rng(1)
    Z = np.round(rng.uniform(0.0, 1.1, size=(400, 2)), 2)  # ties and repeats on a 0.01 grid
    Z[rng.integers(0, 400, 20)] = np.nan
    ident = Normalization(J_min=1.0, J_max=10.0, acc_hi=1.0)
    F = np.column_stack([10.0 ** Z[:, 0], Z[:, 1]])  # ident(F) == Z
    Zn = ident(F)  # equal inputs give equal outputs: the ties survive
    np.testing.assert_allclose(Zn, Z, atol=1e-12)
    counts, hv = hypervolume_history(F, ident)
    want = [hypervolume_2d(Zn[:k], (1.0, 1.0)) for k in counts]
    np.testing.assert_allclose(hv, want, rtol=0, atol=1e-12)
    sub, hv7 = hypervolume_history(F, ident, every=7)
    assert sub[-1] == 400 and np.all(sub[:-1] % 7 == 0)
    np.testing.assert_allclose(hv7, np.asarray(want)[sub - 1], atol=1e-12)


def test_igd_zero_on_reference_and_positive_otherwise():
    R = np.array([[10.0, 2.0], [100.0, 1.0]])
    assert igd(R, R) == pytest.approx(0.0)
    assert igd(R * [10.0, 1.5], R) > 0.05
    assert igd(np.zeros((0, 2)), R) == float("inf")


def test_dominates_front_fraction():
    A = np.array([[1.0, 1.0]])
    B = np.array([[2.0, 2.0], [0.5, 3.0]])
    assert dominates_front(A, B) == pytest.approx(0.5)
    assert dominates_front(B, A) == 0.0


def test_normalization_rejects_bad_values():
    with pytest.raises(ValueError, match="J_min"):
        Normalization(J_min=10.0, J_max=1.0)
    with pytest.raises(ValueError, match="acc_hi"):
        Normalization(acc_hi=0.0)


def test_hypervolume_is_at_most_one_for_tiny_J():
    # J below J_min counts as J_min: the best possible point scores (1 - 0)(1 - 0) = 1.
    assert hypervolume(np.array([[1e-12, 0.0]])) == pytest.approx(1.0)


def test_igd_points_is_pymoos_igd_without_its_distance_matrix():
    from pymoo.indicators.igd import IGD

    from moo.metrics.fronts import igd_points

    rng = np.random.default_rng(7)
    Z, R = rng.random((300, 2)), rng.random((40, 2))
    assert igd_points(Z, R) == pytest.approx(float(IGD(R)(Z)), rel=1e-12)
    assert igd_points(R, R) == 0.0
    Z3, R3 = rng.random((50, 3)), rng.random((20, 3))
    assert igd_points(Z3, R3) == pytest.approx(float(IGD(R3)(Z3)), rel=1e-12)
