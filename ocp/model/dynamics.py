"""3-DoF longitudinal rigid-body equations of motion with wind, as a ``casadi.Function``.

Frames and sign conventions (see ``docs/reference/equations.md`` for the derivation):

* Earth frame: ``x`` along track towards the runway (m), ``h`` altitude, up (m).  Flat,
  non-rotating Earth, constant gravity ``g0``.
* Body frame: ``x_b`` forward along the fuselage reference line, ``z_b`` down.  Pitch
  attitude ``theta`` is the angle from the horizon to ``x_b``, nose up positive.
* Wind ``(Wx, Wh)`` in the Earth frame: ``Wx > 0`` is a tailwind, ``Wh > 0`` an updraft.

State ``x`` (7)::

    x      along-track position                  m
    h      altitude above the runway             m
    vx     ground velocity, horizontal           m/s
    vh     ground velocity, vertical (up)        m/s
    theta  pitch attitude                        rad
    q      pitch rate                            rad/s
    power  engine spooled power level (N2norm)   -

Control ``u`` (2): ``delta_e`` elevator position (rad), ``throttle`` command (-).
Parameter ``p`` (1): ``wind_scale`` multiplying the whole wind field (1 = as configured,
0 = still air), so one built function serves runs with and without the microburst.
With ``wind_params`` (names of the wind model's parameters, e.g. ``("KW", "X1", "XL")``)
``p`` is ``[wind_scale, *wind_params]``: the wind model is evaluated with those
parameters symbolic (``WindField.with_symbols``), so that an NLP can take them as
parameters or decision variables (a receding horizon's estimated wind, a survivability
boundary in KW). ``param_vector`` fills the numeric values, defaulting to the model's.

With ground-velocity states the wind enters only through the air-relative velocity
``va = v - W``; no wind-gradient terms appear and the Earth-frame accelerations
``(acc_x, acc_z) = (dvx/dt, dvh/dt)`` are state derivatives.  Equations::

    V = |va|,  gamma_a = atan2(vah, vax),  alpha = theta - gamma_a
    m dvx/dt = T cos(theta) - D vax/V - L vah/V
    m dvh/dt = T sin(theta) - D vah/V + L vax/V - m g0
    dtheta/dt = q
    Iyy dq/dt = qbar S cbar Cm_cg + T z_T
    dpower/dt = (throttle - power) / tau,  tau = tau_down + (tau_up - tau_down) s(throttle - power)

with ``L = qbar S CL``, ``D = qbar S CD``, ``qbar = rho V^2 / 2`` and ``s`` a logistic step
of width 0.01 choosing the spool-up or spool-down time constant.  A thrust model that
defines ``power_rate(power, throttle, h)`` (the JSBSim turbine: a rate-limited spool)
supplies ``dpower/dt`` itself instead of the first-order lag.  ``alpha_dot`` in the
``Cm_alpha_dot`` term follows JSBSim: formed from the body-axis *inertial* accelerations
and the air-relative body velocity, ``(u_a wdot - w_a udot) / (u_a^2 + w_a^2)``, which
excludes the wind's rate of change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ocp.model import atmosphere
from ocp.model import symbolic as sym
from ocp.model.aircraft import Aircraft

__all__ = [
    "STATE_NAMES",
    "CONTROL_NAMES",
    "PARAM_NAMES",
    "OUTPUT_NAMES",
    "OUTPUT_UNITS",
    "STATE_UNITS",
    "LongitudinalDynamics",
    "spool_rate",
    "state_from_paper_variables",
]

STATE_NAMES = ("x", "h", "vx", "vh", "theta", "q", "power")
STATE_UNITS = ("m", "m", "m/s", "m/s", "rad", "rad/s", "-")
CONTROL_NAMES = ("delta_e", "throttle")
CONTROL_UNITS = ("rad", "-")
PARAM_NAMES = ("wind_scale",)
OUTPUT_NAMES = (
    "alpha",
    "V",
    "mach",
    "gamma",
    "gamma_ground",
    "acc_x",
    "acc_z",
    "acc",
    "load_factor",
    "Wx",
    "Wh",
    "thrust",
    "qbar",
    "CL",
    "CD",
    "Cm",
    "alpha_dot",
)
OUTPUT_UNITS = (
    "rad",
    "m/s",
    "-",
    "rad",
    "rad",
    "m/s^2",
    "m/s^2",
    "m/s^2",
    "-",
    "m/s",
    "m/s",
    "N",
    "Pa",
    "-",
    "-",
    "-",
    "rad/s",
)

_SPOOL_SWITCH_WIDTH = 0.01  # throttle units; width of the up/down time-constant blend


@dataclass(frozen=True)
class LongitudinalDynamics:
    """The equations of motion of ``aircraft`` flying through ``wind``.

    Parameters
    ----------
    aircraft
        The aircraft (aerodynamics with Cm about the CG, thrust with spool lag).
    wind
        A wind field with ``wind(x, h) -> (Wx, Wh)`` evaluating on CasADi SX symbols.
        ``None`` means still air.
    g0
        Gravity, m/s^2.
    wind_params
        Parameters of ``wind`` that become entries of ``p`` after ``wind_scale``
        (default none: ``p = [wind_scale]``).

    Attributes
    ----------
    f
        ``casadi.Function('f', [x(7), u(2), p(n_p)], [xdot(7)])``.
    outputs
        ``casadi.Function('y', [x, u, p], [y(len(OUTPUT_NAMES))])``.
    wind_fn
        ``casadi.Function('wind', [x, h, p], [Wx, Wh])``: the (scaled) wind, m/s.
    """

    aircraft: Aircraft
    wind: object | None = None
    g0: float = atmosphere.G0
    wind_params: tuple[str, ...] = ()
    f: ca.Function = field(init=False, repr=False, compare=False)
    outputs: ca.Function = field(init=False, repr=False, compare=False)
    fy: ca.Function = field(init=False, repr=False, compare=False)
    wind_fn: ca.Function = field(init=False, repr=False, compare=False)

    n_x = len(STATE_NAMES)
    n_u = len(CONTROL_NAMES)
    n_y = len(OUTPUT_NAMES)

    @property
    def n_p(self) -> int:
        """Length of the parameter vector ``p``."""
        return len(PARAM_NAMES) + len(self.wind_params)

    @property
    def param_names(self) -> tuple[str, ...]:
        """Names of the entries of ``p``: ``wind_scale``, then ``wind_params``."""
        return PARAM_NAMES + tuple(self.wind_params)

    def param_vector(self, wind_scale: float = 1.0, **wind_values: float) -> np.ndarray:
        """Numeric ``p``: ``wind_scale`` and the wind parameters (default: the model's)."""
        bad = sorted(set(wind_values) - set(self.wind_params))
        if bad:
            raise ValueError(
                f"param_vector: {', '.join(bad)} not among wind_params {self.wind_params}"
            )
        rest = [float(wind_values.get(k, getattr(self.wind, k))) for k in self.wind_params]
        return np.array([float(wind_scale), *rest])

    def checked_params(self, wind_scale: float, params: np.ndarray | None) -> np.ndarray:
        """``params`` checked for length ``n_p``, or :meth:`param_vector` of
        ``wind_scale`` when ``None``."""
        if params is None:
            return self.param_vector(wind_scale)
        p = np.asarray(params, dtype=float).ravel()
        if p.size != self.n_p:
            raise ValueError(f"params has {p.size} entries, expected {self.n_p} {self.param_names}")
        return p

    def __post_init__(self) -> None:
        object.__setattr__(self, "wind_params", tuple(self.wind_params))
        if self.wind_params and self.wind is None:
            raise ValueError(f"wind_params {self.wind_params} need a wind model")
        if len(set(self.wind_params)) != len(self.wind_params):
            raise ValueError(f"wind_params {self.wind_params}: names repeat")
        xdot, y, (x, u, p) = self._build()
        Wx, Wh = (y[OUTPUT_NAMES.index(n)] for n in ("Wx", "Wh"))
        object.__setattr__(
            self,
            "wind_fn",
            ca.Function("wind", [x[0], x[1], p], [Wx, Wh], ["x", "h", "p"], ["Wx", "Wh"]),
        )
        object.__setattr__(
            self, "f", ca.Function("f", [x, u, p], [xdot], ["x", "u", "p"], ["xdot"])
        )
        object.__setattr__(
            self, "outputs", ca.Function("y", [x, u, p], [y], ["x", "u", "p"], ["y"])
        )
        object.__setattr__(
            self,
            "fy",
            ca.Function("fy", [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"]),
        )

    # ------------------------------------------------------------------------------------
    def _build(self) -> tuple[ca.SX, ca.SX, tuple[ca.SX, ca.SX, ca.SX]]:
        ac = self.aircraft
        x = ca.SX.sym("x", self.n_x)
        u = ca.SX.sym("u", self.n_u)
        p = ca.SX.sym("p", self.n_p)
        px, h, vx, vh, theta, q, power = (x[i] for i in range(self.n_x))
        delta_e, throttle = u[0], u[1]
        wind_scale = p[0]

        if self.wind is None:
            Wx, Wh = ca.SX(0.0), ca.SX(0.0)
        else:
            Wx0, Wh0 = self._wind_of(p, px, h)
            Wx, Wh = wind_scale * Wx0, wind_scale * Wh0

        # Air-relative velocity, Earth frame, and its body-axis components.
        vax, vah = vx - Wx, vh - Wh
        V = ca.sqrt(vax**2 + vah**2)
        gamma_a = ca.atan2(vah, vax)
        alpha = theta - gamma_a
        ct, st = ca.cos(theta), ca.sin(theta)
        u_a = vax * ct + vah * st
        w_a = vax * st - vah * ct

        rho = atmosphere.density(h)
        mach = V / atmosphere.speed_of_sound(h)
        qbar = 0.5 * rho * V**2
        half_c_over_V = ac.chord_m / (2.0 * V)
        q_hat = q * half_c_over_V

        # Aerodynamics with a placeholder for alpha_dot_hat: forces must not depend on it
        # (checked below), the moment gets the JSBSim alpha_dot formed afterwards.
        adh = ca.SX.sym("alpha_dot_hat")
        CL, CD, Cm_of_adh = ac.aero(alpha, mach, delta_e, q_hat, adh, h)
        CL, CD = ca.SX(CL), ca.SX(CD)
        if ca.depends_on(ca.vertcat(CL, CD), adh):
            raise ValueError(
                f"aircraft {ac.name!r}: CL and CD must not depend on alpha_dot_hat "
                "(only Cm may; CL_alpha_dot would make the equations implicit)"
            )
        L = qbar * ac.wing_area_m2 * CL
        D = qbar * ac.wing_area_m2 * CD
        T = ac.thrust(power, mach, h)
        m = ac.mass_kg

        acc_x = (T * ct - D * vax / V - L * vah / V) / m
        acc_z = (T * st - D * vah / V + L * vax / V) / m - self.g0

        # JSBSim's alpha_dot: body-axis derivative of the ground velocity (inertial rates,
        # no wind rate), combined with the air-relative body velocity.
        u_g = vx * ct + vh * st
        w_g = vx * st - vh * ct
        udot = acc_x * ct + acc_z * st - q * w_g
        wdot = acc_x * st - acc_z * ct + q * u_g
        alpha_dot = (u_a * wdot - w_a * udot) / (u_a**2 + w_a**2)
        Cm = ca.substitute(ca.SX(Cm_of_adh), adh, alpha_dot * half_c_over_V)

        M = qbar * ac.wing_area_m2 * ac.chord_m * Cm + T * ac.thrust.z_offset_m
        qdot = M / ac.iyy_kgm2

        power_dot = spool_rate(ac.thrust, power, throttle, h)

        xdot = ca.vertcat(vx, vh, acc_x, acc_z, q, qdot, power_dot)

        # Load factor: non-gravitational force along -z_b over weight.
        # Aerodynamic body-z force: Z_a = -L cos(alpha) - D sin(alpha); thrust along x_b.
        load_factor = (L * ca.cos(alpha) + D * ca.sin(alpha)) / (m * self.g0)
        gamma_ground = ca.atan2(vh, vx)
        acc = ca.sqrt(acc_x**2 + acc_z**2)
        y = ca.vertcat(
            alpha,
            V,
            mach,
            gamma_a,
            gamma_ground,
            acc_x,
            acc_z,
            acc,
            load_factor,
            Wx,
            Wh,
            T,
            qbar,
            CL,
            CD,
            Cm,
            alpha_dot,
        )
        return xdot, y, (x, u, p)

    def _wind_of(self, p: ca.SX, px: ca.SX, h: ca.SX) -> tuple:
        """The wind at ``(px, h)``, its ``wind_params`` taken from ``p[1:]``."""
        if not self.wind_params:
            return self.wind.wind(px, h)
        values = {k: p[1 + i] for i, k in enumerate(self.wind_params)}
        wind = self.wind.with_symbols(values)
        name = type(self.wind).__name__
        try:
            Wx, Wh = wind.wind(px, h)
        except (TypeError, RuntimeError, NotImplementedError) as exc:
            raise ValueError(
                f"{name}: parameters {self.wind_params} cannot all be symbolic "
                f"(the model needs one as a number: {str(exc).splitlines()[0]})"
            ) from None
        self._check_symbolic_wind(p, px, h, Wx, Wh)
        return Wx, Wh

    def _check_symbolic_wind(self, p, px, h, Wx, Wh) -> None:  # noqa: ANN001
        """The symbolic-parameter wind at the model's own values must equal the model:
        ``math`` functions of a CasADi symbol return nan silently instead of failing."""
        fn = ca.Function("w", [px, h, p], [ca.SX(Wx) + 0 * px, ca.SX(Wh) + 0 * h])
        lo, hi = self.wind.region() or (0.0, 5000.0)
        xs = np.linspace(lo, hi, 7)
        pv = self.param_vector(1.0)
        for x in xs:
            for hh in (10.0, 75.0, 300.0):
                got = np.array([float(v) for v in fn(x, hh, pv)])
                want = np.array(self.wind.wind(float(x), hh), dtype=float)
                if not (np.all(np.isfinite(got)) and np.allclose(got, want, rtol=1e-9, atol=1e-9)):
                    raise ValueError(
                        f"{type(self.wind).__name__}: parameters {self.wind_params} cannot all "
                        f"be symbolic (the model uses one as a number: at x = {x:g} m, "
                        f"h = {hh:g} m the symbolic wind is {got.tolist()}, the model's "
                        f"{want.tolist()})"
                    )

    # ------------------------------------------------------------------------------------
    def evaluate(
        self,
        x: np.ndarray,
        u: np.ndarray,
        wind_scale: float = 1.0,
        params: np.ndarray | None = None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Numeric state derivative and named outputs at one point or many.

        Parameters
        ----------
        x
            State(s), shape (7,) or (n, 7).
        u
            Control(s), shape (2,) or (n, 2).
        wind_scale
            Wind multiplier.
        params
            The whole parameter vector ``p`` (``n_p``; e.g. other wind-parameter values
            than the model's); overrides ``wind_scale``.

        Returns
        -------
        xdot
            Shape like ``x``.
        outputs
            Dict of output name -> array of shape () or (n,).
        """
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        single = x.ndim == 1
        X = np.atleast_2d(x)
        U = np.broadcast_to(np.atleast_2d(u), (X.shape[0], self.n_u))
        P = np.tile(self.checked_params(wind_scale, params)[:, None], (1, X.shape[0]))
        fmap = self.fy.map(X.shape[0])
        xdot, y = fmap(X.T, U.T, P)
        xdot = np.asarray(xdot).T
        y = np.asarray(y).T
        if single:
            return xdot[0], {k: float(y[0, i]) for i, k in enumerate(OUTPUT_NAMES)}
        return xdot, {k: y[:, i] for i, k in enumerate(OUTPUT_NAMES)}


def spool_rate(thrust: Any, power: Any, throttle: Any, h: Any) -> Any:
    """The engine's spool rate ``d(power)/dt`` (1/s) at spooled power ``power`` (-),
    throttle command ``throttle`` (-) and altitude ``h`` (m), on floats or CasADi symbols.

    The thrust model's own ``power_rate(power, throttle, h)`` when it has one (the JSBSim
    turbine: a rate-limited spool), else the first-order lag of ``tau_up_s`` /
    ``tau_down_s`` (s) blended by a logistic step of width 0.01 in ``throttle - power``.
    """
    if hasattr(thrust, "power_rate"):
        return thrust.power_rate(power, throttle, h)
    s = 0.5 * (1.0 + sym.tanh((throttle - power) / _SPOOL_SWITCH_WIDTH))
    tau = thrust.tau_down_s + (thrust.tau_up_s - thrust.tau_down_s) * s
    return (throttle - power) / tau


def state_from_paper_variables(
    alpha0: float,
    mach0: float,
    theta0: float,
    h0: float,
    x0: float = 0.0,
    q0: float = 0.0,
    power0: float = 0.5,
    wind: object | None = None,
    wind_scale: float = 1.0,
) -> np.ndarray:
    """Initial state (7,) from the paper's design variables.

    The air-relative flight-path angle follows from ``gamma_a = theta0 - alpha0``; the
    true airspeed from ``V = mach0 * a(h0)``; the ground velocity adds the wind at
    ``(x0, h0)`` so that ``alpha``, ``Mach`` and ``theta`` computed back from the state equal
    the inputs exactly.  (``delta_e(0)``, the fourth design variable, is a control.)

    Parameters
    ----------
    alpha0, theta0
        Angle of attack and pitch attitude, rad.
    mach0
        Mach number, -.
    h0, x0
        Altitude and along-track position, m.
    q0
        Pitch rate, rad/s.
    power0
        Engine power level, -.
    wind, wind_scale
        Wind field and multiplier at the initial point.
    """
    if not 0.0 < mach0 < 1.0:
        raise ValueError(f"mach0 = {mach0!r} outside the allowed range (0, 1)")
    V = mach0 * float(atmosphere.speed_of_sound(h0))
    gamma_a = theta0 - alpha0
    if wind is None:
        Wx = Wh = 0.0
    else:
        Wx, Wh = wind.wind(np.asarray(x0, dtype=float), np.asarray(h0, dtype=float))
        Wx, Wh = float(Wx) * wind_scale, float(Wh) * wind_scale
    vx = V * np.cos(gamma_a) + Wx
    vh = V * np.sin(gamma_a) + Wh
    return np.array([x0, h0, vx, vh, theta0, q0, power0], dtype=float)
