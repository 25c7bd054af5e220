"""The augmented landing model, declared once: states, controls, bounds, scales, units,
rate limits and path outputs of every landing NLP and of the batched constraint check.

The landing OCP (:mod:`ocp.landing.problem`), the robust plan's K copies
(:mod:`ocp.guidance.robust_plan`), the NMPC (:mod:`ocp.guidance.nmpc`), the batched
simulation's constraint check (:mod:`ocp.population.scoring`) and the ruler's path
check (:mod:`ocp.landing.ruler`) read their names, bounds and scales from here.

Augmented state (9): the 7 flight states of :mod:`ocp.model.dynamics` (names and units
from there) and the control positions, driven by their rates (the 2 controls)::

    name           unit    lower                       upper                     scale
    x              m       -inf                        inf                       V_nom T
    h              m       h_floor                     inf                       300
    vx             m/s     -inf                        inf                       V_nom
    vh             m/s     -inf                        inf                       5
    theta          rad     -0.6                        0.6                       0.1
    q              rad/s   -1                          1                         0.05
    power          -       0                           1                         0.5
    delta_e        rad     limits & delta_e_box        limits & delta_e_box      0.1
    throttle       -       throttle_min                throttle_max              0.5
    delta_e_rate   rad/s   -delta_e_rate_max           delta_e_rate_max          limit
    throttle_rate  1/s     -throttle_rate_max          throttle_rate_max         limit

``V_nom = (V_min + V_max) / 2`` (m/s) and ``T`` the horizon (``duration``, s); "limits"
are the aircraft's (:class:`ocp.model.aircraft.Limits`), the boxes those of the
options (:class:`EnvelopeOptions`, the aerodynamic database's validity box).

Path outputs (of :data:`ocp.model.dynamics.OUTPUT_NAMES`)::

    alpha      alpha     rad     limits & alpha_box
    airspeed   V         m/s     [V_min, V_max]
    mach       mach      -       mach_box
    acc        acc_x^2 + acc_z^2 (m/s^2)^2: bounded by each OCP's epigraph (a_max, eps)

Variants (:class:`EnvelopeVariant`): :data:`PLAN` is the table above.
:data:`MEASURED_START` is the envelope of an NLP that starts from a *measured* state (the
NMPC), which may lie outside the plan's envelope: wider altitude, speed and pitch bounds,
no database boxes, only the airspeed as a path constraint, and scales of its horizon.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import casadi as ca
import numpy as np

from ocp.model.aircraft import Limits
from ocp.model.dynamics import (
    CONTROL_NAMES,
    CONTROL_UNITS,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    STATE_UNITS,
    LongitudinalDynamics,
)

__all__ = [
    "AUG_STATE_NAMES",
    "AUGMENTED_STATES",
    "CONTROL_STATES",
    "EnvelopeOptions",
    "EnvelopeVariant",
    "FLIGHT_STATES",
    "LandingEnvelope",
    "MEASURED_START",
    "MEASURED_START_FREE_DESCENT",
    "N_AUG",
    "N_FLIGHT",
    "PATH_NAMES",
    "PATH_OUTPUTS",
    "PLAN",
    "PathOutput",
    "RATES",
    "RATE_NAMES",
    "Variable",
    "acceleration_squared",
    "augmented_dynamics",
    "augmented_rhs",
    "copy_names",
    "declared_bounds",
    "landing_envelope",
    "path_values",
]


class EnvelopeOptions(Protocol):
    """The options the envelope derives bounds and scales from (SI units, radians):
    :class:`ocp.landing.problem.LandingOptions` is one."""

    @property
    def h_floor(self) -> float: ...  # altitude floor, m
    @property
    def V_min(self) -> float: ...  # airspeed bounds, m/s
    @property
    def V_max(self) -> float: ...
    @property
    def duration(self) -> float: ...  # horizon, s
    @property
    def alpha_box(self) -> tuple[float, float]: ...  # database's alpha range, rad
    @property
    def mach_box(self) -> tuple[float, float]: ...  # database's Mach range, -
    @property
    def delta_e_box(self) -> tuple[float, float]: ...  # database's elevator range, rad


#: A bound or scale derived from the aircraft's limits and the options (``None``: an NLP
#: without options, whose variant must then replace every option-derived entry).
Rule = Callable[[Limits, "EnvelopeOptions | None"], float]
Value = float | Rule

_INF = float(np.inf)


@dataclass(frozen=True)
class Variable:
    """One state or control of the augmented model.

    ``lower``, ``upper`` and ``scale`` are numbers or rules ``(limits, options) ->
    number`` (:data:`Rule`); the scale is the NLP's nominal magnitude (positive)."""

    name: str
    unit: str
    lower: Value
    upper: Value
    scale: Value
    doc: str

    def resolve(self, limits: Limits, options: EnvelopeOptions | None) -> tuple[float, ...]:
        """``(lower, upper, scale)`` for ``limits`` and ``options``."""
        return tuple(
            float(v(limits, options)) if callable(v) else float(v)
            for v in (self.lower, self.upper, self.scale)
        )


@dataclass(frozen=True)
class PathOutput:
    """A path constraint on an output ``source`` of :data:`OUTPUT_NAMES` (by ``name`` in
    the NLPs' path names), bounded by ``lower``/``upper`` (numbers or rules)."""

    name: str
    source: str
    unit: str
    lower: Value
    upper: Value
    doc: str

    def resolve(self, limits: Limits, options: EnvelopeOptions | None) -> tuple[float, float]:
        """``(lower, upper)`` for ``limits`` and ``options``."""
        lo, hi = (
            float(v(limits, options)) if callable(v) else float(v) for v in (self.lower, self.upper)
        )
        return lo, hi


def _options(options: EnvelopeOptions | None) -> EnvelopeOptions:
    if options is None:
        raise ValueError("this bound or scale derives from the landing options: pass them")
    return options


def _box(options: EnvelopeOptions | None, name: str) -> tuple[float, float]:
    """A database box of the options; none (infinite) without options."""
    return (-_INF, _INF) if options is None else getattr(options, name)


def _v_nominal(_: Limits, o: EnvelopeOptions | None) -> float:
    """Mid airspeed of the bounds, m/s (the speed scale)."""
    opt = _options(o)
    return 0.5 * (opt.V_min + opt.V_max)


_FLIGHT: dict[str, tuple[Value, Value, Value, str]] = {
    # name: (lower, upper, scale, doc); units are those of ocp.model.dynamics.
    "x": (-_INF, _INF, lambda lim, o: _v_nominal(lim, o) * _options(o).duration, "position"),
    "h": (lambda _, o: _options(o).h_floor, _INF, 300.0, "altitude, floor h_floor"),
    "vx": (-_INF, _INF, _v_nominal, "horizontal ground velocity"),
    "vh": (-_INF, _INF, 5.0, "vertical ground velocity (up)"),
    "theta": (-0.6, 0.6, 0.1, "pitch attitude"),
    "q": (-1.0, 1.0, 0.05, "pitch rate"),
    "power": (0.0, 1.0, 0.5, "spooled engine power (N2 fraction)"),
}
_CONTROLS: dict[str, tuple[Value, Value, Value, str]] = {
    "delta_e": (
        lambda lim, o: max(lim.delta_e_min_rad, _box(o, "delta_e_box")[0]),
        lambda lim, o: min(lim.delta_e_max_rad, _box(o, "delta_e_box")[1]),
        0.1,
        "elevator, the aircraft's range within the database's",
    ),
    "throttle": (
        lambda lim, _: lim.throttle_min,
        lambda lim, _: lim.throttle_max,
        0.5,
        "throttle command",
    ),
}
_RATES: dict[str, tuple[str, Rule]] = {
    # control: (unit of its rate, rate limit); bounds +-limit, scale the limit
    "delta_e": ("rad/s", lambda lim, _: lim.delta_e_rate_max_rad_s),
    "throttle": ("1/s", lambda lim, _: lim.throttle_rate_max_per_s),
}
if set(_FLIGHT) != set(STATE_NAMES) or not set(_CONTROLS) == set(_RATES) == set(CONTROL_NAMES):
    raise ValueError("the landing model must declare every state and control of the dynamics")


def _negated(rule: Rule) -> Rule:
    return lambda lim, o: -rule(lim, o)


#: The 7 flight states, in the order of :data:`ocp.model.dynamics.STATE_NAMES`.
FLIGHT_STATES = tuple(
    Variable(n, u, *_FLIGHT[n]) for n, u in zip(STATE_NAMES, STATE_UNITS, strict=True)
)
#: The control positions (states of the augmented model), as the dynamics' controls.
CONTROL_STATES = tuple(
    Variable(n, u, *_CONTROLS[n]) for n, u in zip(CONTROL_NAMES, CONTROL_UNITS, strict=True)
)
#: Their rates: the controls of the landing NLPs.
RATES = tuple(
    Variable(f"{n}_rate", unit, _negated(limit), limit, limit, f"rate of {n}, rate limited")
    for n in CONTROL_NAMES
    for unit, limit in (_RATES[n],)
)
AUGMENTED_STATES = (*FLIGHT_STATES, *CONTROL_STATES)
AUG_STATE_NAMES = tuple(v.name for v in AUGMENTED_STATES)
RATE_NAMES = tuple(v.name for v in RATES)
N_FLIGHT = len(FLIGHT_STATES)
N_AUG = len(AUGMENTED_STATES)

#: The bounded path outputs (the acceleration's bound is each OCP's epigraph).
PATH_OUTPUTS = (
    PathOutput(
        "alpha",
        "alpha",
        OUTPUT_UNITS[OUTPUT_NAMES.index("alpha")],
        lambda lim, o: max(lim.alpha_min_rad, _box(o, "alpha_box")[0]),
        lambda lim, o: min(lim.alpha_max_rad, _box(o, "alpha_box")[1]),
        "angle of attack, the aircraft's limits within the database's box",
    ),
    PathOutput(
        "airspeed",
        "V",
        OUTPUT_UNITS[OUTPUT_NAMES.index("V")],
        lambda _, o: _options(o).V_min,
        lambda _, o: _options(o).V_max,
        "airspeed",
    ),
    PathOutput(
        "mach",
        "mach",
        OUTPUT_UNITS[OUTPUT_NAMES.index("mach")],
        lambda _, o: _options(o).mach_box[0],
        lambda _, o: _options(o).mach_box[1],
        "Mach number, the database's box",
    ),
)
PATH_NAMES = tuple(o.name for o in PATH_OUTPUTS)


@dataclass(frozen=True)
class EnvelopeVariant:
    """A named variant of the declared envelope: ``bounds`` and ``scales`` replace those
    of the states named; ``path`` replaces the path outputs (only those named are
    constrained; ``None``: all of :data:`PATH_OUTPUTS`, as declared)."""

    name: str
    doc: str
    bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    scales: Mapping[str, float] = field(default_factory=dict)
    path: Mapping[str, tuple[float, float]] | None = None

    def __post_init__(self) -> None:
        known = set(AUG_STATE_NAMES)
        bad = (set(self.bounds) | set(self.scales)) - known
        bad |= set(self.path or {}) - set(PATH_NAMES)
        if bad:
            raise ValueError(f"envelope variant {self.name!r}: unknown names {sorted(bad)}")


#: The planning envelope: the table of the module docstring.
PLAN = EnvelopeVariant("plan", "the landing plans' envelope, as declared")
#: A start measured in flight (the NMPC): altitude in [-50, 3000] m, horizontal speed in
#: [20, 200] m/s, vertical speed within 60 m/s and pitch up to 0.7 rad, so that a
#: measured state beyond the plan's envelope leaves the NLP feasible; no database boxes
#: (the elevator within the aircraft's range); the airspeed in [30, 150] m/s is its only
#: path constraint (the angle of attack is penalized in its cost); scales of a 20 s
#: horizon at about 70 m/s: x 1500 m, h 100 m, vx 70 m/s.
MEASURED_START = EnvelopeVariant(
    "measured_start",
    "a measured initial state (NMPC): wider bounds, no database boxes",
    bounds={"h": (-50.0, 3000.0), "vx": (20.0, 200.0), "vh": (-60.0, 60.0), "theta": (-0.6, 0.7)},
    scales={"x": 1500.0, "h": 100.0, "vx": 70.0},
    path={"airspeed": (30.0, 150.0)},
)
#: :data:`MEASURED_START` with the altitude and the vertical speed unbounded below: a
#: predicted descent below the ground only costs in the NMPC (a held severe downdraft
#: predicts one, and a bound there makes every solve infeasible exactly when the plan
#: matters); the measured start itself is never below the ground.
MEASURED_START_FREE_DESCENT = EnvelopeVariant(
    "measured_start_free_descent",
    "a measured initial state, descent unbounded below (NMPC default)",
    bounds={
        **MEASURED_START.bounds,
        "h": (-math.inf, MEASURED_START.bounds["h"][1]),
        "vh": (-math.inf, MEASURED_START.bounds["vh"][1]),
    },
    scales=MEASURED_START.scales,
    path=MEASURED_START.path,
)


@dataclass(frozen=True)
class LandingEnvelope:
    """The declaration's numbers for one aircraft and options (:func:`landing_envelope`).

    Attributes
    ----------
    x_lower, x_upper, x_scale
        Bounds and scales of the augmented state, :data:`AUG_STATE_NAMES` (9,).
    u_lower, u_upper, u_scale
        Bounds and scales of the rates, :data:`RATE_NAMES` (2,): +- the rate limits.
    path
        Path name -> ``(lower, upper)`` of the constrained path outputs, in the order
        of :data:`PATH_NAMES`.
    variant
        The variant's name.
    """

    x_lower: np.ndarray
    x_upper: np.ndarray
    x_scale: np.ndarray
    u_lower: np.ndarray
    u_upper: np.ndarray
    u_scale: np.ndarray
    path: Mapping[str, tuple[float, float]]
    variant: str = PLAN.name

    @property
    def rate_limits(self) -> np.ndarray:
        """The rate limits (rad/s, 1/s), :data:`RATE_NAMES`."""
        return self.u_upper.copy()

    def bounds(self, name: str) -> tuple[float, float]:
        """``(lower, upper)`` of the augmented state or rate ``name``."""
        if name in RATE_NAMES:
            i = RATE_NAMES.index(name)
            return float(self.u_lower[i]), float(self.u_upper[i])
        i = AUG_STATE_NAMES.index(name)
        return float(self.x_lower[i]), float(self.x_upper[i])

    def path_bounds(self, names: tuple[str, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the path outputs ``names`` (default all constrained)."""
        names = tuple(self.path) if names is None else names
        return (
            np.array([self.path[n][0] for n in names]),
            np.array([self.path[n][1] for n in names]),
        )

    def copies(self, K: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lower bounds, upper bounds and scales of K copies of the flight states followed
        by the shared control positions, ``[x_1 (7), ..., x_K (7), delta_e, throttle]``."""
        if K < 1:
            raise ValueError(f"copies: K = {K}, need at least one")

        def rep(a: np.ndarray) -> np.ndarray:
            return np.concatenate([np.tile(a[:N_FLIGHT], K), a[N_FLIGHT:]])

        return rep(self.x_lower), rep(self.x_upper), rep(self.x_scale)


def landing_envelope(
    limits: Limits, options: EnvelopeOptions | None, variant: EnvelopeVariant = PLAN
) -> LandingEnvelope:
    """The bounds and scales of the declaration for the aircraft's ``limits`` and the
    landing ``options`` (``None`` for a variant that needs none, e.g.
    :data:`MEASURED_START`), replaced where ``variant`` says so."""
    rows = []
    for v in AUGMENTED_STATES:
        lo_hi = variant.bounds.get(v.name)
        scale = variant.scales.get(v.name)
        base = Variable(
            v.name,
            v.unit,
            v.lower if lo_hi is None else lo_hi[0],
            v.upper if lo_hi is None else lo_hi[1],
            v.scale if scale is None else scale,
            v.doc,
        )
        rows.append(base.resolve(limits, options))
    x = np.array(rows, dtype=float)
    u = np.array([r.resolve(limits, options) for r in RATES], dtype=float)
    if variant.path is None:
        path = {o.name: o.resolve(limits, options) for o in PATH_OUTPUTS}
    else:
        path = {n: tuple(map(float, variant.path[n])) for n in PATH_NAMES if n in variant.path}
    return LandingEnvelope(
        x_lower=x[:, 0],
        x_upper=x[:, 1],
        x_scale=x[:, 2],
        u_lower=u[:, 0],
        u_upper=u[:, 1],
        u_scale=u[:, 2],
        path=path,  # type: ignore[arg-type]
        variant=variant.name,
    )


def declared_bounds(name: str) -> tuple[float, float]:
    """The declared ``(lower, upper)`` of the augmented state ``name`` where both are
    numbers, the same for every aircraft and options (theta, q, power)."""
    v = AUGMENTED_STATES[AUG_STATE_NAMES.index(name)]
    if callable(v.lower) or callable(v.upper):
        raise ValueError(f"the bounds of {name!r} derive from the limits or options")
    return float(v.lower), float(v.upper)


def copy_names(K: int) -> tuple[str, ...]:
    """Names of K copies of the flight states with the shared control positions:
    ``x_0, ..., power_0, ..., power_{K-1}, delta_e, throttle``."""
    flight = tuple(f"{s.name}_{k}" for k in range(K) for s in FLIGHT_STATES)
    return (*flight, *(c.name for c in CONTROL_STATES))


# ---------------------------------------------------------------------------- dynamics
def augmented_rhs(dyn: LongitudinalDynamics, xa: ca.SX, rates: ca.SX, p_dyn: ca.SX) -> ca.SX:
    """``d xa/dt`` of the augmented state ``xa`` (9): the flight states' derivatives in
    ``dyn`` (parameters ``p_dyn`` = ``[wind_scale, *wind_params]``), then the ``rates``
    (rad/s, 1/s) as the derivatives of the elevator and throttle."""
    return ca.vertcat(dyn.f(xa[:N_FLIGHT], xa[N_FLIGHT:N_AUG], p_dyn), rates)


def augmented_dynamics(dyn: LongitudinalDynamics) -> ca.Function:
    """``casadi.Function('f_aug', [xa (9), rates (2), p_dyn (n_p)], [xdot (9)])``."""
    xa, r = ca.SX.sym("xa", N_AUG), ca.SX.sym("rates", len(RATES))
    pd = ca.SX.sym("p_dyn", dyn.n_p)
    rhs = augmented_rhs(dyn, xa, r, pd)
    return ca.Function("f_aug", [xa, r, pd], [rhs], ["x", "u", "p"], ["xdot"])


def path_values(y: ca.SX) -> dict[str, ca.SX]:
    """The path outputs of an output vector ``y`` (:data:`OUTPUT_NAMES`): the bounded
    ones by path name (:data:`PATH_NAMES`) and ``"acc2"``, :func:`acceleration_squared`."""
    out = {o.name: y[OUTPUT_NAMES.index(o.source)] for o in PATH_OUTPUTS}
    out["acc2"] = acceleration_squared(y)
    return out


def acceleration_squared(y: ca.SX) -> ca.SX:
    """``acc_x^2 + acc_z^2`` (m^2/s^4) of an output vector ``y`` (:data:`OUTPUT_NAMES`)."""
    return y[OUTPUT_NAMES.index("acc_x")] ** 2 + y[OUTPUT_NAMES.index("acc_z")] ** 2
