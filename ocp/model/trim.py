"""Trim: the steady straight glide of an aircraft at given airspeed, path angle, altitude.

Unknowns ``z = (alpha, delta_e, throttle)``; the state is built from them
(``theta = gamma + alpha``, ``q = 0``, engine ``power = throttle`` at steady state) and the
residuals ``(dvx/dt, dvh/dt, dq/dt)`` are driven to zero by a CasADi Newton rootfinder.
The residuals are scaled (accelerations by ``g0``, pitch acceleration by 1 rad/s^2) so the
Newton tolerance is meaningful.

:func:`steady_glide_residual` is the one definition of those equations: the still-air
trim :func:`trim_glide` solves it for one flight condition, the batched entry trim of the
GA methods (``ocp.population.simulator.EntryTrim``) for a population of entry Mach numbers
through the local wind.  :func:`approach_trim` is the trim of a scenario's approach (its
airspeed, or another one, on its glide slope at ``h0``), the one every caller uses.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Protocol

import casadi as ca
import numpy as np

from ocp.config import UNIT_TO_SI, ConfigError, key_of
from ocp.model.dynamics import LongitudinalDynamics

__all__ = ["TrimResult", "approach_trim", "steady_glide_residual", "trim_glide"]


@dataclass(frozen=True)
class TrimResult:
    """A trimmed steady glide (SI units, radians).

    Attributes
    ----------
    alpha, theta, gamma
        Angle of attack, pitch attitude, air-relative flight-path angle, rad.
    delta_e
        Elevator position, rad.
    throttle
        Throttle (= engine power level at steady state), -.
    V, h
        True airspeed (m/s) and altitude (m).
    mach
        Mach number, -.
    state
        Full state vector (7,) at ``x = 0``.
    control
        ``(delta_e, throttle)``, shape (2,).
    residual_norm
        Infinity norm of the scaled residual at the solution.
    """

    alpha: float
    theta: float
    gamma: float
    delta_e: float
    throttle: float
    V: float
    h: float
    mach: float
    state: np.ndarray
    control: np.ndarray
    residual_norm: float

    def as_dict(self) -> dict[str, float]:
        """Trim figures for reports: degrees for angles."""
        return {
            "alpha_deg": float(np.degrees(self.alpha)),
            "theta_deg": float(np.degrees(self.theta)),
            "gamma_deg": float(np.degrees(self.gamma)),
            "elevator_rad": float(self.delta_e),
            "throttle": float(self.throttle),
            "V_mps": float(self.V),
            "h_m": float(self.h),
            "mach": float(self.mach),
        }


def glide_state(
    z: Any, V: Any, gamma: float, h: float, x0: float, wind: tuple[Any, Any] = (0.0, 0.0)
) -> ca.SX | ca.DM:
    """Flight state (7,) of a steady straight glide: unknowns ``z = (alpha rad, delta_e rad,
    throttle -)``, true airspeed ``V`` (m/s), air-relative path angle ``gamma`` (rad),
    altitude ``h`` and position ``x0`` (m), through the wind ``(Wx, Wh)`` (m/s) there;
    ``theta = gamma + alpha``, ``q = 0``, engine power = throttle."""
    alpha, throttle = z[0], z[2]
    vx = V * np.cos(gamma) + wind[0]
    vh = V * np.sin(gamma) + wind[1]
    return ca.vertcat(x0, h, vx, vh, gamma + alpha, 0.0, throttle)


def steady_glide_residual(
    dyn: LongitudinalDynamics,
    z: Any,
    V: Any,
    gamma: float,
    h: float,
    x0: float = 0.0,
    p: Any = None,
    wind: tuple[Any, Any] = (0.0, 0.0),
) -> tuple[ca.SX, ca.SX]:
    """The steady-glide equations: state (7,) and scaled residual (3,) of ``z``.

    Parameters
    ----------
    dyn
        Equations of motion.
    z
        Unknowns ``(alpha rad, delta_e rad, throttle -)`` (symbolic or numeric).
    V, gamma, h, x0
        True airspeed (m/s, may be symbolic), air-relative path angle (rad), altitude and
        along-track position (m).
    p
        Parameters of ``dyn`` (default: still air, ``dyn.param_vector(0.0)``).
    wind
        Wind ``(Wx, Wh)`` (m/s) at ``(x0, h)`` as ``dyn`` sees it with ``p``: the ground
        velocity of the state is the air velocity plus it (zero in still air).

    Returns
    -------
    state, residual
        The glide's state and ``(dvx/dt / g0, dvh/dt / g0, dq/dt / (1 rad/s^2))``, zero at a
        trim.
    """
    state = glide_state(z, V, gamma, h, x0, wind)
    xdot = dyn.f(state, ca.vertcat(z[1], z[2]), dyn.param_vector(0.0) if p is None else p)
    return state, ca.vertcat(xdot[2] / dyn.g0, xdot[3] / dyn.g0, xdot[5])


def trim_glide(
    dyn: LongitudinalDynamics,
    V: float,
    gamma: float,
    h: float,
    x0: float = 0.0,
    guess: tuple[float, float, float] = (0.06, -0.1, 0.5),
    tol: float = 1e-12,
) -> TrimResult:
    """Trim ``dyn`` in a steady straight glide in still air.

    Parameters
    ----------
    dyn
        Equations of motion.
    V
        True airspeed, m/s (> 0).
    gamma
        Air-relative flight-path angle, rad (negative descends; -3 deg is -0.05236).
    h
        Altitude, m.
    x0
        Along-track position of the returned state, m.
    guess
        Initial ``(alpha rad, delta_e rad, throttle)``.
    tol
        Newton tolerance on the scaled residual.

    Raises
    ------
    ValueError
        Bad arguments, or no trim found (the message gives the residual and the limits
        that the best iterate violates).
    """
    if not V > 0.0:
        raise ValueError(f"trim airspeed V = {V!r} m/s must be positive")
    if not -0.5 < gamma < 0.5:
        raise ValueError(f"trim path angle gamma = {gamma!r} rad outside (-0.5, 0.5)")
    z = ca.SX.sym("z", 3)
    _, res = steady_glide_residual(dyn, z, V, gamma, h, x0)
    g = ca.Function("trim_res", [z], [res])
    solver = ca.rootfinder(
        "trim",
        "newton",
        g,
        {
            "abstol": tol,
            "max_iter": 100,
            "error_on_fail": False,
            "show_eval_warnings": False,
        },
    )
    zs = np.asarray(solver(ca.DM(guess))).ravel()
    r = float(np.max(np.abs(np.asarray(g(zs)).ravel())))
    lim = dyn.aircraft.limits
    if not np.all(np.isfinite(zs)) or r > 1e-8:
        raise ValueError(
            f"no trim found for V = {V:.2f} m/s, gamma = {np.degrees(gamma):.2f} deg, "
            f"h = {h:.1f} m: residual {r:.2e} at alpha = {np.degrees(zs[0]):.2f} deg, "
            f"delta_e = {zs[1]:.3f} rad, throttle = {zs[2]:.3f}"
        )
    problems = []
    if not lim.delta_e_min_rad <= zs[1] <= lim.delta_e_max_rad:
        problems.append(
            f"delta_e = {zs[1]:.3f} rad outside [{lim.delta_e_min_rad}, {lim.delta_e_max_rad}]"
        )
    if not lim.throttle_min <= zs[2] <= lim.throttle_max:
        problems.append(f"throttle = {zs[2]:.3f} outside [{lim.throttle_min}, {lim.throttle_max}]")
    if not lim.alpha_min_rad <= zs[0] <= lim.alpha_max_rad:
        problems.append(
            f"alpha = {np.degrees(zs[0]):.2f} deg outside "
            f"[{np.degrees(lim.alpha_min_rad):.1f}, {np.degrees(lim.alpha_max_rad):.1f}] deg"
        )
    if problems:
        raise ValueError(
            f"trim for V = {V:.2f} m/s, gamma = {np.degrees(gamma):.2f} deg violates limits: "
            + "; ".join(problems)
        )
    state = np.asarray(glide_state(zs, V, gamma, h, x0)).ravel()
    _, out = dyn.evaluate(state, zs[1:], wind_scale=0.0)
    return TrimResult(
        alpha=float(zs[0]),
        theta=float(gamma + zs[0]),
        gamma=float(gamma),
        delta_e=float(zs[1]),
        throttle=float(zs[2]),
        V=float(V),
        h=float(h),
        mach=float(out["mach"]),
        state=state,
        control=np.array(zs[1:], dtype=float),
        residual_norm=r,
    )


class Approach(Protocol):
    """What :func:`approach_trim` reads of an approach (``ocp.scenario.ApproachSpec``):
    true airspeed (m/s), glide slope (rad, descending positive), ``h0`` and ``x0`` (m)."""

    airspeed: float
    glide_slope: float
    h0: float
    x0: float


def approach_trim(
    approach: Approach, dyn: LongitudinalDynamics, airspeed: float | None = None
) -> TrimResult:
    """The trimmed approach: still air, on the approach's glide slope at ``h0``, placed at
    ``x0``, at the approach's airspeed or at ``airspeed`` (m/s; e.g. a design's entry Mach
    number times the speed of sound at ``h0``).

    Raises
    ------
    ConfigError
        The approach's own airspeed has no steady glide (too slow for the lift or the
        elevator): a scenario error naming ``approach.airspeed`` and its value in kt.
    ValueError
        ``airspeed`` given and no trim found there.
    """
    V = approach.airspeed if airspeed is None else float(airspeed)
    try:
        return trim_glide(dyn, V, -approach.glide_slope, approach.h0, x0=approach.x0)
    except ValueError as exc:
        if airspeed is not None:
            raise
        kt = approach.airspeed / UNIT_TO_SI["kt"][1]
        allowed = ""
        if dataclasses.is_dataclass(approach):
            key = {f.name: key_of(f) for f in dataclasses.fields(approach)}.get("airspeed")
            allowed = f"{key.range_text()} " if key is not None else ""
        raise ConfigError(
            f"approach.airspeed: value {kt:g} kt cannot be trimmed on the "
            f"{np.degrees(approach.glide_slope):g} deg glide path at {approach.h0:g} m; allowed "
            f"{allowed}at which the aircraft flies the glide path steadily ({exc})"
        ) from exc
