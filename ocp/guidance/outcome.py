"""How a flown approach ended: crash, stabilized arrival, altitude margin.

The criteria of the guidance Monte Carlo, on a flown trajectory (``x`` along
track, ``h`` CG height above the runway, ``V`` true airspeed, ``alpha``, ground velocity
``vx``/``vh``; SI units, radians):

* **Threshold.** Where the nominal glide path (through ``(x0, h0)`` at ``glide_slope``)
  crosses the threshold crossing height (15 m, 50 ft)::

      x_thr = x0 + (h0 - 15 m) / tan(glide_slope)

* **Crash**, whichever comes first: ground contact short of ``x_thr``; or ``alpha``
  above the stall angle continuously for more than ``stall_time_s`` (1 s).  Ground
  contact is any of the aircraft's contact points (its wheels,
  :class:`~ocp.jsbsim.contacts.ContactPoints`, placed by ``h`` and the pitch ``theta``)
  at or below the runway; without contact points, the CG at or below it.  The 737's
  wheels are 1.2 m below its CG: a CG height of 1 m short of the threshold is a crash.
* **Stabilized arrival** at ``x_thr`` (interpolated), after FAA AC 120-71B's stabilized
  approach (on the path, on speed, sink rate at most 1000 ft/min), as
  :class:`StabilizedCriteria`: height within ``15 m +- height_tol_m`` (7.5 m), airspeed
  within ``[V_ref - 5 kt, V_ref + 15 kt]`` of the approach speed, sink rate at most
  5.08 m/s, and no crash before.  A flight that ends before the threshold has not
  arrived.
* **Altitude margin**: the lowest contact point's height before the threshold (or the
  crash, or the end of the flight), m; the CG's lowest height is kept beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ocp.config import UNIT_TO_SI
from ocp.jsbsim.contacts import ContactPoints
from ocp.model.trajectory import Trajectory

__all__ = [
    "THRESHOLD_CROSSING_HEIGHT_M",
    "FlightOutcome",
    "StabilizedCriteria",
    "assess_flight",
    "stall_alpha_rad",
    "threshold_x_m",
]

#: Metres per second per knot (the config units' factor).
KT = UNIT_TO_SI["kt"][1]

#: Threshold crossing height of the nominal glide path, m (50 ft).
THRESHOLD_CROSSING_HEIGHT_M = 15.0


def threshold_x_m(
    x0: float, h0: float, glide_slope_rad: float, tch_m: float = THRESHOLD_CROSSING_HEIGHT_M
) -> float:
    """Along-track position (m) where the glide path from ``(x0, h0)`` reaches ``tch_m``."""
    if not (0.0 < glide_slope_rad < 0.5 * math.pi):
        raise ValueError(f"glide_slope = {glide_slope_rad!r} rad: must be in (0, pi/2)")
    if not h0 > tch_m:
        raise ValueError(f"h0 = {h0!r} m: must be above the threshold height {tch_m} m")
    return x0 + (h0 - tch_m) / math.tan(glide_slope_rad)


def stall_alpha_rad(aero: object, mach: float = 0.2, alpha_hi_rad: float = 0.35) -> float:
    """Angle of attack of maximum lift (rad) of an aircraft's aerodynamics
    ``aero(alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl) -> (CL, CD, Cm)`` at
    ``delta_e = 0``, no rates, out of ground effect, on a 0.01 deg grid in [0, alpha_hi]."""
    alpha = np.radians(np.arange(0.0, math.degrees(alpha_hi_rad), 0.01))
    zero = np.zeros_like(alpha)
    CL = np.asarray(aero(alpha, np.full_like(alpha, mach), zero, zero, zero, None)[0], float)
    CL = CL.reshape(alpha.shape)
    i = int(np.argmax(CL))
    if i == alpha.size - 1:
        raise ValueError(f"lift still rises at alpha = {math.degrees(alpha_hi_rad):.1f} deg")
    return float(alpha[i])


@dataclass(frozen=True)
class StabilizedCriteria:
    """Stabilized arrival at the threshold (see the module docstring).

    Attributes
    ----------
    height_tol_m
        Allowed height error at the threshold around 15 m, m.
    speed_below_kt, speed_above_kt
        Allowed airspeed below / above the approach speed, kt.
    sink_rate_max_mps
        Largest sink rate, m/s (1000 ft/min = 5.08 m/s).
    """

    height_tol_m: float = 7.5
    speed_below_kt: float = 5.0
    speed_above_kt: float = 15.0
    sink_rate_max_mps: float = 5.08


@dataclass(frozen=True)
class FlightOutcome:
    """The end of one flight.

    Attributes
    ----------
    crashed
        Ground contact short of the threshold, or a stall held too long.
    crash_reason
        One line saying which and where (empty when not crashed).
    crash_t_s
        Time of the crash, s (nan when not crashed).
    reached_threshold
        The flight passed ``x_thr`` before it ended (and before any crash).
    stabilized
        Reached the threshold within :class:`StabilizedCriteria`.
    threshold
        ``{"h_m", "V_mps", "sink_mps"}`` at ``x_thr`` (nan when not reached).
    h_margin_m
        Lowest height before the threshold (or the crash, or the end), m: the lowest
        contact point's (``h_contact_min_m``) when the contact points are known, else
        the CG's.
    h_contact_min_m
        Lowest height of any contact point over the same span, m (nan without contact
        points).
    h_cg_min_m
        Lowest CG height over the same span, m.
    """

    crashed: bool
    crash_reason: str
    crash_t_s: float
    reached_threshold: bool
    stabilized: bool
    threshold: dict[str, float]
    h_margin_m: float
    h_contact_min_m: float = math.nan
    h_cg_min_m: float = math.nan


def _stall_time(t: np.ndarray, alpha: np.ndarray, alpha_stall: float, hold_s: float) -> float:
    """First time (s) at which alpha has stayed above ``alpha_stall`` for more than
    ``hold_s``; nan if never."""
    above = alpha > alpha_stall
    start = None
    for i in range(t.size):
        if above[i]:
            start = t[i] if start is None else start
            if t[i] - start > hold_s:
                return float(t[i])
        else:
            start = None
    return math.nan


def assess_flight(
    traj: Trajectory,
    x_threshold_m: float,
    V_ref_mps: float,
    alpha_stall_rad: float,
    stall_time_s: float = 1.0,
    h_contact_m: float = 0.0,
    criteria: StabilizedCriteria | None = None,
    contacts: ContactPoints | None = None,
) -> FlightOutcome:
    """Crash, stabilized arrival and altitude margin of a flown trajectory.

    ``traj`` needs the series ``x``, ``h``, ``V``, ``alpha`` and ``vh``, and ``theta``
    when ``contacts`` are given (a JSBSim replay's trajectory has them); samples in
    increasing time.  Ground contact is the lowest of ``contacts`` (or, without them, the
    CG) at or below ``h_contact_m`` (m, the runway: 0).
    """
    if not (math.isfinite(stall_time_s) and stall_time_s >= 0.0):
        raise ValueError(f"stall_time_s = {stall_time_s!r}: must be >= 0 s")
    c = criteria or StabilizedCriteria()
    t = np.asarray(traj.t, float)
    x, h = np.asarray(traj["x"], float), np.asarray(traj["h"], float)
    V, alpha, vh = (np.asarray(traj[k], float) for k in ("V", "alpha", "vh"))
    low = h if contacts is None else contacts.lowest_m(h, np.asarray(traj["theta"], float))
    events: list[tuple[float, str]] = []
    contact = np.flatnonzero(low <= h_contact_m)
    if contact.size and x[contact[0]] < x_threshold_m:
        i = int(contact[0])
        what = "" if contacts is None else " (wheels)"
        events.append(
            (
                float(t[i]),
                f"ground contact{what} short of the threshold at x = {x[i]:.0f} m "
                f"({x_threshold_m - x[i]:.0f} m short), t = {t[i]:.1f} s, "
                f"CG {h[i]:.2f} m above the runway",
            )
        )
    t_stall = _stall_time(t, alpha, alpha_stall_rad, stall_time_s)
    if math.isfinite(t_stall):
        events.append(
            (
                t_stall,
                f"alpha above the stall angle {math.degrees(alpha_stall_rad):.1f} deg "
                f"for more than {stall_time_s:g} s at t = {t_stall:.1f} s",
            )
        )
    crash_t, reason = min(events) if events else (math.nan, "")
    crashed = bool(events)
    past = np.flatnonzero(x >= x_threshold_m)
    k = int(past[0]) if past.size else -1
    reached = k > 0 and (not crashed or t[k] < crash_t)
    end = k if reached else (int(np.searchsorted(t, crash_t)) if crashed else t.size - 1)
    span = slice(0, max(end, 0) + 1)
    h_cg_min = float(np.min(h[span]))
    h_contact_min = math.nan if contacts is None else float(np.min(low[span]))
    h_margin = h_cg_min if contacts is None else h_contact_min
    nan = float("nan")
    at = {"h_m": nan, "V_mps": nan, "sink_mps": nan}
    stabilized = False
    if reached:
        s = (x_threshold_m - x[k - 1]) / (x[k] - x[k - 1])
        at = {
            key: float(arr[k - 1] + s * (arr[k] - arr[k - 1]))
            for key, arr in (("h_m", h), ("V_mps", V), ("sink_mps", -vh))
        }
        stabilized = (
            abs(at["h_m"] - THRESHOLD_CROSSING_HEIGHT_M) <= c.height_tol_m
            and V_ref_mps - c.speed_below_kt * KT
            <= at["V_mps"]
            <= V_ref_mps + c.speed_above_kt * KT
            and at["sink_mps"] <= c.sink_rate_max_mps
        )
    return FlightOutcome(
        crashed, reason, crash_t, reached, stabilized, at, h_margin, h_contact_min, h_cg_min
    )
