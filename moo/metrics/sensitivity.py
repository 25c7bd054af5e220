"""Variance-based sensitivity of J and acc_max to the design variables.

Sobol indices are estimated on cheap Kriging models of ``log10 J`` and ``acc_max`` fitted to
a run's successful evaluations (the models stand in for the OCP or the simulation), with
Saltelli's sampling: two independent uniform matrices ``A`` and ``B`` (``n`` x ``d``) over
the design box and, for each variable ``i``, ``AB_i`` = ``A`` with column ``i`` from ``B``.
With ``V = Var[f(A), f(B)]``::

    S_i  = mean( f(B) (f(AB_i) - f(A)) ) / V          (Saltelli 2010, first order)
    ST_i = mean( (f(A) - f(AB_i))^2 ) / (2 V)         (Jansen 1999, total)

``n (d + 2)`` model evaluations per output.  The estimates carry Monte-Carlo error of
order ``1 / sqrt(n)`` (a few 0.01 for the default ``n = 4096``) and the Kriging model's own
error; read them as a ranking, not to two decimals.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from surrogate import Kriging

__all__ = [
    "ObjectiveRecord",
    "SobolIndices",
    "design_sensitivity",
    "fit_objective_models",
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
    """First-order and total Sobol indices of one output.

    Attributes
    ----------
    output
        Name of the output.
    names
        Input names, (d,).
    first, total
        Indices, (d,).
    variance
        Total variance of the output over the box.
    """

    output: str
    names: tuple[str, ...]
    first: np.ndarray
    total: np.ndarray
    variance: float

    def as_dict(self) -> dict:
        return {
            "output": self.output,
            "variance": self.variance,
            "first": dict(zip(self.names, map(float, self.first), strict=True)),
            "total": dict(zip(self.names, map(float, self.total), strict=True)),
        }


def sobol_indices(
    f: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    n: int = 4096,
    seed: int = 0,
    names: Sequence[str] | None = None,
    output: str = "f",
) -> SobolIndices:
    """Sobol indices of a vectorized ``f`` (X (m, d) -> (m,)) over the box ``[lower, upper]``."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    d = lower.size
    if n < 16:
        raise ValueError(f"n = {n} must be at least 16")
    rng = np.random.default_rng(seed)
    A = lower + rng.random((n, d)) * (upper - lower)
    B = lower + rng.random((n, d)) * (upper - lower)
    fA, fB = np.asarray(f(A), float).ravel(), np.asarray(f(B), float).ravel()
    V = float(np.var(np.concatenate([fA, fB])))
    first, total = np.zeros(d), np.zeros(d)
    for i in range(d):
        ABi = A.copy()
        ABi[:, i] = B[:, i]
        fAB = np.asarray(f(ABi), float).ravel()
        if V > 0:
            first[i] = np.mean(fB * (fAB - fA)) / V
            total[i] = 0.5 * np.mean((fA - fAB) ** 2) / V
    names = tuple(names) if names is not None else tuple(f"x{i}" for i in range(d))
    return SobolIndices(output, names, first, total, V)


def design_sensitivity(
    records,
    names: Sequence[str],
    lower: np.ndarray,  # noqa: ANN001
    upper: np.ndarray,
    n: int = 4096,
    seed: int = 0,
) -> tuple[SobolIndices, SobolIndices]:
    """Sobol indices of ``log10 J`` and ``acc_max`` from Kriging models of ``records``."""

    model, _ = fit_objective_models(
        list(records), np.asarray(lower), np.asarray(upper), log_J=True, seed=seed
    )
    out = []
    for k, name in enumerate(("log10 J", "acc_max")):
        out.append(
            sobol_indices(lambda X, k=k: model.predict(X)[:, k], lower, upper, n, seed, names, name)
        )
    return out[0], out[1]
