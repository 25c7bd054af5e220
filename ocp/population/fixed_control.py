"""The paper's evaluation: a time-series simulation under a fixed control.

Othman and Kanazaki choose the initial condition ``(alpha(0), Ma(0), theta(0),
delta_e(0))`` and let the aircraft fly with the elevator held at ``delta_e(0)`` (and,
here, the throttle held at the trim throttle of the reference approach).  This module
turns those design variables into a trajectory and its objectives; the baseline GA of the
multiobjective layer and the ``simulate`` command both use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ocp.model.dynamics import LongitudinalDynamics, state_from_paper_variables
from ocp.model.objectives import Objectives, ObjectiveSpec, objectives
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory

__all__ = ["PaperDesign", "FixedControlResult", "fixed_control_run"]


@dataclass(frozen=True)
class PaperDesign:
    """The paper's design variables (SI, radians).

    Attributes
    ----------
    alpha0
        Initial angle of attack, rad.
    mach0
        Initial Mach number, -.
    theta0
        Initial pitch attitude, rad.
    delta_e0
        Elevator position held over the flight, rad.
    """

    alpha0: float
    mach0: float
    theta0: float
    delta_e0: float

    def as_array(self) -> np.ndarray:
        """``[alpha0, mach0, theta0, delta_e0]``."""
        return np.array([self.alpha0, self.mach0, self.theta0, self.delta_e0], dtype=float)


@dataclass(frozen=True)
class FixedControlResult:
    """Trajectory and objectives of one fixed-control flight.

    Attributes
    ----------
    design
        The design flown.
    trajectory
        The flight, ending at ground contact if there was one.
    objectives
        J and acc_max of the flown part (a crashed flight is short: its J is no measure of
        a good approach, so the optimizers treat it as infeasible, ``docs/guides/moo.md``).
    crashed
        Whether the aircraft reached the ground (``h = 0``) before the end of the horizon.
    contact_time_s, contact_x_m
        Time (s) and along-track position (m) of the ground contact; ``nan`` if none.
    """

    design: PaperDesign
    trajectory: Trajectory
    objectives: Objectives
    crashed: bool = False
    contact_time_s: float = float("nan")
    contact_x_m: float = float("nan")

    def describe_crash(self) -> str:
        """One line for a crashed flight (``""`` otherwise)."""
        if not self.crashed:
            return ""
        return (
            f"crashed: ground contact at t = {self.contact_time_s:.2f} s, "
            f"x = {self.contact_x_m:.0f} m"
        )


def fixed_control_run(
    dyn: LongitudinalDynamics,
    sim: Simulator,
    design: PaperDesign,
    throttle: float,
    h0: float,
    t: np.ndarray,
    spec: ObjectiveSpec,
    x0: float = 0.0,
    wind_scale: float = 1.0,
    label: str = "fixed control",
    delta_e_trim: float | None = None,
) -> FixedControlResult:
    """Simulate the paper's fixed-control approach from ``design``.

    Parameters
    ----------
    dyn, sim
        Equations of motion and a simulator built on them.
    design
        Initial condition and held elevator.
    throttle
        Throttle held over the flight (engine starts spooled at this level), -.
    h0, x0
        Initial altitude and along-track position, m.
    t
        Output time grid, s.
    spec
        Objective definition.
    wind_scale
        Wind multiplier (0 = still air).
    delta_e_trim
        J's elevator reference with ``[objective] elevator_reference = "trim"``, rad: the
        trimmed approach's elevator; ``None``: the held elevator (the callers that fly the
        trim itself).  With ``"held"`` the reference is the held elevator, so J has no
        elevator term.

    The flight ends at ground contact (``Simulator.run(stop_at_ground=True)``), recorded in
    the result as a crash with its time and distance.
    """
    state0 = state_from_paper_variables(
        design.alpha0,
        design.mach0,
        design.theta0,
        h0,
        x0=x0,
        power0=throttle,
        wind=dyn.wind,
        wind_scale=wind_scale,
    )
    controls = ControlHistory.constant((design.delta_e0, throttle))
    traj = sim.run(state0, t, controls, wind_scale=wind_scale, label=label, stop_at_ground=True)
    ref = design.delta_e0 if delta_e_trim is None else delta_e_trim
    obj = objectives(traj, spec, delta_e0=ref)
    if traj["h"][-1] > 0.0:
        return FixedControlResult(design, traj, obj)
    return FixedControlResult(design, traj, obj, True, float(traj.t[-1]), float(traj["x"][-1]))
