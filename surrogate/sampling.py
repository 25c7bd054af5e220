"""Latin hypercube sampling in a box and scaling to/from the unit box."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["as_bounds", "latin_hypercube", "scale_to_unit", "scale_from_unit"]


def as_bounds(bounds: ArrayLike, name: str = "bounds") -> NDArray[np.float64]:
    """Validate a box given as rows ``(lower, upper)``.

    Parameters
    ----------
    bounds : array_like of shape (d, 2)
        Lower and upper bound of every input (any units).
    name : str
        Name used in error messages.

    Returns
    -------
    ndarray of shape (d, 2)

    Raises
    ------
    ValueError
        If the shape is wrong, a bound is not finite, or ``lower >= upper``.
    """
    b = np.asarray(bounds, dtype=float)
    if b.ndim == 1 and b.size == 2:
        b = b[None, :]
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise ValueError(f"{name} must have shape (d, 2) with rows (lower, upper); got {b.shape}")
    if not np.all(np.isfinite(b)):
        raise ValueError(f"{name} must be finite; got {b.tolist()}")
    bad = np.flatnonzero(b[:, 0] >= b[:, 1])
    if bad.size:
        raise ValueError(
            f"{name}: lower must be < upper; violated for input(s) {bad.tolist()}: "
            f"{b[bad].tolist()}"
        )
    return b


def latin_hypercube(
    n: int,
    bounds: ArrayLike,
    seed: int | np.random.Generator | None = None,
    optimization: Literal["random-cd"] | None = None,
    scramble: bool = True,
) -> NDArray[np.float64]:
    """Latin hypercube sample of ``n`` points in a box.

    Parameters
    ----------
    n : int
        Number of points (>= 1).
    bounds : array_like of shape (d, 2)
        Box ``(lower, upper)`` per input, in the units of the returned points.
    seed : int, Generator or None
        Seed of ``scipy.stats.qmc.LatinHypercube``; the same seed gives the same sample.
    optimization : {"random-cd", None}
        ``"random-cd"`` improves the centered discrepancy by coordinate permutations.
    scramble : bool
        Random positions inside the strata (True) or strata centres (False).

    Returns
    -------
    ndarray of shape (n, d)
    """
    b = as_bounds(bounds)
    if int(n) != n or n < 1:
        raise ValueError(f"n={n!r} must be an integer >= 1")
    if optimization not in (None, "random-cd"):
        raise ValueError(f"optimization={optimization!r} must be None or 'random-cd'")
    # imported here: scipy.stats takes about 0.4 s to import, and a process that only
    # evaluates fitted models never samples
    from scipy.stats import qmc

    sampler = qmc.LatinHypercube(
        d=b.shape[0], scramble=scramble, optimization=optimization, rng=seed
    )
    return scale_from_unit(sampler.random(int(n)), b)


def scale_to_unit(X: ArrayLike, bounds: ArrayLike) -> NDArray[np.float64]:
    """Map points from the box to the unit box, ``u = (x - lower) / (upper - lower)``.

    Parameters
    ----------
    X : array_like of shape (n, d)
    bounds : array_like of shape (d, 2)

    Returns
    -------
    ndarray of shape (n, d)
    """
    b = as_bounds(bounds)
    x = np.asarray(X, dtype=float)
    if x.shape[-1] != b.shape[0]:
        raise ValueError(f"X has {x.shape[-1]} columns but bounds has {b.shape[0]} rows")
    return (x - b[:, 0]) / (b[:, 1] - b[:, 0])


def scale_from_unit(U: ArrayLike, bounds: ArrayLike) -> NDArray[np.float64]:
    """Map points from the unit box to the box, ``x = lower + u (upper - lower)``.

    Parameters
    ----------
    U : array_like of shape (n, d)
    bounds : array_like of shape (d, 2)

    Returns
    -------
    ndarray of shape (n, d)
    """
    b = as_bounds(bounds)
    u = np.asarray(U, dtype=float)
    if u.shape[-1] != b.shape[0]:
        raise ValueError(f"U has {u.shape[-1]} columns but bounds has {b.shape[0]} rows")
    return b[:, 0] + u * (b[:, 1] - b[:, 0])
