"""Bias-corrected and accelerated (BCa) bootstrap intervals from given resampled estimates.

:func:`bca_interval` is the interval of :func:`scipy.stats.bootstrap` ``(method="BCa")``
(Efron and Tibshirani, *An Introduction to the Bootstrap*, 1993, 14.3 and 15.4), computed
from estimates that the caller has already made: the estimate on the sample, on each
bootstrap resample and on each leave-one-out (jackknife) sample.  scipy computes those
itself, one call of the statistic per jackknife sample; an estimator whose leave-one-out
values have a closed form (the Sobol indices of :mod:`moo.metrics.sensitivity`) gets them
for all ``n`` samples at the cost of one estimate this way.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr, ndtri

__all__ = ["bca_interval"]


def bca_interval(
    estimate: np.ndarray,
    resampled: np.ndarray,
    jackknife: np.ndarray,
    level: float = 0.95,
) -> tuple[np.ndarray, np.ndarray]:
    """The two-sided BCa interval at confidence ``level`` of each of a batch of statistics.

    Parameters
    ----------
    estimate
        The statistics on the sample, shape ``(...)``.
    resampled
        The statistics on ``B`` bootstrap resamples, shape ``(..., B)``.
    jackknife
        The statistics on the ``n`` samples that leave one observation out, ``(..., n)``.
    level
        Confidence level, in (0, 1).

    Returns
    -------
    low, high
        The interval's ends, shape ``(...)``: the quantiles (linear interpolation) of
        ``resampled`` at the bias- and skew-corrected levels.  NaN where the correction is
        undefined (every resampled or leave-one-out value equal), as scipy gives it.
    """
    if not 0.0 < level < 1.0:
        raise ValueError(f"level = {level!r}: must be in (0, 1)")
    theta = np.asarray(estimate, float)[..., None]
    boot = np.asarray(resampled, float)
    jack = np.asarray(jackknife, float)
    b = boot.shape[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        # bias: the share of resampled values below the estimate (ties count half)
        below = (np.sum(boot < theta, axis=-1) + np.sum(boot <= theta, axis=-1)) / (2.0 * b)
        z0 = ndtri(below)
        # acceleration from the jackknife (Efron and Tibshirani, eq. 14.15)
        u = np.mean(jack, axis=-1, keepdims=True) - jack
        a = np.sum(u**3, axis=-1) / (6.0 * np.sum(u**2, axis=-1) ** 1.5)
        ends = []
        for z in (ndtri((1.0 - level) / 2.0), ndtri((1.0 + level) / 2.0)):
            p = ndtr(z0 + (z0 + z) / (1.0 - a * (z0 + z)))
            ends.append(_quantile(np.sort(boot, axis=-1), p))
    return ends[0], ends[1]


def _quantile(ordered: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Quantiles of sorted rows ``ordered`` (..., B) at probabilities ``p`` (...), one per
    row, interpolated linearly between order statistics (NumPy's default method); NaN
    where ``p`` is NaN."""
    b = ordered.shape[-1]
    h = np.where(np.isfinite(p), p, 0.0) * (b - 1)
    lo = np.clip(np.floor(h).astype(int), 0, b - 1)
    hi = np.minimum(lo + 1, b - 1)
    x_lo = np.take_along_axis(ordered, lo[..., None], axis=-1)[..., 0]
    x_hi = np.take_along_axis(ordered, hi[..., None], axis=-1)[..., 0]
    return np.where(np.isfinite(p), x_lo + (h - lo) * (x_hi - x_lo), np.nan)
