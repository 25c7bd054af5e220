"""Trim: the steady straight glide of an aircraft at given airspeed, path angle, altitude.

Unknowns ``z = (alpha, delta_e, throttle)``; the state is built from them
(``theta = gamma + alpha``, ``q = 0``, engine ``power = throttle`` at steady state) and the
residuals ``(dvx/dt, dvh/dt, dq/dt)`` are driven to zero by a CasADi Newton rootfinder
(still air).  The residuals are scaled (accelerations by ``g0``, pitch acceleration by
1 rad/s^2) so the Newton tolerance is meaningful.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.model.dynamics import LongitudinalDynamics

__all__ = ["TrimResult", "trim_glide"]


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


def _state(z: ca.SX | np.ndarray, V: float, gamma: float, h: float, x0: float):
    alpha, throttle = z[0], z[2]
    vx = V * np.cos(gamma)
    vh = V * np.sin(gamma)
    return ca.vertcat(x0, h, vx, vh, gamma + alpha, 0.0, throttle)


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
    xs = _state(z, V, gamma, h, x0)
    us = ca.vertcat(z[1], z[2])
    xdot = dyn.f(xs, us, dyn.param_vector(0.0))
    res = ca.vertcat(xdot[2] / dyn.g0, xdot[3] / dyn.g0, xdot[5])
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
    state = np.asarray(_state(zs, V, gamma, h, x0)).ravel()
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
