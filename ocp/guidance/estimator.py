"""The wind as a feedback law can know it: air data against inertial velocity.

A guidance law flown in JSBSim sees what an airliner measures (``Measurement``): ground
velocity ``(vx, vh)`` from the inertial reference, true airspeed ``V``, angle of attack
``alpha`` and pitch attitude ``theta``.  In the vertical plane (wings level, no
sideslip) the air-relative flight-path angle is ``gamma_a = theta - alpha`` and the wind
is the ground velocity minus the air velocity::

    Wx = vx - V cos(theta - alpha)          (tailwind positive, m/s)
    Wh = vh - V sin(theta - alpha)          (updraft positive, m/s)

:func:`measured_wind` is that difference at one sample.  :class:`WindEstimator` filters
it (first order, time constant ``tau_s``, exact discretization) and estimates its rate
(a second first-order filter on the finite difference of the filtered wind), so that a
receding-horizon controller can *hold* the current wind over its horizon or *extrapolate*
it linearly in time for at most ``extrapolate_max_s``.  Nothing here knows the
microburst's position, size or strength.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ocp.validate.replay import Measurement

__all__ = ["ESTIMATOR_MODES", "WindEstimate", "WindEstimator", "measured_wind"]

#: How an estimate is carried over a horizon: held constant, or extrapolated in time.
ESTIMATOR_MODES = ("hold", "extrapolate")


def measured_wind(m: Measurement) -> tuple[float, float]:
    """``(Wx, Wh)`` (m/s) from one measurement: ground minus air velocity."""
    gamma_a = m.theta - m.alpha
    return m.vx - m.V * math.cos(gamma_a), m.vh - m.V * math.sin(gamma_a)


@dataclass(frozen=True)
class WindEstimate:
    """The wind estimate at time ``t`` (s): filtered ``Wx``, ``Wh`` (m/s) and their rates
    ``dWx_dt``, ``dWh_dt`` (m/s^2)."""

    t: float
    Wx: float
    Wh: float
    dWx_dt: float
    dWh_dt: float

    def at(self, ahead_s: float, mode: str = "hold", extrapolate_max_s: float = 5.0):
        """``(Wx, Wh)`` predicted ``ahead_s`` seconds later (``mode`` of ESTIMATOR_MODES;
        extrapolation stops growing after ``extrapolate_max_s``)."""
        if mode not in ESTIMATOR_MODES:
            raise ValueError(f"mode = {mode!r}: allowed {ESTIMATOR_MODES}")
        if mode == "hold":
            return self.Wx, self.Wh
        s = min(max(float(ahead_s), 0.0), extrapolate_max_s)
        return self.Wx + s * self.dWx_dt, self.Wh + s * self.dWh_dt


@dataclass
class WindEstimator:
    """First-order filtered wind from air data and inertial velocity, with its rate.

    Parameters
    ----------
    tau_s
        Time constant of the wind filter, s (> 0).  Air-data noise is absent in JSBSim;
        the filter's job is to give a rate that is not the derivative of a step.
    tau_rate_s
        Time constant of the rate filter, s (> 0).
    """

    tau_s: float = 0.5
    tau_rate_s: float = 1.0
    _last: WindEstimate | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("tau_s", "tau_rate_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"WindEstimator.{name} = {v!r}: must be > 0 s")

    def reset(self) -> None:
        """Forget the past (the next measurement starts the filters)."""
        self._last = None

    @property
    def estimate(self) -> WindEstimate | None:
        """The latest estimate (None before the first measurement)."""
        return self._last

    def update(self, m: Measurement) -> WindEstimate:
        """Fold in one measurement; measurements must come in increasing time."""
        wx, wh = measured_wind(m)
        prev = self._last
        if prev is None:
            self._last = WindEstimate(m.t, wx, wh, 0.0, 0.0)
            return self._last
        dt = m.t - prev.t
        if not dt > 0.0:
            raise ValueError(f"measurement at t = {m.t} s is not after {prev.t} s")
        a = 1.0 - math.exp(-dt / self.tau_s)
        fx, fh = prev.Wx + a * (wx - prev.Wx), prev.Wh + a * (wh - prev.Wh)
        b = 1.0 - math.exp(-dt / self.tau_rate_s)
        rx = prev.dWx_dt + b * ((fx - prev.Wx) / dt - prev.dWx_dt)
        rh = prev.dWh_dt + b * ((fh - prev.Wh) / dt - prev.dWh_dt)
        self._last = WindEstimate(m.t, fx, fh, rx, rh)
        return self._last
