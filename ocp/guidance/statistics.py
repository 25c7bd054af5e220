"""Monte Carlo statistics of guided flights: rates with bootstrap intervals, margins.

``summarize(outcomes)`` turns the :class:`~ocp.guidance.outcome.FlightOutcome` of every
draw of one method into the figures issue 14 reports: probability of crash with a
percentile-bootstrap confidence interval (resampling the draws), probability of a
stabilized arrival, and the 5th percentile of the altitude margin.  With all draws equal
(0 or n crashes) the bootstrap interval collapses to the point; the Wilson score interval
is given beside it, which does not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import NormalDist

import numpy as np

from ocp.guidance.outcome import FlightOutcome

__all__ = ["bootstrap_ci", "summarize", "wilson_ci"]


def bootstrap_ci(
    flags: Sequence[bool], level: float = 0.95, n_boot: int = 4000, seed: int = 0
) -> tuple[float, float]:
    """Percentile-bootstrap interval of the mean of 0/1 ``flags`` (resampling them)."""
    x = np.asarray(flags, float)
    if x.size == 0:
        raise ValueError("bootstrap_ci needs at least one flag")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level = {level!r}: must be in (0, 1)")
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(n_boot, x.size))].mean(axis=1)
    lo, hi = np.quantile(means, [0.5 * (1.0 - level), 0.5 * (1.0 + level)])
    return float(lo), float(hi)


def wilson_ci(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n``."""
    if not (n >= 1 and 0 <= k <= n):
        raise ValueError(f"wilson_ci: need 0 <= k <= n, n >= 1; got k = {k}, n = {n}")
    z = NormalDist().inv_cdf(0.5 * (1.0 + level))
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def summarize(
    outcomes: Sequence[FlightOutcome],
    J: Sequence[float] | None = None,
    acc_max: Sequence[float] | None = None,
    level: float = 0.95,
    seed: int = 0,
) -> dict:
    """``{"draws", "p_crash", "p_crash_ci", "p_crash_wilson", "p_stabilized",
    "h_margin_p5_m"}`` of one method's flights, and ``"J_median"``, ``"acc_max_median"``
    when ``J`` and ``acc_max`` (one per flight, over the optimizer's horizon) are given: a
    crashed flight counts as infinitely bad (its J and acc_max as ``inf``), so a median
    above the crash rate's share is ``inf``."""
    if not outcomes:
        raise ValueError("summarize needs at least one outcome")
    crashed = [o.crashed for o in outcomes]
    n, k = len(crashed), int(sum(crashed))
    extra = {}
    for name, vals in (("J_median", J), ("acc_max_median", acc_max)):
        if vals is None:
            continue
        if len(vals) != n:
            raise ValueError(f"{name}: {len(vals)} values for {n} outcomes")
        v = np.where(crashed, np.inf, np.asarray(vals, float))
        extra[name] = float(np.median(v))
    return extra | {
        "draws": n,
        "p_crash": k / n,
        "p_crash_ci": list(bootstrap_ci(crashed, level, seed=seed)),
        "p_crash_wilson": list(wilson_ci(k, n, level)),
        "p_stabilized": float(np.mean([o.stabilized for o in outcomes])),
        "h_margin_p5_m": float(np.percentile([o.h_margin_m for o in outcomes], 5.0)),
    }
