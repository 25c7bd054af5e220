"""A simple tracking controller flown in JSBSim around the optimal trajectory.

The optimal elevator and throttle are the feed-forward; small corrections close the loop
on the deviations from the plan (all references interpolated linearly in time)::

    theta_cmd = theta_ref + k_h (h_ref - h) + k_hdot (vh_ref - vh) + k_hi int(h_ref - h) dt
    delta_e   = delta_e_ff - k_theta (theta_cmd - theta) + k_q (q - q_ref)
    throttle  = throttle_ff + k_V (V_ref - V) + k_Vi int(V_ref - V) dt

(``delta_e`` > 0 is trailing edge down, nose down, hence the signs.)  With an
``alpha_limit_rad`` (a stick shaker, as the classic guidance laws have) the pitch command
is also held to ``theta - alpha + alpha_limit``: the loop gives up the plan's height
before it pulls the wing past that angle of attack.  The controller samples
at JSBSim's rate and sees the state of the previous step (one-step delay, as a digital
controller).  Integrators are clamped (anti-windup) and reset by :meth:`reset`.

The throttle feed-forward ``throttle_ff`` is what :func:`~ocp.validate.replay.replay` passes:
by default (``engine_command = "n2"``) the plan's N2norm history, which JSBSim's
rate-limited turbine reproduces (an inversion of the engine model); the speed loop then
only corrects the aerodynamic model error.  With the plan's throttle as feed-forward the
smoothed spool model's lag (in the idle-to-full spool-up of the default plan) must be
fought by the loop, which the rate limit makes slow: a larger speed error than with the
N2 feed-forward (the closed-loop rows of ``docs/results/validation.md``).  Gains: see
:class:`TrackingGains`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ocp.model.trajectory import Trajectory
from ocp.validate.replay import Measurement

__all__ = ["TrackingGains", "TrackingController"]


@dataclass(frozen=True)
class TrackingGains:
    """Gains of :class:`TrackingController` (SI units, radians).

    Attributes
    ----------
    k_theta
        Elevator per pitch-attitude error, rad/rad.
    k_q
        Elevator per pitch-rate error, rad/(rad/s).
    k_h, k_hdot, k_hi
        Pitch command per altitude error (rad/m), per vertical-speed error
        (rad/(m/s)), per integrated altitude error (rad/(m s)).
    k_V, k_Vi
        Throttle per airspeed error (1/(m/s)) and per integrated airspeed error (1/m).
    theta_cmd_max
        Largest pitch correction, rad.

    The defaults and other speed and altitude gains flown around the default microburst
    plan: ``docs/results/validation.md``, "Closed-loop controller".
    """

    k_theta: float = 3.0
    k_q: float = 1.5
    k_h: float = 0.02
    k_hdot: float = 0.04
    k_hi: float = 0.002
    k_V: float = 0.3
    k_Vi: float = 0.06
    theta_cmd_max: float = 0.1

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 <= v <= 100.0):
                raise ValueError(f"TrackingGains.{name} = {v}: allowed [0, 100]")


class TrackingController:
    """Feed-forward plus PID-like tracking of the plan's altitude, attitude and airspeed.

    Parameters
    ----------
    plan
        The reference trajectory (the optimizer's solution).
    gains
        :class:`TrackingGains`.
    alpha_limit_rad
        Stick-shaker angle of attack, rad: the pitch command never asks for more (None:
        no protection, the plan tracked whatever alpha it takes).

    Call it as ``law(t, measurement, u_ff) -> (delta_e, throttle)``
    (see :func:`ocp.validate.replay.replay`).
    """

    def __init__(
        self,
        plan: Trajectory,
        gains: TrackingGains | None = None,
        alpha_limit_rad: float | None = None,
    ) -> None:
        if alpha_limit_rad is not None and not (0.0 < alpha_limit_rad < 0.5):
            raise ValueError(f"alpha_limit_rad = {alpha_limit_rad!r}: allowed (0, 0.5) rad")
        self.gains = gains or TrackingGains()
        self.alpha_limit_rad = alpha_limit_rad
        t = np.asarray(plan.t, float) - float(plan.t[0])
        keep = np.concatenate([[True], np.diff(t) > 1e-12])
        self._t = t[keep]
        self._ref = {k: np.asarray(plan[k], float)[keep] for k in ("h", "vh", "theta", "q", "V")}
        self.reset()

    def reset(self) -> None:
        """Zero the integrators and the time of the last call."""
        self._int_h = 0.0
        self._int_V = 0.0
        self._t_last: float | None = None

    def reference(self, t: float) -> dict[str, float]:
        """Reference values at time ``t`` (s)."""
        return {k: float(np.interp(t, self._t, v)) for k, v in self._ref.items()}

    def __call__(self, t: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        g = self.gains
        r = self.reference(m.t)
        dt = 0.0 if self._t_last is None else max(t - self._t_last, 0.0)
        self._t_last = t
        e_h = r["h"] - m.h
        e_V = r["V"] - m.V
        self._int_h = float(np.clip(self._int_h + e_h * dt, -200.0, 200.0))
        self._int_V = float(np.clip(self._int_V + e_V * dt, -20.0, 20.0))
        dtheta = g.k_h * e_h + g.k_hdot * (r["vh"] - m.vh) + g.k_hi * self._int_h
        dtheta = float(np.clip(dtheta, -g.theta_cmd_max, g.theta_cmd_max))
        theta_cmd = r["theta"] + dtheta
        if self.alpha_limit_rad is not None:
            theta_cmd = min(theta_cmd, m.theta - m.alpha + self.alpha_limit_rad)
        de = float(u_ff[0]) - g.k_theta * (theta_cmd - m.theta) + g.k_q * (m.q - r["q"])
        th = float(u_ff[1]) + g.k_V * e_V + g.k_Vi * self._int_V
        return de, th
