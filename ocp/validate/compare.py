"""Deviations between the optimizer's trajectory and a replay, and the model-difference
breakdown that says which difference between the optimizer's model and JSBSim dominates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ocp.model.aircraft import Aircraft
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.objectives import ObjectiveSpec, objectives
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.validate.replay import ReplayOptions, plan_controls, replay

__all__ = [
    "Deviation",
    "deviation",
    "compare_objectives",
    "breakdown",
    "BREAKDOWN_ROWS",
    "ForcedEngine",
    "forced_engine",
    "forcing_controls",
]


@dataclass(frozen=True)
class Deviation:
    """Largest deviations of ``other`` from ``ref`` at the reference's sample times.

    Attributes
    ----------
    max_dh_m, max_dV_mps, max_dtheta_deg, max_dalpha_deg
        Largest absolute altitude (m), airspeed (m/s), pitch and alpha (deg) deviations.
    t_max_dh_s
        Time of the largest altitude deviation, s.
    final_dh_m
        Altitude deviation at the last common time, m.
    """

    max_dh_m: float
    max_dV_mps: float
    max_dtheta_deg: float
    max_dalpha_deg: float
    t_max_dh_s: float
    final_dh_m: float

    def as_dict(self) -> dict[str, float]:
        """JSON-friendly dict."""
        return dataclasses.asdict(self)


def deviation(ref: Trajectory, other: Trajectory) -> Deviation:
    """Compare ``other`` (interpolated linearly in time) with ``ref`` on their common span."""
    t_end = min(float(ref.t[-1]), float(other.t[-1]))
    m = ref.t <= t_end + 1e-9
    t = ref.t[m]
    d = {k: np.interp(t, other.t, other[k]) - ref[k][m] for k in ("h", "V", "theta", "alpha")}
    i = int(np.argmax(np.abs(d["h"])))
    return Deviation(
        max_dh_m=float(np.max(np.abs(d["h"]))),
        max_dV_mps=float(np.max(np.abs(d["V"]))),
        max_dtheta_deg=float(np.degrees(np.max(np.abs(d["theta"])))),
        max_dalpha_deg=float(np.degrees(np.max(np.abs(d["alpha"])))),
        t_max_dh_s=float(t[i]),
        final_dh_m=float(d["h"][-1]),
    )


def compare_objectives(
    plan: Trajectory, flown: Trajectory, spec: ObjectiveSpec
) -> dict[str, float]:
    """J and acc_max of the plan and of the flown trajectory, same spec and reference.

    Both use :func:`ocp.model.objectives.objectives` (trapezoid on each trajectory's own grid)
    with the plan's initial elevator as ``delta_e0`` and the plan's initial point as the
    origin of the reference line, so the two J differ only by the flight.
    """
    de0 = float(plan["delta_e"][0])
    o_plan = objectives(plan, spec, delta_e0=de0)
    o_fly = objectives(flown, spec, delta_e0=de0)
    return {
        "J_opt": o_plan.J,
        "J_jsbsim": o_fly.J,
        "acc_max_opt": o_plan.acc_max,
        "acc_max_jsbsim": o_fly.acc_max,
    }


#: (key, description) of the rows of :func:`breakdown`.
BREAKDOWN_ROWS = (
    ("transcription", "optimizer vs its own model re-simulated (CVODES), same controls"),
    ("aero_database", "optimizer's model vs the exact symbolic 737 model (aero database error)"),
    (
        "spool",
        "symbolic model with the plan's engine model vs the same forced to JSBSim's "
        "N2norm(t) (spool model and engine command)",
    ),
    ("airframe", "symbolic model forced to JSBSim's N2norm(t) vs JSBSim (all other differences)"),
    ("total", "optimizer vs JSBSim, open loop (everything)"),
)


#: Time constant (s) of the lag through which the breakdown forces the model's engine state
#: onto a given N2norm history (with a lead ``tau dN2/dt`` on the command, so the lag's
#: error is of order ``tau^2 d2N2/dt2``: below 2e-4 N2norm on the default plan).
FORCED_ENGINE_TAU_S = 0.01


@dataclass(frozen=True)
class ForcedEngine:
    """A thrust model whose engine state follows its throttle with a short lag.

    Wraps the aircraft's thrust (same ``T(power, mach, h)`` and thrust line) but has no
    ``power_rate``: :class:`~ocp.model.dynamics.LongitudinalDynamics` then uses the first-order
    lag of ``tau_up_s = tau_down_s = tau``, so a throttle history ``N2(t) + tau dN2/dt``
    forces ``power`` onto ``N2(t)``.  (Replacing only ``tau_*`` of a thrust model with its
    own ``power_rate`` would leave its rate-limited spool in place.)
    """

    base: Any
    tau_up_s: float = FORCED_ENGINE_TAU_S
    tau_down_s: float = FORCED_ENGINE_TAU_S

    @property
    def z_offset_m(self) -> float:
        """Thrust line below the CG, m (the wrapped model's)."""
        return float(self.base.z_offset_m)

    def __call__(self, power: Any, mach: Any, h: Any) -> Any:
        """Thrust (N) of the wrapped model."""
        return self.base(power, mach, h)


def forced_engine(ac: Aircraft, tau: float = FORCED_ENGINE_TAU_S) -> Aircraft:
    """``ac`` with :class:`ForcedEngine` thrust (engine state driven by its throttle)."""
    return dataclasses.replace(ac, thrust=ForcedEngine(ac.thrust, tau, tau))


def forcing_controls(
    t: np.ndarray, delta_e: np.ndarray, power: np.ndarray, tau: float = FORCED_ENGINE_TAU_S
) -> ControlHistory:
    """Controls that force a :func:`forced_engine` model's ``power`` onto ``power(t)``."""
    t = np.asarray(t, float)
    p = np.asarray(power, float)
    return ControlHistory(t, np.column_stack([delta_e, p + tau * np.gradient(p, t)]))


def breakdown(
    plan: Trajectory,
    wind: Any,
    plan_aircraft: Aircraft,
    exact_aircraft: Aircraft,
    options: ReplayOptions | None = None,
    jsbsim: Trajectory | None = None,
) -> dict[str, Deviation]:
    """Attribute the open-loop error to the model differences, one at a time.

    Every row flies the plan's elevator (the same wind) in two models that differ in one
    respect and compares them: see :data:`BREAKDOWN_ROWS`.  ``plan_aircraft`` is the
    aircraft the optimizer used (e.g. the Kriging database), ``exact_aircraft`` the
    symbolic JSBSim model.  The first two rows use the plan's throttle through the plan's
    spool model; the spool row compares that with the symbolic model whose engine state is
    *forced* onto JSBSim's recorded N2norm(t) (:func:`forced_engine`), so it measures the
    engine difference of the replay actually flown (its ``engine_command``); the airframe
    row compares the forced model with JSBSim, same N2norm, so the engine is out of it.
    ``jsbsim`` (default: a replay with ``options``) should be recorded every 0.1 s or
    finer.
    """
    opts = options or ReplayOptions()
    ws = opts.wind_scale
    u = plan_controls(plan)
    t = np.asarray(plan.t, float) - float(plan.t[0])
    tg = np.linspace(0.0, t[-1], int(round(t[-1] / 0.1)) + 1)
    x0 = plan.states[0]
    if jsbsim is None:
        jsbsim = replay(plan, wind, opts).trajectory
    sim_p = Simulator(LongitudinalDynamics(plan_aircraft, wind=wind))
    sim_e = Simulator(LongitudinalDynamics(exact_aircraft, wind=wind))
    sim_f = Simulator(LongitudinalDynamics(forced_engine(exact_aircraft), wind=wind))
    P = sim_p.run(x0, tg, u, wind_scale=ws)
    E = sim_e.run(x0, tg, u, wind_scale=ws)
    uJ = forcing_controls(jsbsim.t, u(jsbsim.t)[:, 0], jsbsim["power"])
    F = sim_f.run(x0, tg, uJ, wind_scale=ws)
    return {
        "transcription": deviation(plan, P),
        "aero_database": deviation(P, E),
        "spool": deviation(E, F),
        "airframe": deviation(F, jsbsim),
        "total": deviation(plan, jsbsim),
    }
