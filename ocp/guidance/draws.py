"""Seeded microburst draws for the guidance Monte Carlo, tied to measured statistics.

Every draw is one microburst on the approach, from one of two families (equal odds):
the project's KW/X1/XL microburst (``KWMicroburst``) and the Oseguera-Bowles downburst
(``OsegueraBowles``).  The distributions (lognormal, truncated; ``MicroburstPrior``):

* **Strength**: the outflow velocity difference ``dV`` (headwind peak to tailwind peak,
  m/s), median 22 m/s (the JAWS Doppler-radar microbursts, Wilson et al., J. Climate
  Appl. Meteor. 23, 1984), log-spread 0.4, truncated to [8, 60] m/s: 6.8 % of the
  draws have ``dV`` above 40 m/s (KW above 20 m/s), where on the default approach every
  classic law but one already crashes (``docs/guides/guidance.md``).  KW family: ``KW = dV / 2``;
  Oseguera-Bowles: ``u_max = dV / 2``.
* **Size**, KW family: the distance ``D`` between the two outflow peaks, median 3.1 km
  (JAWS), log-spread 0.3, truncated to [1, 4] km (a microburst's outflow is at most 4 km
  across, Fujita); the peaks of ``KWMicroburst`` are ``XL / 3`` apart, so ``XL = 3 D``.
  Oseguera-Bowles: the downdraft radius ``R`` from a downdraft width ``2 R`` of median
  1 km (JAWS), log-spread 0.3, truncated to [0.5, 2] km; its outflow peaks are then
  ``2.24 R`` apart.  (One ``R`` cannot give both JAWS scales: the two families bracket
  them, a broad and a narrow burst.)
* **Height of the peak outflow** (Oseguera-Bowles): median 75 m (JAWS), log-spread 0.3,
  truncated to [30, 200] m, by scaling ``zstar`` and ``eps`` together (ratio 20/3).
* **Position**: the core uniform between 25 % and 95 % of the way from the approach start
  to the threshold (``X1 = core - XL / 2``; ``x_core = core``).
* **A severe tail** (``severe_fraction`` = 8 % of the draws): ``dV`` uniform in
  [40, 60] m/s with a narrow burst, peaks 1-1.5 km apart (KW) or a downdraft 500-700 m
  wide (Oseguera-Bowles).  The JAWS-tied distributions above are broad in size and rarely
  give a strong *and* narrow burst (about 0.1 % of draws), which is what no law survives
  on this approach (a KW burst of dV 50 m/s with peaks 1 km apart crashes every classic
  law, ``docs/guides/guidance.md``); a comparison of laws needs such draws to tell them
  apart.  The tail is decided by a second generator ``default_rng([seed, index, 1])``,
  so every other draw is exactly that of the JAWS-tied distributions alone
  (``severe_fraction = 0``).

Draw ``i`` of seed ``s`` uses its own generator ``default_rng([s, i])``: asking for more
draws adds draws and never changes the earlier ones (a resumed Monte Carlo sees the same).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ocp.model.wind_field import WindField
from ocp.model.wind_models import KWMicroburst, OsegueraBowles

__all__ = [
    "FAMILIES",
    "MicroburstDraw",
    "MicroburstPrior",
    "draw_microbursts",
    "microburst_draw",
]

#: The microburst families of the draws.
FAMILIES = ("microburst", "oseguera_bowles")


@dataclass(frozen=True)
class MicroburstPrior:
    """Distributions of the draws (see the module docstring); lengths in m, speeds in m/s.

    Each quantity is ``median * exp(spread * N(0, 1))`` clipped to ``[lo, hi]``.
    """

    dV_median: float = 22.0
    dV_spread: float = 0.4
    dV_range: tuple[float, float] = (8.0, 60.0)
    peak_distance_median: float = 3100.0
    peak_distance_spread: float = 0.3
    peak_distance_range: tuple[float, float] = (1000.0, 4000.0)
    downdraft_width_median: float = 1000.0
    downdraft_width_spread: float = 0.3
    downdraft_width_range: tuple[float, float] = (500.0, 2000.0)
    z_peak_median: float = 75.0
    z_peak_spread: float = 0.3
    z_peak_range: tuple[float, float] = (30.0, 200.0)
    core_fraction: tuple[float, float] = (0.25, 0.95)
    severe_fraction: float = 0.08
    severe_dV_range: tuple[float, float] = (40.0, 60.0)
    severe_peak_distance_range: tuple[float, float] = (1000.0, 1500.0)
    severe_downdraft_width_range: tuple[float, float] = (500.0, 700.0)

    def __post_init__(self) -> None:
        for name in ("dV", "peak_distance", "downdraft_width", "z_peak"):
            med, spread = getattr(self, f"{name}_median"), getattr(self, f"{name}_spread")
            lo, hi = getattr(self, f"{name}_range")
            if not (0.0 < lo <= med <= hi and spread >= 0.0):
                raise ValueError(
                    f"MicroburstPrior.{name}: need 0 < lo <= median <= hi and spread >= 0; "
                    f"got median {med!r}, spread {spread!r}, range ({lo!r}, {hi!r})"
                )
        if not 0.0 <= self.severe_fraction <= 1.0:
            raise ValueError(
                f"MicroburstPrior.severe_fraction = {self.severe_fraction!r}: must be in [0, 1]"
            )
        for name in (
            "severe_dV_range",
            "severe_peak_distance_range",
            "severe_downdraft_width_range",
        ):
            lo, hi = getattr(self, name)
            if not 0.0 < lo <= hi:
                raise ValueError(f"MicroburstPrior.{name} = {(lo, hi)!r}: need 0 < lo <= hi")
        a, b = self.core_fraction
        if not (0.0 <= a < b <= 1.0):
            raise ValueError(
                f"MicroburstPrior.core_fraction = {self.core_fraction!r}: need 0 <= a < b <= 1"
            )


@dataclass(frozen=True)
class MicroburstDraw:
    """One drawn microburst.

    Attributes
    ----------
    index
        Draw number (0-based) within its seed.
    family
        ``"microburst"`` or ``"oseguera_bowles"``.
    dV_mps
        Outflow velocity difference, m/s.
    params
        The wind model's parameters (the ``[wind]`` table's keys, SI units).
    severe
        Drawn from the severe tail (``MicroburstPrior.severe_fraction``).
    """

    index: int
    family: str
    dV_mps: float
    params: dict[str, float]
    severe: bool = False

    def wind(self) -> WindField:
        """The wind field of the draw."""
        cls = KWMicroburst if self.family == "microburst" else OsegueraBowles
        return cls(**self.params)

    def to_dict(self) -> dict:
        """JSON-ready record."""
        return asdict(self)


def _lognormal(rng: np.random.Generator, median: float, spread: float, rng_: tuple) -> float:
    return float(np.clip(median * math.exp(spread * rng.standard_normal()), *rng_))


def draw_microbursts(
    n: int,
    seed: int,
    x_start_m: float,
    x_threshold_m: float,
    prior: MicroburstPrior | None = None,
) -> list[MicroburstDraw]:
    """``n`` seeded draws for an approach from ``x_start_m`` to ``x_threshold_m``
    (draws ``0 .. n-1`` of :func:`microburst_draw`)."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"draws = {n!r}: must be an integer >= 1")
    return [microburst_draw(i, seed, x_start_m, x_threshold_m, prior) for i in range(n)]


def microburst_draw(
    index: int,
    seed: int,
    x_start_m: float,
    x_threshold_m: float,
    prior: MicroburstPrior | None = None,
) -> MicroburstDraw:
    """Draw ``index`` of ``seed``, from its own generator ``default_rng([seed, index])``."""
    if not (isinstance(index, int) and index >= 0):
        raise ValueError(f"draw index = {index!r}: must be an integer >= 0")
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"seed = {seed!r}: must be an integer >= 0")
    if not x_threshold_m > x_start_m:
        raise ValueError(f"threshold {x_threshold_m!r} m must lie after the start {x_start_m!r} m")
    p = prior or MicroburstPrior()
    rng = np.random.default_rng([seed, index])
    family = FAMILIES[int(rng.integers(0, 2))]
    dV = _lognormal(rng, p.dV_median, p.dV_spread, p.dV_range)
    a, b = p.core_fraction
    core = x_start_m + float(rng.uniform(a, b)) * (x_threshold_m - x_start_m)
    # the severe tail: its own generator, so that the other draws stay those of the
    # JAWS-tied distributions alone
    tail = np.random.default_rng([seed, index, 1])
    severe = bool(tail.uniform() < p.severe_fraction)
    if severe:
        dV = float(tail.uniform(*p.severe_dV_range))
    if family == "microburst":
        D = _lognormal(rng, p.peak_distance_median, p.peak_distance_spread, p.peak_distance_range)
        if severe:
            D = float(tail.uniform(*p.severe_peak_distance_range))
        XL = 3.0 * D
        params = {"KW": 0.5 * dV, "X1": core - 0.5 * XL, "XL": XL}
    else:
        width = _lognormal(
            rng, p.downdraft_width_median, p.downdraft_width_spread, p.downdraft_width_range
        )
        if severe:
            width = float(tail.uniform(*p.severe_downdraft_width_range))
        z_peak = _lognormal(rng, p.z_peak_median, p.z_peak_spread, p.z_peak_range)
        zs = z_peak / _OB_ZPEAK_PER_ZSTAR
        params = {
            "u_max": 0.5 * dV,
            "R": 0.5 * width,
            "zstar": zs,
            "eps": zs * _OB_EPS_RATIO,
            "x_core": core,
        }
    return MicroburstDraw(index, family, dV, params, severe)


#: The Oseguera-Bowles shape of the draws: the model's default (zstar 200 m, eps 30 m),
#: scaled so that its peak-outflow height is the drawn one (z_peak is linear in the scale).
_OB_SHAPE = OsegueraBowles()
_OB_EPS_RATIO = _OB_SHAPE.eps / _OB_SHAPE.zstar
_OB_ZPEAK_PER_ZSTAR = _OB_SHAPE.z_peak / _OB_SHAPE.zstar
