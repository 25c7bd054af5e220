"""Variance-based sensitivity of J and acc_max to the design variables.

Sobol indices are computed by :func:`scipy.stats.sobol_indices` on cheap Kriging models of
``log10 J`` and ``acc_max`` fitted to a run's successful evaluations (a seeded draw of at
most :data:`SENSITIVITY_MAX_SAMPLES` of them; the models stand in
for the OCP or the simulation), each design variable uniform over its range of the design
box.  scipy draws two matrices ``A`` and ``B`` (``n`` points each) from a scrambled Sobol
sequence, forms ``AB_i`` (``A`` with variable ``i`` from ``B``) and applies Saltelli's 2010
estimators of the first-order index ``S_i`` and the total index ``ST_i``: ``n (d + 2)``
model evaluations for ``d`` variables; ``n`` must be a power of 2.

Each index comes with a BCa bootstrap interval, resampling the ``n`` rows of ``A``, ``B``,
``AB_i``: the interval of :meth:`SobolResult.bootstrap
<scipy.stats._sensitivity_analysis.SobolResult.bootstrap>` on the same resamples (to
rounding), drawn from a generator seeded by ``seed`` rather than NumPy's global one.
scipy's method calls the estimator once per resample and once per leave-one-out sample of
the BCa correction (``n`` calls, most of a run's sensitivity figure); here each sample is
a weighting of the rows, so all of them are a few matrix products
(:func:`moo.metrics.bootstrap.bca_interval` forms the interval).  The interval covers
the Monte Carlo error of the estimator on the model only, not the Kriging model's own
error against the OCP or the simulation: two indices whose intervals do not overlap are
told apart on the model.  The resampling
treats the rows as independent draws; on scipy's scrambled Sobol rows the error is
smaller than that, so the intervals err on the wide side.

``n`` counts the points of each of ``A`` and ``B`` (default 4096; 2048 for a run's
figure); seeded, equal arguments give equal indices and intervals.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.stats import sobol_indices as scipy_sobol_indices
from scipy.stats import uniform

from moo.metrics.bootstrap import bca_interval
from surrogate import Kriging

__all__ = [
    "ObjectiveRecord",
    "SobolIndices",
    "design_sensitivity",
    "fit_sample",
    "SENSITIVITY_MAX_SAMPLES",
    "fit_objective_models",
    "sobol_analysis",
    "sobol_indices",
]


class ObjectiveRecord(Protocol):
    """One evaluation as the objective models read it (an ``EvalRecord`` of a run)."""

    @property
    def key(self) -> str: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def J(self) -> float: ...
    @property
    def acc_max(self) -> float: ...
    @property
    def success(self) -> bool: ...


def fit_objective_models(
    records: Sequence[ObjectiveRecord],
    lower: np.ndarray,
    upper: np.ndarray,
    log_J: bool = True,
    seed: int = 0,
) -> tuple[Kriging, np.ndarray]:
    """Kriging of ``[log10 J or J, acc_max]`` on the successful ``records`` (key order).

    Returns the model (2 outputs) and the training outputs, shape (n, 2).
    """
    ok = sorted((r for r in records if r.success), key=lambda r: r.key)
    if len(ok) < 3:
        raise ValueError(f"need at least 3 successful samples for Kriging, got {len(ok)}")
    X = np.array([r.x for r in ok])
    J = np.array([r.J for r in ok])
    Y = np.column_stack([np.log10(np.maximum(J, 1e-12)) if log_J else J, [r.acc_max for r in ok]])
    X, keep = np.unique(X, axis=0, return_index=True)
    Y = Y[keep]
    model = Kriging("gaussian", bounds=np.column_stack([lower, upper]), n_starts=2, seed=seed)
    return model.fit(X, Y), Y


@dataclass(frozen=True)
class SobolIndices:
    """First-order and total Sobol indices of one output, with bootstrap intervals.

    Attributes
    ----------
    output
        Name of the output.
    names
        Input names, (d,).
    first, total
        Indices (dimensionless, shares of the output's variance), (d,).
    variance
        Variance of the output over the box, in the output's unit squared (from all
        ``n (d + 2)`` evaluations, each uniform over the box).
    first_order_ci, total_order_ci
        Bootstrap intervals ``[low, high]`` of ``first`` and ``total``, (d, 2): Monte Carlo
        error of the estimator only.
    level
        Confidence level of the intervals.
    """

    output: str
    names: tuple[str, ...]
    first: np.ndarray
    total: np.ndarray
    variance: float
    first_order_ci: np.ndarray
    total_order_ci: np.ndarray
    level: float = 0.95

    def as_dict(self) -> dict:
        """JSON form: ``{"output", "variance", "first", "total", "first_ci", "total_ci",
        "level"}``, the indices and intervals keyed by input name."""

        def per_name(v: np.ndarray) -> dict:
            return {n: np.asarray(x, float).tolist() for n, x in zip(self.names, v, strict=True)}

        return {
            "output": self.output,
            "variance": self.variance,
            "first": per_name(self.first),
            "total": per_name(self.total),
            "first_ci": per_name(self.first_order_ci),
            "total_ci": per_name(self.total_order_ci),
            "level": self.level,
        }


def sobol_analysis(
    f: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    outputs: Sequence[str],
    n: int = 4096,
    seed: int = 0,
    names: Sequence[str] | None = None,
    level: float = 0.95,
    n_resamples: int = 999,
) -> tuple[SobolIndices, ...]:
    """Sobol indices of every output of a vectorized ``f`` over the box ``[lower, upper]``.

    ``f`` maps points ``X`` (m, d), in the box's units, to ``(m, s)`` values, one column per
    name in ``outputs`` (or ``(m,)`` for one output).  ``n`` (a power of 2, at least 16) is
    the number of points of each of scipy's matrices ``A`` and ``B``: ``f`` is evaluated at
    ``n (d + 2)`` points.  ``seed`` fixes the Sobol sequence's scrambling and the bootstrap
    resampling (``n_resamples`` resamples at confidence ``level``), so equal arguments give
    equal indices and intervals.
    """
    lower, upper = np.asarray(lower, float).ravel(), np.asarray(upper, float).ravel()
    d, s = lower.size, len(outputs)
    if n < 16 or n & (n - 1):
        raise ValueError(f"n = {n} must be a power of 2, at least 16 (scipy's Sobol sampling)")
    if lower.shape != upper.shape or not np.all(upper > lower):
        raise ValueError("need upper > lower for every variable")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level = {level!r}: must be in (0, 1)")
    seen: list[np.ndarray] = []

    def func(x: np.ndarray) -> np.ndarray:  # scipy's layout: x (d, m) -> (s, m)
        y = np.asarray(f(x.T), float).reshape(x.shape[1], s).T
        seen.append(y)
        return y

    dists = [uniform(loc=lo, scale=hi - lo) for lo, hi in zip(lower, upper, strict=True)]
    res = scipy_sobol_indices(func=func, n=n, dists=dists, rng=seed)
    variance = np.var(np.concatenate(seen, axis=1), axis=1)
    first = np.reshape(res.first_order, (s, d))
    total = np.reshape(res.total_order, (s, d))
    # The intervals, from the model's values at A, B and the AB_i that scipy's estimate
    # used; a constant output (no variance) has none (NaN, the point interval below).
    f_A, f_B = res._f_A.reshape(s, -1), res._f_B.reshape(s, -1)
    f_AB = res._f_AB.reshape(d, s, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        counts = _resample_counts(f_A.shape[-1], n_resamples, np.random.default_rng(seed))
        boot = _weighted_indices(f_A, f_B, f_AB, counts)
        jack = _leave_one_out_indices(f_A, f_B, f_AB)
        low, high = bca_interval(np.stack([first, total]), boot, jack, level)  # (2, s, d)

    def ci(est: np.ndarray, order: int) -> np.ndarray:
        out = np.stack([low[order], high[order]], axis=-1)
        # no spread (a constant output, or one constant in a variable): the point interval
        return np.where(np.isfinite(out), out, est[..., None])

    fci, tci = ci(first, 0), ci(total, 1)
    names = tuple(names) if names is not None else tuple(f"x{i}" for i in range(d))
    if len(names) != d:
        raise ValueError(f"{len(names)} names for {d} variables")
    return tuple(
        SobolIndices(
            outputs[k], names, first[k], total[k], float(variance[k]), fci[k], tci[k], level
        )
        for k in range(s)
    )


def _weighted_indices(
    f_A: np.ndarray, f_B: np.ndarray, f_AB: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """Saltelli's 2010 estimators of the first-order and total indices (Table 2 (b) and
    (f), as scipy's ``sobol_indices`` applies them) on ``k`` weighted samples of the ``n``
    rows at once, from the values ``f_A``, ``f_B`` (s, n) and ``f_AB`` (d, s, n): each
    sample's means are its rows' values weighted by ``weights`` (k, n), the times a row is
    drawn (a bootstrap resample) or 0 for a row left out and 1 for the rest (a jackknife
    sample), which makes every mean one matrix product.  Returns the indices
    (2, s, d, k): first-order, then total."""
    w = np.asarray(weights, float)

    def mean(values: np.ndarray) -> np.ndarray:  # (..., n) -> (..., k)
        return (values @ w.T) / w.sum(axis=-1)

    # the variance of A's and B's values, from values centred on the sample's mean
    centre = 0.5 * (f_A.mean(axis=-1, keepdims=True) + f_B.mean(axis=-1, keepdims=True))
    a, b = f_A - centre, f_B - centre
    var = 0.5 * (mean(a**2) + mean(b**2)) - (0.5 * (mean(a) + mean(b))) ** 2  # (s, k)
    first = mean(f_B * (f_AB - f_A)) / var  # (d, s, k)
    total = mean(0.5 * (f_A - f_AB) ** 2) / var
    return np.stack([np.swapaxes(first, 0, 1), np.swapaxes(total, 0, 1)])


#: Leave-one-out samples weighted in one matrix product (:func:`_leave_one_out_indices`):
#: their weights take this many rows of ``n`` values.
JACKKNIFE_BLOCK = 256


def _leave_one_out_indices(f_A: np.ndarray, f_B: np.ndarray, f_AB: np.ndarray) -> np.ndarray:
    """:func:`_weighted_indices` on the ``n`` jackknife samples (each row left out in
    turn: weight 0 for it, 1 for the others), :data:`JACKKNIFE_BLOCK` samples at a time,
    so that the weights take O(n) memory rather than an ``n x n`` matrix (2 GiB at
    n = 16384); (2, s, d, n)."""
    n = f_A.shape[-1]
    blocks = []
    for start in range(0, n, JACKKNIFE_BLOCK):
        m = min(JACKKNIFE_BLOCK, n - start)
        weights = np.ones((m, n))
        weights[np.arange(m), start + np.arange(m)] = 0.0
        blocks.append(_weighted_indices(f_A, f_B, f_AB, weights))
    return np.concatenate(blocks, axis=-1)


def _resample_counts(n: int, n_resamples: int, rng: np.random.Generator) -> np.ndarray:
    """How often each of ``n`` rows is drawn in each of ``n_resamples`` bootstrap
    resamples (draws with replacement by ``rng``), (n_resamples, n)."""
    rows = rng.integers(0, n, (n_resamples, n)) + n * np.arange(n_resamples)[:, None]
    return np.bincount(rows.ravel(), minlength=n_resamples * n).reshape(n_resamples, n)


def sobol_indices(
    f: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    n: int = 4096,
    seed: int = 0,
    names: Sequence[str] | None = None,
    output: str = "f",
    level: float = 0.95,
    n_resamples: int = 999,
) -> SobolIndices:
    """Sobol indices of a vectorized ``f`` (X (m, d) -> (m,)) over the box ``[lower, upper]``,
    with bootstrap intervals (:func:`sobol_analysis` with one output; ``n`` a power of 2,
    ``n (d + 2)`` evaluations)."""
    return sobol_analysis(f, lower, upper, (output,), n, seed, names, level, n_resamples)[0]


#: The most evaluations a run's sensitivity models are fitted to: a Kriging model's fit
#: costs O(n^2) memory and O(n^3) time, and a batched-simulation GA evaluates tens of
#: thousands of designs (a fit to 40 000 would need about 13 GB per matrix).
SENSITIVITY_MAX_SAMPLES = 400


def fit_sample(records: Sequence[ObjectiveRecord], max_samples: int, seed: int) -> list:
    """At most ``max_samples`` of ``records``: all of them, or a seeded uniform draw
    without replacement (in the records' order)."""
    recs = list(records)
    if max_samples < 1:
        raise ValueError(f"max_samples: {max_samples} out of range; allowed an integer >= 1")
    if len(recs) <= max_samples:
        return recs
    keep = np.sort(np.random.default_rng(seed).choice(len(recs), max_samples, replace=False))
    return [recs[i] for i in keep]


def design_sensitivity(
    records: Sequence[ObjectiveRecord],
    names: Sequence[str],
    lower: np.ndarray,
    upper: np.ndarray,
    n: int = 4096,
    seed: int = 0,
    level: float = 0.95,
    n_resamples: int = 999,
    max_samples: int = SENSITIVITY_MAX_SAMPLES,
) -> tuple[SobolIndices, SobolIndices]:
    """Sobol indices of ``log10 J`` and ``acc_max`` (m/s^2) from Kriging models of
    ``records`` (at most ``max_samples`` of them, :func:`fit_sample`) over the design box
    ``[lower, upper]`` (the design variables' units), both outputs from the same
    ``n (d + 2)`` model evaluations (``n`` a power of 2)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    sample = fit_sample(records, max_samples, seed)
    model, _ = fit_objective_models(sample, lower, upper, log_J=True, seed=seed)
    sJ, sa = sobol_analysis(
        model.predict, lower, upper, ("log10 J", "acc_max"), n, seed, names, level, n_resamples
    )
    return sJ, sa
