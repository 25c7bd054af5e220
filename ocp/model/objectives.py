"""The paper's two objectives, J and acc_max, shared by the simulation and the OCP.

J (trajectory cost), after Othman and Kanazaki::

    J = phi[x(tf)] + integral_0^tf L dt
    L = 2 [ (h - h0) cos a0 + (x - x0) sin a0 ]^2 + 0.04 (delta_e - delta_e_ref)^2
    phi = w_phi (gamma_g(tf) - gamma_ref)^2

Distances in metres and the elevator in **degrees** (the paper's nomenclature), so the
elevator term is in deg^2 and ``L`` in m^2 (+ deg^2).  ``a0`` is the reference path
angle, *descending positive*: the first term is twice the squared perpendicular distance
from the straight reference line that descends at ``a0`` through the initial point
``(x0, h0)``.  The paper writes ``alpha(0)`` for this angle (its printed equation has
garbled brackets; this reading is ours, see "Objectives" in ``docs/reference/equations.md``), which
is the default here (``reference_angle=None``); the default scenario passes the 3-degree
glide slope.  ``phi`` penalizes the final ground flight-path angle ``gamma_g = atan2(dh/dt, dx/dt)``
(deg) against ``gamma_ref = -a0``; the weight ``w_phi`` (1/deg^2 in units of J) is ours,
as the paper gives no value.

The elevator reference ``delta_e_ref`` (``[objective] elevator_reference``):

* ``"trim"`` (default, the common ruler of every method): the elevator of the trimmed
  approach, the one the OCP of the default trimmed entry references (with the paper's
  entry, whose initial state is the design, the OCP references the design's
  ``delta_e(0)``, as it always did);
* ``"held"`` (the paper's J): the initial elevator ``delta_e(0)`` of the flight itself, so
  a fixed control (the paper's method: the elevator held at ``delta_e(0)``) has a zero
  elevator term.

acc_max is the largest magnitude of the Earth-frame acceleration of the aircraft::

    acc_max = max_t sqrt(acc_x^2 + acc_z^2),   acc_x = d(vx)/dt, acc_z = d(vh)/dt   (m/s^2)

which is zero in a steady glide and measures what passengers feel beyond 1 g.

Every function here works on NumPy arrays and on CasADi symbols, so the OCP uses exactly
these definitions; only the quadrature differs (trapezoid on the simulation's dense
output grid; the transcription's own quadrature inside the OCP).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ocp.config import tunable
from ocp.model import symbolic as sym
from ocp.model.trajectory import Trajectory

__all__ = [
    "ObjectiveSpec",
    "ELEVATOR_REFERENCES",
    "elevator_term",
    "running_cost",
    "terminal_cost",
    "glide_deviation",
    "objectives",
    "Objectives",
]

_DEG = 180.0 / np.pi
#: The choices of ``[objective] elevator_reference``.
ELEVATOR_REFERENCES = ("trim", "held")


@dataclass(frozen=True)
class ObjectiveSpec:
    """Parameters of J.

    Attributes
    ----------
    reference_angle
        Reference path angle a0, rad, descending positive; ``None`` uses the initial
        angle of attack ``alpha(0)`` as the paper writes.
    w_distance
        Weight of the squared distance term, 1/m^2 (paper: 2).
    w_elevator
        Weight of the elevator term, 1/deg^2 (paper: 0.04).
    w_terminal
        Weight of the final path-angle penalty ``phi``, 1/deg^2 (ours: 100).
    elevator_reference
        J's elevator reference: ``"trim"`` (the trimmed approach's elevator, the common
        ruler) or ``"held"`` (the flight's own ``delta_e(0)``, the paper's J).
    """

    # The [objective] table writes the angle as a string, which the scenario resolves
    # (it needs the glide slope): its default there is "glide_slope", here alpha(0).
    reference_angle: float | None = tunable(
        "glide_slope",
        doc="'alpha0' (the paper), 'glide_slope', or a number of degrees as '3.5 deg'",
        field_default=None,
    )
    w_distance: float = tunable(2.0, "-", 0.0, 1e6, doc="weight of the squared distance, 1/m^2")
    w_elevator: float = tunable(0.04, "-", 0.0, 1e6, doc="weight of the elevator term, 1/deg^2")
    w_terminal: float = tunable(
        100.0, "-", 0.0, 1e9, doc="weight of the final path-angle penalty, 1/deg^2"
    )
    elevator_reference: Literal["trim", "held"] = tunable(
        "trim",
        choices=ELEVATOR_REFERENCES,
        doc="J's elevator reference: 'trim' (the trimmed approach's elevator, the common "
        "ruler) or 'held' (the flight's own delta_e(0), the paper's J)",
    )

    @property
    def held(self) -> bool:
        """J's elevator reference is the flight's own initial elevator (the paper's J)."""
        return self.elevator_reference == "held"

    def elevator_ref(self, trim: Any, initial: Any) -> Any:
        """J's elevator reference (rad): ``initial`` (the flight's ``delta_e(0)``) when
        ``"held"``, else ``trim`` (the caller's common reference)."""
        return initial if self.held else trim

    def angle(self, alpha0: float) -> float:
        """The reference angle a0 (rad) for an approach starting at ``alpha0``."""
        return float(alpha0) if self.reference_angle is None else float(self.reference_angle)


def glide_deviation(x: Any, h: Any, x0: float, h0: float, a0: float) -> Any:
    """Signed perpendicular distance (m) above the line descending at ``a0`` through (x0, h0)."""
    return (h - h0) * np.cos(a0) + (x - x0) * np.sin(a0)


def elevator_term(delta_e: Any, delta_e_ref: Any, spec: ObjectiveSpec) -> Any:
    """The elevator part of L (deg^2 in units of J): ``w_elevator ((delta_e - delta_e_ref)
    in degrees)^2``, elevators in rad."""
    return spec.w_elevator * ((delta_e - delta_e_ref) * _DEG) ** 2


def running_cost(
    x: Any,
    h: Any,
    delta_e: Any,
    x0: float,
    h0: float,
    a0: Any,
    delta_e0: Any,
    spec: ObjectiveSpec,
) -> Any:
    """The integrand L (m^2 + deg^2): distance to the reference line and elevator effort
    against the reference elevator ``delta_e0`` (rad; resolved by the caller, see
    :meth:`ObjectiveSpec.elevator_ref`)."""
    if sym.is_symbolic(a0):
        d = (h - h0) * sym.cos(a0) + (x - x0) * sym.sin(a0)
    else:
        d = glide_deviation(x, h, x0, h0, a0)
    return spec.w_distance * d**2 + elevator_term(delta_e, delta_e0, spec)


def terminal_cost(vx: Any, vh: Any, a0: Any, spec: ObjectiveSpec) -> Any:
    """phi: ``w_terminal * (gamma_g(tf) - (-a0))^2`` with angles in degrees."""
    gamma_g = sym.atan2(vh, vx)
    return spec.w_terminal * ((gamma_g + a0) * _DEG) ** 2


@dataclass(frozen=True)
class Objectives:
    """J, its parts, and acc_max of one trajectory.

    Attributes
    ----------
    J
        Trajectory cost (m^2 s + deg^2 s).
    J_integral, J_terminal
        Its integral and terminal parts.
    acc_max
        Largest Earth-frame acceleration magnitude, m/s^2.
    max_glide_dev_m
        Largest perpendicular distance from the reference line, m.
    reference_angle
        The a0 used, rad.
    """

    J: float
    J_integral: float
    J_terminal: float
    acc_max: float
    max_glide_dev_m: float
    reference_angle: float


def objectives(traj: Trajectory, spec: ObjectiveSpec, delta_e0: float | None = None) -> Objectives:
    """Evaluate J and acc_max on a trajectory (trapezoidal quadrature on its grid).

    Parameters
    ----------
    traj
        The trajectory; its first sample is the initial point of the reference line.
    spec
        Weights and reference angle.
    delta_e0
        The common reference elevator (rad) of ``elevator_reference = "trim"``; default
        the trajectory's initial elevator.  With ``"held"`` the reference is always the
        trajectory's initial elevator.
    """
    if len(traj) < 2:
        raise ValueError("objectives need a trajectory with at least 2 samples")
    x, h = traj["x"], traj["h"]
    de = traj["delta_e"]
    de0 = float(de[0]) if (delta_e0 is None or spec.held) else float(delta_e0)
    a0 = spec.angle(traj["alpha"][0])
    L = running_cost(x, h, de, float(x[0]), float(h[0]), a0, de0, spec)
    J_int = float(np.trapezoid(L, traj.t))
    J_term = float(terminal_cost(traj["vx"][-1], traj["vh"][-1], a0, spec))
    dev = glide_deviation(x, h, float(x[0]), float(h[0]), a0)
    return Objectives(
        J=J_int + J_term,
        J_integral=J_int,
        J_terminal=J_term,
        acc_max=float(np.max(traj["acc"])),
        max_glide_dev_m=float(np.max(np.abs(dev))),
        reference_angle=a0,
    )
