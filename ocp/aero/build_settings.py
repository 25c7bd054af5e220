"""The build settings of a Kriging aerodynamic database: samples, rounds, target error,
kernel, input warping and the use of the source's exact derivatives.  All of them are
part of the database's cache key (:func:`ocp.aero.cache.cache_key`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

__all__ = ["DatabaseSettings"]


@dataclass(frozen=True)
class DatabaseSettings:
    """Build settings of a database (all part of the cache key).

    Attributes
    ----------
    n_initial : int
        Latin-hypercube size (>= 2, and >= number of free coordinates + 1).
    n_max : int
        Sample budget (>= n_initial).
    k_per_round : int
        Infill points per round (>= 1).
    target_loo_pct : float
        Stop when every output's LOO RMSE is <= this percent of its range (> 0).
    seed : int
        Seed of the design, the candidates and the fits.
    kernel : {"auto", "gaussian", "matern52"}
        Correlation kernel; ``"auto"`` (default): per output, Gaussian or Matern-5/2,
        whichever has the lower closed-form LOO RMSE (chosen again in every adaptive
        round; the nugget stays the interpolating floor). On the JSBSim 737 (60 samples,
        seeds 0-3, 50 x 50 grid) it gives grid RMSE CL 0.09-0.12 %, CD 0.85-0.96 %,
        Cm 0.08-0.12 %, against CL 0.24-0.44 %, CD 0.97-3.0 %, Cm 0.12-0.15 % with
        "gaussian" (most outputs end with Matern-5/2).
    warp : {"auto", "none"}
        Input warping at the source's known corners (``surrogate.HingeWarp``).
        ``"auto"`` (default): when the source declares them (``source.breakpoints()``,
        e.g. the table breakpoints of a JSBSim aircraft), one smoothed hinge feature per
        breakpoint strictly inside the sampled box; ``"none"``: the raw inputs only. See
        ``docs/guides/aero_database.md`` ("Accuracy").
    gradient : {"auto", "on", "off"}
        Use of the source's exact input derivatives (:func:`ocp.aero.base.gradient_use`).
        ``"auto"`` (default): where the source has them (DATCOM, a Python function with
        its derivatives), fit ordinary and gradient-enhanced Kriging
        (``surrogate.GradientKriging``) on the final samples and keep, per output, the
        lower leave-one-out RMSE; for a source without them (JSBSim, CSV) it is ``"off"``.
        ``"on"``: gradient-enhanced Kriging for every output (an error for a source
        without derivatives); ``"off"``: ordinary Kriging only. The samples themselves
        (Latin hypercube and infill) are chosen by ordinary Kriging in every case.
    """

    n_initial: int = 30
    n_max: int = 60
    k_per_round: int = 5
    target_loo_pct: float = 0.5
    seed: int = 0
    kernel: Literal["gaussian", "matern52", "auto"] = "auto"
    warp: Literal["auto", "none"] = "auto"
    gradient: Literal["auto", "on", "off"] = "auto"

    def __post_init__(self) -> None:
        for name, lo in (("n_initial", 2), ("k_per_round", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < lo:
                raise ValueError(f"{name}={v!r}: must be an integer >= {lo}")
        if int(self.n_max) != self.n_max or self.n_max < self.n_initial:
            raise ValueError(
                f"n_max={self.n_max!r}: must be an integer >= n_initial={self.n_initial}"
            )
        if not (math.isfinite(self.target_loo_pct) and self.target_loo_pct > 0.0):
            raise ValueError(f"target_loo_pct={self.target_loo_pct!r}: must be > 0 (percent)")
        if self.kernel not in ("gaussian", "matern52", "auto"):
            raise ValueError(
                f"kernel={self.kernel!r}: allowed 'gaussian', 'matern52' or "
                "'auto' (per output by LOO, see surrogate.Kriging)"
            )
        if self.warp not in ("auto", "none"):
            raise ValueError(
                f"warp={self.warp!r}: allowed 'auto' (hinges at the source's breakpoints) or 'none'"
            )
        if self.gradient not in ("auto", "on", "off"):
            raise ValueError(f"gradient={self.gradient!r}: allowed 'auto', 'on' or 'off'")
