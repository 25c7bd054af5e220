"""Fly one guidance law in JSBSim from the trimmed approach and say how it ended.

The start is the scenario's trimmed approach (the 3-DoF model's trim, which JSBSim's 737
holds to within a few metres in still air); the flight lasts until past the threshold
(``x_thr`` at the approach ground speed, plus ``margin_s``); the wind is any field with
``wind(x, h)`` (the scenario's, or a Monte Carlo draw), of which the law knows nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ocp.guidance.laws import ApproachReference, GuidanceLaw, LawGains, make_law
from ocp.guidance.outcome import FlightOutcome, assess_flight, stall_alpha_rad, threshold_x_m
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.model.trim import trim_glide
from ocp.validate.replay import ReplayOptions, replay

__all__ = ["ApproachStart", "Flight", "approach_start", "fly_law"]


@dataclass(frozen=True)
class ApproachStart:
    """The trimmed start of every guided flight.

    Attributes
    ----------
    reference
        Glide path, speed and trim (:class:`ApproachReference`).
    plan
        A 10 s still-air trajectory of the trim (JSBSim's initial state is its first row).
    x_threshold_m
        Where the glide path crosses 15 m.
    alpha_stall_rad
        Angle of attack of maximum lift of the aircraft model.
    """

    reference: ApproachReference
    plan: Trajectory
    x_threshold_m: float
    alpha_stall_rad: float


def approach_start(approach: Any, dyn: LongitudinalDynamics) -> ApproachStart:
    """Trim ``dyn`` on the ``approach`` (``airspeed``, ``glide_slope``, ``h0``, ``x0``)."""
    tr = trim_glide(dyn, approach.airspeed, -approach.glide_slope, approach.h0)
    t = np.linspace(0.0, 10.0, 101)
    x0 = np.array(tr.state, float)
    x0[0] = approach.x0
    plan = Simulator(dyn).run(x0, t, ControlHistory.constant(tr.control), wind_scale=0.0)
    ref = ApproachReference(
        approach.x0,
        approach.h0,
        approach.glide_slope,
        approach.airspeed,
        float(tr.state[4]),
        float(tr.control[0]),
        float(tr.control[1]),
    )
    x_thr = threshold_x_m(approach.x0, approach.h0, approach.glide_slope)
    return ApproachStart(ref, plan, x_thr, stall_alpha_rad(dyn.aircraft.aero))


@dataclass(frozen=True)
class Flight:
    """One guided flight: the JSBSim trajectory, its outcome and the law after the flight
    (``law.triggered_at_s`` and its wind estimate)."""

    trajectory: Trajectory
    outcome: FlightOutcome
    law: GuidanceLaw


def fly_law(
    name: str,
    start: ApproachStart,
    wind: Any,
    wind_scale: float = 1.0,
    gains: LawGains | None = None,
    margin_s: float = 15.0,
) -> Flight:
    """Fly the classic law ``name`` (``CLASSIC_LAWS``) through ``wind`` in JSBSim."""
    law = make_law(name, start.reference, gains)
    ref = start.reference
    to_threshold = (start.x_threshold_m - ref.x0) / (ref.V_ref_mps * math.cos(ref.glide_slope_rad))
    opts = ReplayOptions(wind_scale=wind_scale)
    traj = replay(start.plan, wind, options=opts, law=law, duration=to_threshold + margin_s)
    traj = traj.trajectory
    outcome = assess_flight(traj, start.x_threshold_m, ref.V_ref_mps, start.alpha_stall_rad)
    return Flight(traj, outcome, law)
