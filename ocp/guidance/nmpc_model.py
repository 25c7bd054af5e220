"""The NMPC's prediction model and its soft limits: the wind the controller assumes
(:class:`ControllerWind`), the aircraft as it predicts with it (:func:`controller_aircraft`:
the engine spool widened to the horizon's mesh), the plant's stall angle
(:func:`plant_stall_alpha_rad`) and the smooth one-sided penalties of its cost near the
stall (:func:`stall_penalty`) and below the airspeed floor (:func:`speed_floor_penalty`).
The receding-horizon NLP that uses them is :mod:`ocp.guidance.nmpc`."""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import casadi as ca

from ocp.config import tunable
from ocp.guidance.outcome import stall_alpha_rad
from ocp.jsbsim.b737 import load_jsbsim_737
from ocp.model import symbolic as sym
from ocp.model.aircraft import Aircraft
from ocp.model.wind_field import WindField

__all__ = [
    "ControllerWind",
    "controller_aircraft",
    "plant_stall_alpha_rad",
    "softplus",
    "speed_floor_penalty",
    "stall_penalty",
]


def softplus(z: Any) -> Any:
    """``log(1 + exp(z))`` without overflow: ``max(z, 0) + log1p(exp(-|z|))`` (the plain
    form gives an infinite value and a NaN derivative for z above 709, which a full SQP
    step can reach)."""
    return ca.fmax(z, 0.0) + ca.log1p(ca.exp(-ca.fabs(z)))


def stall_penalty(alpha: Any, limit_rad: float, width_rad: float, weight: float) -> Any:
    """The NMPC's cost per second of angle of attack ``alpha`` (rad, symbolic or float)
    near the plant's stall: ``weight (softplus_w(alpha - limit) / w)^2`` with ``w =
    width_rad``, a smooth one-sided quadratic that is about ``weight`` at ``limit_rad +
    w`` and negligible ``3 w`` below the limit (``weight * 2e-3``).  A penalty, not a
    bound: a measured state already beyond the limit (a gust, a vane bias) must not make
    the NLP infeasible; its weight makes the optimizer give up height before it gives up
    the margin to stall (1 s above stall is a crash)."""
    excess = width_rad * softplus((alpha - limit_rad) / width_rad)
    return weight * (excess / width_rad) ** 2


def speed_floor_penalty(airspeed: Any, floor_mps: float, width_mps: float, weight: float) -> Any:
    """The NMPC's cost per second of ``airspeed`` (m/s, symbolic or float) below
    ``floor_mps``: :func:`stall_penalty` mirrored, ``weight (softplus_w(floor - V) /
    w)^2`` with ``w = width_mps``, about ``weight`` at ``floor - w`` and negligible ``3 w``
    above the floor.  The angle-of-attack penalty protects the predicted stall only; a
    tailwind the held-wind prediction does not see converts straight into lost airspeed,
    so the airspeed below the stabilized window is guarded as the stall margin is (the
    ground-speed law's energy reserve, made a wall instead of a weak tracking term)."""
    return stall_penalty(-airspeed, -floor_mps, width_mps, weight)


@functools.cache
def plant_stall_alpha_rad(jsbsim_aircraft: str = "737") -> float:
    """Angle of attack of maximum lift (rad) of the flown JSBSim aircraft in its own
    aerodynamic tables (:func:`~ocp.guidance.outcome.stall_alpha_rad` on
    :func:`~ocp.jsbsim.b737.load_jsbsim_737`'s aerodynamics): the law's estimate of the
    plant's stall, as a stick shaker is set from the type's data, not from the
    controller's fitted model (whose maximum of lift may sit elsewhere)."""
    return stall_alpha_rad(load_jsbsim_737(aircraft=jsbsim_aircraft).aero)


def controller_aircraft(aircraft: Aircraft, spool_width: float | None) -> Aircraft:
    """``aircraft`` as the NMPC's model flies it: its engine's spool switch widened to
    ``spool_width`` (-, of ``throttle - power``; ``None``, or an engine model without a
    rate-limited spool: unchanged).

    JSBSim's turbine spools at a rate limit; the model smooths the sign switch with
    ``tanh((throttle - power) / spool_width)``, so near its target the spool is a lag of
    ``spool_width / rate``: with the plant's 0.02 about 0.1 s up and 0.03 s down at
    approach power.  The NMPC's collocation intervals are 1 s long: a trapezoidal defect
    cannot follow a lag 10-30 times shorter than its interval (the discrete lag rings,
    factor ``(1 - h / 2 tau) / (1 + h / 2 tau)`` about -0.9, and the tanh's saturation
    gives the defect several roots), and every throttle movement the turbulence calls for
    left IPOPT at its iteration cap with the power defects violated.  A wider switch
    keeps the plant's rate limit for large throttle steps and slows only the last few
    percent of a spool, which the 1 s mesh does not resolve anyway."""
    thrust = aircraft.thrust
    if spool_width is None or not hasattr(thrust, "spool_width"):
        return aircraft
    return replace(aircraft, thrust=replace(thrust, spool_width=float(spool_width)))


@dataclass(frozen=True)
class ControllerWind(WindField):
    """The wind the controller assumes: the estimate at ``x_ref``, linear along track with
    a soft reach, ``W(x) = W0 + dW/dx * reach * tanh((x - x_ref) / reach)``."""

    Wx0: float = tunable(0.0, "m/s", -100.0, 100.0, doc="estimated tailwind at x_ref")
    Wh0: float = tunable(0.0, "m/s", -100.0, 100.0, doc="estimated updraft at x_ref")
    dWx_dx: float = tunable(0.0, "1/s", -1.0, 1.0, doc="along-track gradient of Wx")
    dWh_dx: float = tunable(0.0, "1/s", -1.0, 1.0, doc="along-track gradient of Wh")
    x_ref: float = tunable(0.0, "m", -1e6, 1e6, doc="where the estimate was made")
    reach: float = tunable(350.0, "m", 1.0, 1e5, doc="extrapolation reach (5 s at 70 m/s)")

    name: ClassVar[str] = "controller"

    def __post_init__(self) -> None:
        self._check_ranges()

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        d = self.reach * sym.tanh((x - self.x_ref) / self.reach)
        return self.Wx0 + self.dWx_dx * d + 0.0 * h, self.Wh0 + self.dWh_dx * d + 0.0 * h
