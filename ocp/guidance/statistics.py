"""Monte Carlo statistics of guided flights: rates with intervals, margins, paired tests.

``summarize(outcomes)`` turns the :class:`~ocp.guidance.outcome.FlightOutcome` of every
draw of one method into its figures: probability of crash with a percentile-bootstrap
interval (resampling the draws) and scipy's Wilson score and exact (Clopper-Pearson)
intervals, probability of a stabilized arrival, and the 5th percentile of the altitude
margin.  With all draws equal (0 or n crashes) the bootstrap interval
collapses to the point; the Wilson and exact intervals do not.

Every method flies the same draws, so two methods are compared draw by draw
(:func:`paired_comparison`): the exact McNemar test on the crash outcomes (only the draws
where one crashed and the other did not carry information) and the median of the
per-draw J ratio with a bootstrap interval.  Paired, 200 draws separate crash rates that
unpaired intervals cannot.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.stats import binomtest

from ocp.guidance.outcome import FlightOutcome

__all__ = [
    "bootstrap_ci",
    "clopper_pearson_ci",
    "mcnemar_exact_p",
    "paired_comparison",
    "summarize",
    "wilson_ci",
]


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
    """Wilson score interval of a proportion ``k / n`` (scipy's binomial test, method
    ``"wilson"``: the score interval without continuity correction, equal to the closed
    form ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``)."""
    if not (n >= 1 and 0 <= k <= n):
        raise ValueError(f"wilson_ci: need 0 <= k <= n, n >= 1; got k = {k}, n = {n}")
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="wilson")
    return float(ci.low), float(ci.high)


def clopper_pearson_ci(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) interval of a proportion ``k / n`` (scipy's binomial test):
    covers the true proportion with probability at least ``level`` for every n."""
    if not (n >= 1 and 0 <= k <= n):
        raise ValueError(f"clopper_pearson_ci: need 0 <= k <= n, n >= 1; got k = {k}, n = {n}")
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="exact")
    return float(ci.low), float(ci.high)


def mcnemar_exact_p(better: int, worse: int) -> float:
    """Two-sided exact McNemar p-value from the discordant pairs: ``better`` draws where
    only the other method crashed, ``worse`` where only the reference did (a binomial test
    of ``better`` out of ``better + worse`` at 1/2; 1 without discordant draws)."""
    if better < 0 or worse < 0:
        raise ValueError(f"mcnemar_exact_p: counts must be >= 0; got {better}, {worse}")
    n = better + worse
    return 1.0 if n == 0 else float(binomtest(int(better), int(n), 0.5).pvalue)


def paired_comparison(
    ref_crashed: Sequence[bool],
    other_crashed: Sequence[bool],
    ref_J: Sequence[float],
    other_J: Sequence[float],
    level: float = 0.95,
    n_boot: int = 4000,
    seed: int = 0,
) -> dict:
    """A method against a reference on the same draws (index ``i`` is one draw for both).

    ``{"nmpc_better", "nmpc_worse", "p_value", "J_ratio_median", "J_ratio_ci", "pairs"}``
    with the reference in the role of the NMPC: ``nmpc_better`` counts the draws where
    only the other method crashed, ``nmpc_worse`` where only the reference did;
    ``p_value`` is the exact McNemar test of the two; ``J_ratio_median`` the median over
    the draws where neither crashed of ``other_J / ref_J`` (above 1: the reference flew
    the better approach), with a percentile-bootstrap interval resampling those draws
    (``None`` when fewer than two such draws)."""
    n = len(ref_crashed)
    if not (len(other_crashed) == len(ref_J) == len(other_J) == n):
        raise ValueError("paired_comparison: one crash flag and one J per draw for both")
    rc, oc = np.asarray(ref_crashed, bool), np.asarray(other_crashed, bool)
    better, worse = int(np.sum(oc & ~rc)), int(np.sum(rc & ~oc))
    both = ~rc & ~oc
    rj, oj = np.asarray(ref_J, float)[both], np.asarray(other_J, float)[both]
    ok = np.isfinite(rj) & np.isfinite(oj) & (rj > 0.0)
    ratio = oj[ok] / rj[ok]
    med: float | None = None
    ci: list[float] | None = None
    if ratio.size >= 2:
        med = float(np.median(ratio))
        rng = np.random.default_rng(seed)
        meds = np.median(ratio[rng.integers(0, ratio.size, size=(n_boot, ratio.size))], axis=1)
        lo, hi = np.quantile(meds, [0.5 * (1.0 - level), 0.5 * (1.0 + level)])
        ci = [float(lo), float(hi)]
    return {
        "nmpc_better": better,
        "nmpc_worse": worse,
        "p_value": mcnemar_exact_p(better, worse),
        "J_ratio_median": med,
        "J_ratio_ci": ci,
        "pairs": int(ratio.size),
    }


def summarize(
    outcomes: Sequence[FlightOutcome],
    J: Sequence[float] | None = None,
    acc_max: Sequence[float] | None = None,
    level: float = 0.95,
    seed: int = 0,
) -> dict:
    """``{"draws", "p_crash", "p_crash_ci", "p_crash_wilson", "p_crash_exact",
    "p_stabilized", "h_margin_p5_m"}`` of one method's flights, and ``"J_median"``,
    ``"acc_max_median"`` when ``J`` and ``acc_max`` (one per flight) are given: a crashed
    flight counts as infinitely bad (its J and acc_max as ``inf``), so a median above the
    crash rate's share is ``inf``."""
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
        "p_crash_exact": list(clopper_pearson_ci(k, n, level)),
        "p_stabilized": float(np.mean([o.stabilized for o in outcomes])),
        "h_margin_p5_m": float(np.percentile([o.h_margin_m for o in outcomes], 5.0)),
    }
