"""Pareto fronts and their quality: dominance, normalization, hypervolume, IGD.

Both objectives are minimized.  For the hypervolume every method is measured in the same
normalized objective space, with one reference point:

    f1 = max(0, log10(J / J_min) / log10(J_max / J_min))     (J on a log scale)
    f2 = acc_max / acc_hi

and the reference point ``(1, 1)``, i.e. ``J = J_max`` and ``acc_max = acc_hi``, so every
hypervolume lies in [0, 1].  The defaults ``J_min = 1e-4``, ``J_max = 1e8`` and
``acc_hi = 10 m/s^2`` (about 1 g) bracket the optimal-control fronts (J of order 1-1e3
through the microburst, down to 1e-7 from the trim in still air) and the paper's
fixed-control designs (J of order 1e3-1e7); the log scale keeps differences between OCP
fronts visible while the fixed-control front still scores.  J below ``J_min`` counts as
``J_min``; points beyond the reference point add nothing.  The ``[moo]`` keys
``hv_J_min``, ``hv_J_max`` and ``hv_acc_max`` change the values (then compare only runs
measured with the same ones).
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = [
    "igd_scaled",
    "Normalization",
    "DEFAULT_NORMALIZATION",
    "pareto_mask",
    "hypervolume",
    "hypervolume_2d",
    "igd",
    "igd_points",
    "hypervolume_history",
    "dominates_front",
]


@dataclass(frozen=True)
class Normalization:
    """Normalization of ``(J, acc_max)`` for hypervolume and IGD.

    Attributes
    ----------
    J_min, J_max
        J values mapped to 0 and 1 (log scale), -.
    acc_hi
        acc_max mapped to 1, m/s^2.
    """

    J_min: float = 1e-4
    J_max: float = 1e8
    acc_hi: float = 10.0

    def __post_init__(self) -> None:
        if not 0.0 < self.J_min < self.J_max:
            raise ValueError(f"need 0 < J_min < J_max, got {self.J_min!r}, {self.J_max!r}")
        if not self.acc_hi > 0.0:
            raise ValueError(f"acc_hi = {self.acc_hi!r} m/s^2 must be positive")

    @property
    def reference_point(self) -> tuple[float, float]:
        """The reference point in raw objectives ``(J, acc_max)``."""
        return (self.J_max, self.acc_hi)

    def __call__(self, F: np.ndarray) -> np.ndarray:
        """Normalized objectives, shape (n, 2), of raw ``F = [[J, acc_max], ...]``."""
        F = np.asarray(F, dtype=float).reshape(-1, 2)
        J = np.maximum(F[:, 0], 1e-300)
        f1 = np.maximum(np.log10(J / self.J_min) / np.log10(self.J_max / self.J_min), 0.0)
        return np.column_stack([f1, F[:, 1] / self.acc_hi])


DEFAULT_NORMALIZATION = Normalization()


def pareto_mask(F: np.ndarray) -> np.ndarray:
    """Boolean mask of the non-dominated rows of ``F`` (n, m), minimization.

    A row is dominated if another is no worse in every objective and better in one.
    Exact duplicates are all kept.  Rows with NaN are never non-dominated.
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2:
        raise ValueError(f"F must have shape (n, m), got {F.shape}")
    ok = np.all(np.isfinite(F), axis=1)
    if F.shape[1] == 2:
        return _pareto_mask_2d(F, ok)
    mask = ok.copy()
    for i in np.flatnonzero(ok):
        others = F[ok]
        dom = np.all(others <= F[i], axis=1) & np.any(others < F[i], axis=1)
        mask[i] = not np.any(dom)
    return mask


def _pareto_mask_2d(F: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """:func:`pareto_mask` for two objectives by one sort, O(n log n) and vectorized: a
    point is non-dominated iff its ``f2`` is the least among the points of its ``f1`` and
    below every ``f2`` of smaller ``f1`` (so exact duplicates are all kept)."""
    idx = np.flatnonzero(ok)
    mask = np.zeros(F.shape[0], bool)
    if idx.size == 0:
        return mask
    order = idx[np.lexsort((F[idx, 1], F[idx, 0]))]
    f1, f2 = F[order, 0], F[order, 1]
    start = np.concatenate([[True], f1[1:] != f1[:-1]])  # first point of each f1 group
    group = np.cumsum(start) - 1
    low = f2[start][group]  # the least f2 of each point's f1 group (sorted by f2 in it)
    best = np.minimum.accumulate(f2[start])  # least f2 up to each group, inclusive
    before = np.concatenate([[np.inf], best[:-1]])[group]  # ... of the smaller f1 only
    mask[order[(f2 == low) & (low < before)]] = True
    return mask


def hypervolume_2d(F: np.ndarray, ref: tuple[float, float]) -> float:
    """Exact 2-D hypervolume (area dominated by ``F`` and bounded by ``ref``), by sweep."""
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    F = F[np.all(np.isfinite(F), axis=1) & np.all(F < np.asarray(ref), axis=1)]
    if F.size == 0:
        return 0.0
    F = F[np.lexsort((F[:, 1], F[:, 0]))]
    area, best2 = 0.0, ref[1]
    for i in range(F.shape[0]):
        if F[i, 1] < best2:
            nxt = ref[0]
            area += (nxt - F[i, 0]) * (best2 - F[i, 1])
            best2 = F[i, 1]
    return float(area)


def hypervolume(F: np.ndarray, norm: Normalization = DEFAULT_NORMALIZATION) -> float:
    """Hypervolume of raw objectives ``F`` (n, 2) in the normalized space, ref ``(1, 1)``.

    Computed with ``pymoo.indicators.hv.HV``; 0 for an empty or fully dominated set.
    """
    from pymoo.indicators.hv import HV

    Z = norm(F)
    Z = Z[np.all(np.isfinite(Z), axis=1) & np.all(Z < 1.0, axis=1)]
    if Z.shape[0] == 0:
        return 0.0
    return float(HV(ref_point=np.ones(2))(Z))


def igd(
    F: np.ndarray, reference_front: np.ndarray, norm: Normalization = DEFAULT_NORMALIZATION
) -> float:
    """Inverted generational distance of ``F`` to ``reference_front`` (normalized space).

    The mean distance from each reference point to the nearest point of ``F``
    (:func:`igd_points`); ``inf`` when ``F`` is empty.
    """
    Z = norm(F)
    Z = Z[np.all(np.isfinite(Z), axis=1)]
    R = norm(reference_front)
    R = R[np.all(np.isfinite(R), axis=1)]
    if Z.shape[0] == 0 or R.shape[0] == 0:
        return float("inf")
    return igd_points(Z, R)


def igd_scaled(
    F: np.ndarray, reference_front: np.ndarray, scale: Callable[[np.ndarray], np.ndarray]
) -> float:
    """IGD of the non-dominated points of ``F`` (n, 2) to ``reference_front`` after both are
    mapped by ``scale`` (e.g. :meth:`moo.methods.exact_front.ExactReference.scale`: ideal at
    0, nadir at 1, so each objective weighs by the front's own extent); ``inf`` when ``F`` has no
    finite point.  Dominated points of ``F`` are left out: a method is measured by its
    front, not by the points it rejected."""
    F = np.asarray(F, float).reshape(-1, 2)
    F = F[np.all(np.isfinite(F), axis=1)]
    R = np.asarray(reference_front, float).reshape(-1, 2)
    if F.shape[0] == 0 or R.shape[0] == 0:
        return float("inf")
    return igd_points(scale(F[pareto_mask(F)]), scale(R))


def igd_points(Z: np.ndarray, R: np.ndarray) -> float:
    """The mean Euclidean distance from each reference point ``R`` (m, k) to its nearest
    point of ``Z`` (n, k): pymoo's ``IGD(R)(Z)``, by a k-d tree of ``Z`` in O((n + m)
    log n) time and O(n + m) memory, where pymoo's distance matrix takes O(n m) (a GA's
    45 000 evaluations against a front of thousands is gigabytes)."""
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(np.asarray(Z, float)).query(np.asarray(R, float))
    return float(np.mean(dist))


def hypervolume_history(
    F: np.ndarray, norm: Normalization = DEFAULT_NORMALIZATION, every: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Hypervolume of the first ``k`` rows of ``F`` (in evaluation order).

    Returns
    -------
    counts : ndarray (m,)
        Numbers of evaluations ``k``.
    hv : ndarray (m,)
        Hypervolume of rows ``F[:k]`` (NaN rows are failed evaluations).
    """
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    Z = norm(F)
    counts = list(range(every, F.shape[0] + 1, every))
    if F.shape[0] and (not counts or counts[-1] != F.shape[0]):
        counts.append(F.shape[0])
    # Incremental: the hypervolume changes only when a point enters the running
    # non-dominated set, by the area it adds, computed from its neighbours on the front
    # (kept sorted by the first objective) and the points it removes.  Each point costs a
    # bisection and amortized O(1) work: 45 000 GA evaluations with a front of 11 000
    # took minutes when every entry re-summed the whole front.
    f1: list[float] = []  # the running front inside the reference box, z1 ascending
    f2: list[float] = []  # ... and z2 descending
    value = 0.0
    at = {}
    wanted = set(counts)
    for k, (z1, z2) in enumerate(Z.tolist(), start=1):
        if z1 < 1.0 and z2 < 1.0:  # False for NaN too: outside the box adds nothing
            value += _enter(f1, f2, z1, z2)
        if k in wanted:
            at[k] = value
    hv = [at[k] for k in counts]
    return np.asarray(counts, dtype=int), np.asarray(hv, dtype=float)


def _enter(f1: list[float], f2: list[float], z1: float, z2: float) -> float:
    """Add ``(z1, z2)`` to the non-dominated staircase ``(f1, f2)`` (sorted, ``z1`` up and
    ``z2`` down; changed in place) unless a point of it weakly dominates it; the area it
    adds to the hypervolume with reference ``(1, 1)``."""
    n = len(f1)
    i = bisect.bisect_left(f1, z1)  # f1[:i] < z1
    if (i > 0 and f2[i - 1] <= z2) or (i < n and f1[i] == z1 and f2[i] <= z2):
        return 0.0
    j = i
    while j < n and f2[j] >= z2:  # f1 >= z1 and f2 >= z2: dominated by the new point
        j += 1
    # The old front's cover of the box [z1, 1] x [z2, 1] is the staircase of the left
    # neighbour (projected onto x = z1), the removed points and the right neighbour
    # (projected onto y = z2); the new point adds the rest of the box.
    xs = [z1, *f1[i:j], f1[j] if j < n else 1.0]
    ys = [f2[i - 1] if i > 0 else 1.0, *f2[i:j], z2]
    covered = sum((xs[m + 1] - xs[m]) * (1.0 - ys[m]) for m in range(len(xs) - 1))
    covered += (1.0 - xs[-1]) * (1.0 - ys[-1])
    f1[i:j] = [z1]
    f2[i:j] = [z2]
    return (1.0 - z1) * (1.0 - z2) - covered


def dominates_front(A: np.ndarray, B: np.ndarray) -> float:
    """Fraction of the non-dominated points of ``B`` dominated by some point of ``A``."""
    A = np.asarray(A, dtype=float).reshape(-1, 2)
    B = np.asarray(B, dtype=float).reshape(-1, 2)
    A = A[pareto_mask(A)] if A.size else A
    B = B[pareto_mask(B)] if B.size else B
    if B.shape[0] == 0:
        return 1.0
    if A.shape[0] == 0:
        return 0.0
    hit = [bool(np.any(np.all(A <= b, axis=1) & np.any(A < b, axis=1))) for b in B]
    return float(np.mean(hit))
