"""Classic feedback laws through a microburst, as JSBSim control laws.

Each law is ``law(t, measurement, u_ff) -> (delta_e, throttle)`` for
:func:`ocp.validate.replay.replay` (it ignores ``u_ff``) and sees only what the aircraft
measures (:class:`~ocp.validate.replay.Measurement`) plus the wind it estimates from
them (:class:`~ocp.guidance.estimator.WindEstimator`).  Shared inner loops (SI units,
radians; ``delta_e`` > 0 is nose down)::

    pitch hold   delta_e  = delta_e_0 - k_theta (theta_cmd - theta) + k_q q
    glide path   theta_cmd = theta_0 + clip(k_h e_h + k_hdot e_vh + k_hi int e_h, +-theta_dev_max)
                 e_h = max(h_path(x), h_floor) - h,   e_vh = vh_path - vh
    autothrottle throttle = throttle_0 + k_V e_V + k_Vi int e_V,   e_V = V_ref - V
    stick shaker theta_cmd <= theta - alpha + alpha_shaker      (where a law says so)

``h_path(x) = h0 - (x - x0) tan(glide_slope)``, ``vh_path = -vx tan(glide_slope)``.
**Windshear detection** (the reactive laws): the F-factor ``F = (dWx/dt)/g - Wh/V`` of the
estimated wind above ``f_trigger`` (0.1, the hazard level of the FAA windshear training
aid) latches the reaction.  The laws:

* ``no-reaction``: the trim controls held.
* ``altitude-guidance``: glide-path hold with the commanded altitude never below
  ``h_floor`` (the threshold crossing height), stick-shaker limited, autothrottle on the
  approach speed (Dogan and Kabamba's altitude guidance, on the glide path).
* ``constant-pitch``: altitude guidance until windshear is detected, then full thrust and
  the pitch attitude ``theta_escape`` (15 deg) held, not alpha limited (the classic
  recovery Hinton compared).
* ``max-alpha``: altitude guidance until detection, then full thrust and alpha held at
  the stick shaker ``alpha_shaker`` (proportional-integral on alpha).
* The two escapes end when the F-factor has stayed below ``f_trigger / 2`` for
  ``exit_s`` (3 s): a go-around climb follows, full thrust and speed on pitch
  (``theta_cmd = theta + k_Vp (V - V_ref)``, within ``[0, theta_escape]``, stick-shaker
  limited).  Neither arrives at the threshold: they trade the landing for height.
* ``ground-speed``: glide-path hold, and the throttle holding the nominal ground speed
  ``V_ref cos(glide_slope)`` but never letting the airspeed below ``V_min`` (Zhao and
  Bryson's ground-referenced landing law: a headwind raises the airspeed, the energy the
  following tailwind takes away).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ocp.guidance.estimator import WindEstimator
from ocp.guidance.outcome import KT
from ocp.model.atmosphere import G0
from ocp.validate.closed_loop import TrackingGains
from ocp.validate.replay import Measurement

__all__ = [
    "CLASSIC_LAWS",
    "ApproachReference",
    "LawGains",
    "GuidanceLaw",
    "make_law",
]


@dataclass(frozen=True)
class ApproachReference:
    """The nominal approach: glide path, speed and the trim the laws start from.

    Attributes
    ----------
    x0, h0
        A point of the glide path (the approach's start), m.
    glide_slope_rad
        Glide-path angle, descending positive, rad.
    V_ref_mps
        Approach true airspeed, m/s.
    theta0_rad, delta_e0_rad, throttle0
        Trim pitch attitude, elevator and throttle on that path.
    """

    x0: float
    h0: float
    glide_slope_rad: float
    V_ref_mps: float
    theta0_rad: float
    delta_e0_rad: float
    throttle0: float

    def h_path(self, x: float) -> float:
        """Glide-path height at ``x``, m."""
        return self.h0 - (x - self.x0) * math.tan(self.glide_slope_rad)


@dataclass(frozen=True)
class LawGains:
    """Gains and limits of the classic laws (SI units, radians); see the module docstring.

    The pitch and speed gains are those of :class:`~ocp.validate.closed_loop.TrackingGains`
    (measured on the default plan); the limits are the 737's (``alpha_shaker_rad`` is the
    project's approach limit ``Aircraft.alpha_max_rad``, 11.5 deg, below the JSBSim 737's
    CLmax at 13.2 deg; ``delta_e_limit_rad`` its elevator travel) and the FAA training
    aid's (``f_trigger``).
    """

    k_theta: float = TrackingGains.k_theta
    k_q: float = TrackingGains.k_q
    k_h: float = TrackingGains.k_h
    k_hdot: float = TrackingGains.k_hdot
    k_hi: float = TrackingGains.k_hi
    theta_dev_max: float = 0.15
    k_V: float = TrackingGains.k_V
    k_Vi: float = TrackingGains.k_Vi
    alpha_shaker_rad: float = 0.20
    delta_e_limit_rad: float = 0.3
    theta_escape_rad: float = math.radians(15.0)
    f_trigger: float = 0.1
    exit_s: float = 3.0
    k_Vp: float = 0.02
    k_alpha_i: float = 0.5
    h_floor_m: float = 15.0
    V_min_below_ref_kt: float = 5.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, int | float) and math.isfinite(v) and 0.0 <= v <= 100.0):
                raise ValueError(f"LawGains.{f.name} = {v!r}: allowed [0, 100]")


#: The classic laws (the optimization-based methods live in :mod:`ocp.guidance.nmpc` and
#: :mod:`ocp.guidance.robust`).
CLASSIC_LAWS = ("no-reaction", "altitude-guidance", "constant-pitch", "max-alpha", "ground-speed")


class GuidanceLaw:
    """One classic law (``name`` in CLASSIC_LAWS); call as a JSBSim control law.

    Attributes after a flight: ``triggered_at_s`` (time of the windshear detection, or
    None), ``estimator`` (the wind estimate it used).
    """

    def __init__(self, name: str, ref: ApproachReference, gains: LawGains | None = None):
        if name not in CLASSIC_LAWS:
            raise ValueError(f"law {name!r}: allowed {', '.join(CLASSIC_LAWS)}")
        self.name = name
        self.ref = ref
        self.gains = gains or LawGains()
        self.estimator = WindEstimator()
        self.reset()

    def reset(self) -> None:
        """Zero the integrators, the detection latch and the wind estimate."""
        self._int_h = 0.0
        self._int_V = 0.0
        self._t_last: float | None = None
        self._int_alpha = 0.0
        self._calm_since: float | None = None
        self.triggered_at_s: float | None = None
        self.escape_ended_at_s: float | None = None
        self.estimator.reset()

    # ------------------------------------------------------------------ inner loops
    def _pitch(self, theta_cmd: float, m: Measurement) -> float:
        g = self.gains
        return self.ref.delta_e0_rad - g.k_theta * (theta_cmd - m.theta) + g.k_q * m.q

    def _glide_path_theta(self, m: Measurement, dt: float) -> float:
        g, r = self.gains, self.ref
        e_h = max(r.h_path(m.x), g.h_floor_m) - m.h
        vh_path = -m.vx * math.tan(r.glide_slope_rad) if r.h_path(m.x) > g.h_floor_m else 0.0
        self._int_h = float(np.clip(self._int_h + e_h * dt, -200.0, 200.0))
        dev = g.k_h * e_h + g.k_hdot * (vh_path - m.vh) + g.k_hi * self._int_h
        return r.theta0_rad + float(np.clip(dev, -g.theta_dev_max, g.theta_dev_max))

    def _speed(self, e_V: float, dt: float) -> float:
        g = self.gains
        self._int_V = float(np.clip(self._int_V + e_V * dt, -20.0, 20.0))
        return self.ref.throttle0 + g.k_V * e_V + g.k_Vi * self._int_V

    def _shaker(self, theta_cmd: float, m: Measurement) -> float:
        return min(theta_cmd, m.theta - m.alpha + self.gains.alpha_shaker_rad)

    # ------------------------------------------------------------------ the law
    def __call__(self, t: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        g, r = self.gains, self.ref
        dt = 0.0 if self._t_last is None else max(t - self._t_last, 0.0)
        self._t_last = t
        est = self.estimator.update(m)
        if self.name == "no-reaction":
            return r.delta_e0_rad, r.throttle0
        f_factor = est.dWx_dt / G0 - est.Wh / max(m.V, 1.0)
        if self.triggered_at_s is None and f_factor > g.f_trigger:
            self.triggered_at_s = t
        if self.name in ("constant-pitch", "max-alpha") and self.triggered_at_s is not None:
            return self._escape(t, m, f_factor, dt), 1.0
        theta_cmd = self._shaker(self._glide_path_theta(m, dt), m)
        if self.name == "ground-speed":
            e_ground = r.V_ref_mps * math.cos(r.glide_slope_rad) - m.vx
            e_air_floor = (r.V_ref_mps - g.V_min_below_ref_kt * KT) - m.V
            th = self._speed(max(e_ground, e_air_floor), dt)
        else:
            th = self._speed(r.V_ref_mps - m.V, dt)
        return self._pitch(theta_cmd, m), th

    def _escape(self, t: float, m: Measurement, f_factor: float, dt: float) -> float:
        """Elevator of the escape, then of the go-around climb (full thrust in both)."""
        g = self.gains
        if self.escape_ended_at_s is None:
            calm = f_factor < 0.5 * g.f_trigger
            self._calm_since = (self._calm_since or t) if calm else None
            if self._calm_since is not None and t - self._calm_since >= g.exit_s:
                self.escape_ended_at_s = t
        if self.escape_ended_at_s is not None:  # go-around: speed on pitch
            theta_cmd = m.theta + g.k_Vp * (m.V - self.ref.V_ref_mps)
            theta_cmd = float(np.clip(theta_cmd, 0.0, g.theta_escape_rad))
            return self._pitch(self._shaker(theta_cmd, m), m)
        if self.name == "constant-pitch":
            return self._pitch(g.theta_escape_rad, m)
        e_alpha = g.alpha_shaker_rad - m.alpha  # max-alpha: PI on alpha
        de = self._pitch(m.theta + e_alpha + g.k_alpha_i * self._int_alpha, m)
        if abs(de) < g.delta_e_limit_rad or de * e_alpha > 0.0:  # no wind-up at the stop
            self._int_alpha = float(np.clip(self._int_alpha + e_alpha * dt, -0.5, 0.5))
        return de


def make_law(name: str, ref: ApproachReference, gains: LawGains | None = None) -> GuidanceLaw:
    """The classic law ``name`` (CLASSIC_LAWS) for the approach ``ref``."""
    return GuidanceLaw(name, ref, gains)
