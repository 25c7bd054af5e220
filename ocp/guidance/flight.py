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

from ocp.guidance.laws import ApproachReference, LawGains, make_law
from ocp.guidance.outcome import FlightOutcome, assess_flight, stall_alpha_rad, threshold_x_m
from ocp.guidance.sensing import SensedLaw, SensorDraw
from ocp.jsbsim.contacts import ContactPoints, read_contact_points
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.objectives import Objectives, ObjectiveSpec, objectives
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.model.trim import approach_trim
from ocp.validate.closed_loop import TrackingController
from ocp.validate.replay import ControlLaw, Measurement, ReplayOptions, replay

__all__ = [
    "ApproachStart",
    "Flight",
    "PlanThenGlidePath",
    "approach_start",
    "flight_duration_s",
    "fly_law",
    "flight_objectives",
    "fly_plan",
    "horizon_objectives",
    "sensed_replay",
]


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
    contacts
        The flown JSBSim aircraft's wheels relative to its CG (ground contact).
    """

    reference: ApproachReference
    plan: Trajectory
    x_threshold_m: float
    alpha_stall_rad: float
    contacts: ContactPoints

    def assess(self, traj: Trajectory) -> FlightOutcome:
        """How a flight from this start ended (:func:`assess_flight` with its threshold,
        approach speed, stall angle and wheels)."""
        return assess_flight(
            traj,
            self.x_threshold_m,
            self.reference.V_ref_mps,
            self.alpha_stall_rad,
            contacts=self.contacts,
        )


def approach_start(
    approach: Any, dyn: LongitudinalDynamics, jsbsim_aircraft: str = "737"
) -> ApproachStart:
    """Trim ``dyn`` on the ``approach`` (``airspeed``, ``glide_slope``, ``h0``, ``x0``:
    :func:`ocp.model.trim.approach_trim`);
    the ground contact points are those of the JSBSim aircraft the flights fly."""
    tr = approach_trim(approach, dyn)
    t = np.linspace(0.0, 10.0, 101)
    x0 = np.array(tr.state, float)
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
    contacts = read_contact_points(jsbsim_aircraft)
    return ApproachStart(ref, plan, x_thr, stall_alpha_rad(dyn.aircraft.aero), contacts)


@dataclass(frozen=True)
class Flight:
    """One guided flight: the JSBSim trajectory, its outcome and the law after the flight
    (a classic law's ``triggered_at_s`` and wind estimate, the NMPC's solve statistics)."""

    trajectory: Trajectory
    outcome: FlightOutcome
    law: object


def horizon_objectives(
    traj: Trajectory, spec: ObjectiveSpec, horizon_s: float, delta_e0: float
) -> Objectives:
    """J and acc_max of a flight over its first ``horizon_s`` seconds (the optimizer's
    horizon and ruler: ``ocp.model.objectives.objectives`` with the trim elevator
    ``delta_e0`` as the reference, or the flight's own initial elevator with
    ``[objective] elevator_reference = "held"``)."""
    keep = np.asarray(traj.t) <= traj.t[0] + horizon_s + 1e-9
    sub = Trajectory(
        traj.t[keep], traj.states[keep], traj.controls[keep], traj.outputs[keep], traj.label
    )
    return objectives(sub, spec, delta_e0=delta_e0)


def flight_objectives(
    traj: Trajectory, start: ApproachStart, outcome: FlightOutcome, spec: ObjectiveSpec
) -> Objectives:
    """J and acc_max of a guided flight over the whole approach: from its start to the
    threshold (the first sample at or past ``x_thr``), or to the crash, or to the end of
    a flight that never arrived; J's elevator reference as :func:`horizon_objectives`.  The
    optimizer's horizon is not the flight's: a flight of 90 s is scored over 90 s."""
    t = np.asarray(traj.t, float)
    if outcome.crashed:
        t_end = outcome.crash_t_s
    else:
        past = np.flatnonzero(np.asarray(traj["x"], float) >= start.x_threshold_m)
        t_end = float(t[past[0]]) if past.size else float(t[-1])
    return horizon_objectives(traj, spec, t_end - float(t[0]), start.reference.delta_e0_rad)


class PlanThenGlidePath:
    """``open-loop-optimal``: the tracking loop around a plan (the nominal optimum), then,
    past the plan's horizon, altitude guidance down the glide path to the threshold.

    The plan assumes the nominal microburst; flown through another wind the tracking loop
    holds the plan's altitude and speed (``docs/results/validation.md``).  ``protected`` (the
    default) gives the tracking loop the classic laws' stick shaker
    (``LawGains.alpha_shaker_rad``), so that a plan flown through a stronger wind trades
    height for angle of attack as they do; ``protected=False`` is the unprotected loop."""

    def __init__(
        self,
        plan: Trajectory,
        ref: ApproachReference,
        gains: LawGains | None = None,
        protected: bool = True,
    ):
        shaker = (gains or LawGains()).alpha_shaker_rad if protected else None
        self.tracking = TrackingController(plan, alpha_limit_rad=shaker)
        self.after = make_law("altitude-guidance", ref, gains)
        self.t_end = float(plan.t[-1] - plan.t[0])
        self.triggered_at_s = None

    def __call__(self, t: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        if t <= self.t_end:
            self.after.estimator.update(m)  # keep the estimate warm for the hand-over
            return self.tracking(t, m, u_ff)
        return self.after(t, m, u_ff)  # (it updates the estimate itself)


def flight_duration_s(start: ApproachStart, margin_s: float = 15.0) -> float:
    """Seconds from the start to ``margin_s`` past the threshold at the approach ground
    speed."""
    ref = start.reference
    return (start.x_threshold_m - ref.x0) / (ref.V_ref_mps * math.cos(ref.glide_slope_rad)) + (
        margin_s
    )


def sensed_replay(
    plan: Trajectory,
    start: ApproachStart,
    wind: Any,
    law: ControlLaw,
    wind_scale: float,
    margin_s: float,
    sensors: SensorDraw | None,
) -> Flight:
    """Fly ``law`` from ``plan``'s first state through ``wind`` in JSBSim until
    ``margin_s`` past the threshold, the law seeing JSBSim's state through ``sensors``
    (None: perfect sensors in smooth air) and JSBSim flying that draw's turbulence; the
    outcome is judged on the true state."""
    s = sensors or SensorDraw()
    opts = ReplayOptions(
        wind_scale=wind_scale, turbulence_w20_mps=s.turbulence_w20_mps, random_seed=s.jsbsim_seed
    )
    flown = law if s.ideal else SensedLaw(law, s)
    traj = replay(
        plan, wind, options=opts, law=flown, duration=flight_duration_s(start, margin_s)
    ).trajectory
    return Flight(traj, start.assess(traj), law)


def fly_plan(
    plan: Trajectory,
    start: ApproachStart,
    wind: Any,
    wind_scale: float = 1.0,
    margin_s: float = 15.0,
    protected: bool = True,
    sensors: SensorDraw | None = None,
) -> Flight:
    """Fly ``open-loop-optimal``: ``plan`` tracked (its elevator and N2 history as the
    feed-forward), then the glide path, through ``wind`` in JSBSim; ``protected``: the
    tracking loop has the classic laws' stick shaker (:class:`PlanThenGlidePath`);
    ``sensors``: see :func:`sensed_replay`."""
    law = PlanThenGlidePath(plan, start.reference, protected=protected)
    return sensed_replay(plan, start, wind, law, wind_scale, margin_s, sensors)


def fly_law(
    name: str,
    start: ApproachStart,
    wind: Any,
    wind_scale: float = 1.0,
    gains: LawGains | None = None,
    margin_s: float = 15.0,
    sensors: SensorDraw | None = None,
) -> Flight:
    """Fly the classic law ``name`` (``CLASSIC_LAWS``) through ``wind`` in JSBSim;
    ``sensors``: see :func:`sensed_replay`."""
    law = make_law(name, start.reference, gains)
    return sensed_replay(start.plan, start, wind, law, wind_scale, margin_s, sensors)
