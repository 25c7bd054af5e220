"""Infill criteria: expected improvement, maximum variance, LOO-weighted variance.

Every ``*_criterion`` function has the signature ``criterion(model, X) -> (N,)`` and
returns a score to MAXIMIZE; :class:`surrogate.adaptive.AdaptiveSampler` accepts them.
Scores of several outputs are combined by the maximum of the per-output scores, each
normalized by the squared output range (so outputs in different units compare).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .kriging import Kriging
from .validation import loo_errors

__all__ = [
    "Criterion",
    "expected_improvement",
    "expected_improvement_criterion",
    "max_variance",
    "loo_weighted_variance",
]

Criterion = Callable[[Kriging, NDArray[np.float64]], NDArray[np.float64]]


def expected_improvement(mean: ArrayLike, std: ArrayLike, f_min: float) -> NDArray[np.float64]:
    """Closed-form expected improvement for minimization.

    ``EI = (f_min - mu) Phi(z) + s phi(z)``, ``z = (f_min - mu) / s``, and
    ``EI = max(f_min - mu, 0)`` where ``s = 0``.

    Parameters
    ----------
    mean, std : array_like of the same shape
        Predictive mean and standard deviation (std >= 0).
    f_min : float
        Best (smallest) value observed so far.

    Returns
    -------
    ndarray, shape of ``mean``
    """
    # imported here: scipy.stats takes about 0.4 s to import, and a process that only
    # evaluates fitted models (which imports this module with the sampler) never needs it
    from scipy.stats import norm

    mu = np.asarray(mean, dtype=float)
    s = np.asarray(std, dtype=float)
    if np.any(s < 0.0):
        raise ValueError("std must be >= 0")
    imp = f_min - mu
    pos = s > 0.0
    s_safe = np.where(pos, s, 1.0)
    z = imp / s_safe
    ei = imp * norm.cdf(z) + s_safe * norm.pdf(z)
    return np.where(pos, np.maximum(ei, 0.0), np.maximum(imp, 0.0))


def _as_2d(a: NDArray) -> NDArray:
    return a[:, None] if a.ndim == 1 else a


def expected_improvement_criterion(model: Kriging, X: ArrayLike, output: int = 0) -> NDArray:
    """EI of output ``output`` with ``f_min`` = smallest training value of that output."""
    mean, std = model.predict(X, return_std=True)
    mean, std = _as_2d(mean)[:, output], _as_2d(std)[:, output]
    return expected_improvement(mean, std, float(np.min(model.y_train_[:, output])))


def _range(model: Kriging) -> NDArray:
    return np.where(model.y_range_ > 0.0, model.y_range_, 1.0)


def max_variance(model: Kriging, X: ArrayLike) -> NDArray:
    """Maximum over outputs of ``s_k^2(x) / range_k^2`` (explore where most uncertain)."""
    _, std = model.predict(X, return_std=True)
    return np.max((_as_2d(std) / _range(model)) ** 2, axis=1)


def loo_weighted_variance(model: Kriging, X: ArrayLike) -> NDArray:
    """Database-accuracy criterion: predictive variance weighted by local LOO error.

    ``c(x) = max_k s_k^2(x) / range_k^2 * (1 + e_k(i*)^2 / rmse_k^2)`` where ``i*`` is
    the training sample nearest to ``x`` (normalized inputs), ``e_k(i*)`` its
    closed-form leave-one-out residual and ``rmse_k`` the LOO RMSE of output k.
    The variance says where the model is uncertain; the factor (>= 1, mean about 2)
    puts more weight where the model has been locally wrong. It vanishes at the samples
    (s = 0), so it never asks for a duplicate.
    """
    x = np.asarray(X, dtype=float)
    _, std = model.predict(x, return_std=True)
    res = loo_errors(model).residuals
    rmse = np.sqrt(np.mean(res**2, axis=0))
    rmse = np.where(rmse > 0.0, rmse, 1.0)
    u = model._unit(np.atleast_2d(x))
    _, nearest = cKDTree(model.X_unit_).query(u)
    weight = 1.0 + (res[nearest] / rmse) ** 2
    return np.max((_as_2d(std) / _range(model)) ** 2 * weight, axis=1)
