"""Aircraft description: mass properties, geometry, aerodynamics, thrust and limits.

The :class:`Aircraft` is a frozen dataclass.  Its aerodynamics and thrust are *models*:
callables written so that they evaluate on floats, NumPy arrays and CasADi symbols, so
the same aircraft drives the simulation (numbers) and the optimal control problem
(symbols).

Interfaces
----------
Aerodynamics (:class:`AeroModel` protocol)::

    CL, CD, Cm = aero(alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl)

    alpha          angle of attack, rad
    mach           Mach number, -
    delta_e        elevator position, rad (trailing edge down positive)
    q_hat          q * cbar / (2 V), - (pitch rate q in rad/s)
    alpha_dot_hat  alpha_dot * cbar / (2 V), -
    h_agl          height of the CG above ground, m (ground effect; ignored if absent)
    Cm             pitching-moment coefficient about the centre of gravity

Thrust (:class:`ThrustModel` protocol)::

    T = thrust(power, mach, h)      # N, all engines, along the thrust line

``power`` is the engine's spooled power level in [0, 1] (the engine state of the
dynamics, which lags the throttle command with time constants ``tau_up_s`` and
``tau_down_s``).  The thrust line lies ``z_offset_m`` below the CG (body z axis, down
positive), so thrust produces the nose-up moment ``T * z_offset_m``.

Aircraft defined in TOML
------------------------
:func:`aircraft_from_toml` reads a user aircraft with a stability-derivative
aerodynamic model (:class:`DerivativeAero`) and a density-lapse thrust model
(:class:`LapseThrust`).  See ``docs/reference/aircraft.md`` for the keys and units.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from ocp.config import ConfigError, Key, load_toml, parse_table
from ocp.model import atmosphere
from ocp.model.aero_box import AeroBox

__all__ = [
    "AeroModel",
    "ThrustModel",
    "Limits",
    "Aircraft",
    "DerivativeAero",
    "LapseThrust",
    "aircraft_from_toml",
    "aircraft_from_dict",
]


@runtime_checkable
class AeroModel(Protocol):
    """Symbolic-friendly aerodynamic coefficients; see the module docstring."""

    def __call__(
        self,
        alpha: Any,
        mach: Any,
        delta_e: Any,
        q_hat: Any,
        alpha_dot_hat: Any,
        h_agl: Any,
    ) -> tuple[Any, Any, Any]: ...


@runtime_checkable
class ThrustModel(Protocol):
    """Symbolic-friendly thrust (N) of all engines at a spooled power level in [0, 1]."""

    tau_up_s: float
    tau_down_s: float
    z_offset_m: float

    def __call__(self, power: Any, mach: Any, h: Any) -> Any: ...


@dataclass(frozen=True)
class Limits:
    """Operating limits (SI units, radians).

    Attributes
    ----------
    alpha_max_rad
        Largest angle of attack allowed on the approach (stall margin), rad.
    alpha_min_rad
        Smallest angle of attack allowed, rad.
    delta_e_min_rad, delta_e_max_rad
        Elevator position range, rad.
    delta_e_rate_max_rad_s
        Elevator rate limit, rad/s.
    throttle_min, throttle_max
        Throttle command range, -.
    throttle_rate_max_per_s
        Throttle command rate limit, 1/s.
    """

    alpha_max_rad: float = 0.2
    alpha_min_rad: float = -0.1
    delta_e_min_rad: float = -0.3
    delta_e_max_rad: float = 0.3
    delta_e_rate_max_rad_s: float = 0.35
    throttle_min: float = 0.0
    throttle_max: float = 1.0
    throttle_rate_max_per_s: float = 0.5


@dataclass(frozen=True)
class Aircraft:
    """A rigid aircraft for 3-DoF longitudinal flight.

    Attributes
    ----------
    name
        Display name.
    mass_kg
        Mass, kg (constant over the approach).
    iyy_kgm2
        Pitch moment of inertia about the CG, kg m^2.
    wing_area_m2
        Reference wing area S, m^2.
    chord_m
        Mean aerodynamic chord cbar, m.
    span_m
        Wing span b, m (ground effect scaling).
    aero
        Aerodynamic model, Cm about the CG.
    thrust
        Thrust model including spool lag and thrust-line offset.
    limits
        Operating limits.
    source
        Where the numbers come from (file path or description).
    elevator_cmd_per_rad
        Conversion from elevator position (rad) to the source's normalized command
        (JSBSim 737: 1/0.3); 0 when the source has no such mapping.
    metadata
        Free-form provenance (CG and reference-point locations, etc.).
    aero_box
        Validity box (alpha rad, Mach, delta_e rad) of the aerodynamic model when it is a
        database fitted over a box (:func:`ocp.aero.kriging_aero.database_aircraft`);
        None for models valid everywhere they are used.
    """

    name: str
    mass_kg: float
    iyy_kgm2: float
    wing_area_m2: float
    chord_m: float
    span_m: float
    aero: AeroModel
    thrust: ThrustModel
    limits: Limits = field(default_factory=Limits)
    source: str = ""
    elevator_cmd_per_rad: float = 0.0
    metadata: Mapping[str, Any] = field(default_factory=dict)
    aero_box: AeroBox | None = None

    def with_aero(self, aero: AeroModel, source: str | None = None) -> Aircraft:
        """Return a copy with another aerodynamic model (e.g. a Kriging database)."""
        return replace(self, aero=aero, source=self.source if source is None else source)

    def with_limits(self, **changes: float) -> Aircraft:
        """Return a copy with some limits changed (keyword names of :class:`Limits`)."""
        unknown = set(changes) - set(Limits.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown limit {sorted(unknown)[0]!r}")
        return replace(self, limits=replace(self.limits, **changes))


# ----------------------------------------------------------------------------------------
# A user aircraft from stability derivatives
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DerivativeAero:
    """Linear stability-derivative aerodynamics with a parabolic drag polar.

    ``CL = CL0 + CLa*alpha + CLde*delta_e + CLq*q_hat``,
    ``CD = CD0 + k*CL**2 + CDde*delta_e**2``,
    ``Cm = Cm0 + Cma*alpha + Cmde*delta_e + Cmq*q_hat + Cmadot*alpha_dot_hat`` (about the CG).
    Valid below stall only: keep ``alpha`` under the aircraft's ``alpha_max_rad``.
    """

    CL0: float
    CLa: float
    CLde: float
    CLq: float
    CD0: float
    k: float
    CDde: float
    Cm0: float
    Cma: float
    Cmde: float
    Cmq: float
    Cmadot: float

    def __call__(self, alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl):  # noqa: D102
        CL = self.CL0 + self.CLa * alpha + self.CLde * delta_e + self.CLq * q_hat
        CD = self.CD0 + self.k * CL**2 + self.CDde * delta_e**2
        Cm = (
            self.Cm0
            + self.Cma * alpha
            + self.Cmde * delta_e
            + self.Cmq * q_hat
            + self.Cmadot * alpha_dot_hat
        )
        return CL, CD, Cm


@dataclass(frozen=True)
class LapseThrust:
    """Thrust proportional to power and to a power of the density ratio.

    ``T = power * T_max * (rho(h)/rho0)**density_exponent`` (N), independent of Mach.
    """

    max_thrust_N: float
    density_exponent: float
    tau_up_s: float
    tau_down_s: float
    z_offset_m: float

    def __call__(self, power, mach, h):  # noqa: D102
        sigma = atmosphere.density(h) / atmosphere.RHO0
        return power * self.max_thrust_N * sigma**self.density_exponent


_AIRCRAFT_KEYS = {
    "name": Key("user aircraft", kind="str", doc="display name"),
    "mass": Key(None, "kg", 1.0, 1e6, doc="mass"),
    "iyy": Key(None, "kg*m2", 1.0, 1e9, doc="pitch inertia about the CG"),
    "wing_area": Key(None, "m2", 0.1, 2000.0, doc="reference wing area"),
    "chord": Key(None, "m", 0.05, 50.0, doc="mean aerodynamic chord"),
    "span": Key(None, "m", 0.1, 100.0, doc="wing span"),
}
_AERO_KEYS = {
    "CL0": Key(0.2, "-", -2.0, 3.0),
    "CLa": Key(5.0, "1/s", 0.0, 10.0, doc="lift slope, per rad"),
    "CLde": Key(0.3, "1/s", -3.0, 3.0, doc="per rad"),
    "CLq": Key(0.0, "-", -50.0, 50.0),
    "CD0": Key(0.03, "-", 0.0, 1.0),
    "k": Key(0.045, "-", 0.0, 1.0, doc="induced drag factor"),
    "CDde": Key(0.0, "-", 0.0, 5.0),
    "Cm0": Key(0.0, "-", -1.0, 1.0),
    "Cma": Key(-0.6, "1/s", -10.0, 2.0, doc="per rad"),
    "Cmde": Key(-1.2, "1/s", -10.0, 10.0, doc="per rad"),
    "Cmq": Key(-20.0, "-", -100.0, 0.0),
    "Cmadot": Key(-5.0, "-", -100.0, 0.0),
}
_THRUST_KEYS = {
    "max_thrust": Key(None, "N", 0.0, 2e6, doc="all engines, sea level"),
    "density_exponent": Key(0.7, "-", 0.0, 2.0),
    "tau_up": Key(1.0, "s", 0.01, 20.0, doc="spool-up time constant"),
    "tau_down": Key(0.5, "s", 0.01, 20.0, doc="spool-down time constant"),
    "z_offset": Key(0.0, "m", -5.0, 5.0, doc="thrust line below the CG (positive down)"),
}
_LIMIT_KEYS = {
    "alpha_max": Key(12.0, "deg", -10.0, 40.0),
    "alpha_min": Key(-6.0, "deg", -30.0, 10.0),
    "elevator_min": Key(-20.0, "deg", -60.0, 0.0),
    "elevator_max": Key(20.0, "deg", 0.0, 60.0),
    "elevator_rate_max": Key(20.0, "deg/s", 0.1, 200.0),
    "throttle_min": Key(0.0, "-", 0.0, 1.0),
    "throttle_max": Key(1.0, "-", 0.0, 1.0),
    "throttle_rate_max": Key(0.5, "1/s", 0.01, 10.0),
}


def limits_from_dict(table: Mapping[str, Any] | None, prefix: str) -> dict[str, float]:
    """Parse a ``[limits]`` table into :class:`Limits` keyword arguments (SI)."""
    v = parse_table(table, _LIMIT_KEYS, prefix)
    out = {
        "alpha_max_rad": v["alpha_max"],
        "alpha_min_rad": v["alpha_min"],
        "delta_e_min_rad": v["elevator_min"],
        "delta_e_max_rad": v["elevator_max"],
        "delta_e_rate_max_rad_s": v["elevator_rate_max"],
        "throttle_min": v["throttle_min"],
        "throttle_max": v["throttle_max"],
        "throttle_rate_max_per_s": v["throttle_rate_max"],
    }
    if out["alpha_min_rad"] >= out["alpha_max_rad"]:
        raise ConfigError(f"{prefix}.alpha_min: must be below {prefix}.alpha_max")
    if out["throttle_min"] >= out["throttle_max"]:
        raise ConfigError(f"{prefix}.throttle_min: must be below {prefix}.throttle_max")
    return out


def aircraft_from_dict(data: Mapping[str, Any], source: str = "") -> Aircraft:
    """Build a user :class:`Aircraft` from a parsed TOML document.

    The document has a top-level ``[aircraft]`` table with sub-tables ``aero``,
    ``thrust`` and ``limits``.  Values are in the keys' documented units unless given as
    ``"<number> <unit>"`` or ``{value = ..., unit = "..."}``.
    """
    if "aircraft" not in data:
        raise ConfigError(f"{source or 'aircraft file'}: missing [aircraft] table")
    table = dict(data["aircraft"])
    unknown_top = set(data) - {"aircraft"}
    if unknown_top:
        raise ConfigError(f"{sorted(unknown_top)[0]}: unknown table (allowed: aircraft)")
    aero_t = table.pop("aero", {})
    thrust_t = table.pop("thrust", None)
    limits_t = table.pop("limits", {})
    if thrust_t is None:
        raise ConfigError("aircraft.thrust: required table is missing")
    base = parse_table(table, _AIRCRAFT_KEYS, "aircraft")
    aero = DerivativeAero(**parse_table(aero_t, _AERO_KEYS, "aircraft.aero"))
    th = parse_table(thrust_t, _THRUST_KEYS, "aircraft.thrust")
    thrust = LapseThrust(
        max_thrust_N=th["max_thrust"],
        density_exponent=th["density_exponent"],
        tau_up_s=th["tau_up"],
        tau_down_s=th["tau_down"],
        z_offset_m=th["z_offset"],
    )
    return Aircraft(
        name=base["name"],
        mass_kg=base["mass"],
        iyy_kgm2=base["iyy"],
        wing_area_m2=base["wing_area"],
        chord_m=base["chord"],
        span_m=base["span"],
        aero=aero,
        thrust=thrust,
        limits=Limits(**limits_from_dict(limits_t, "aircraft.limits")),
        source=source or "user TOML",
    )


def aircraft_from_toml(path: str | Path) -> Aircraft:
    """Load a user aircraft from a TOML file; errors name the key, value and range."""
    path = Path(path)
    try:
        return aircraft_from_dict(load_toml(path), source=str(path))
    except ConfigError as exc:
        msg = str(exc)
        if not msg.startswith(str(path)):
            msg = f"{path}: {msg}"
        raise ConfigError(msg) from None
