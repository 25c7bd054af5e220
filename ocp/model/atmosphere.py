"""International Standard Atmosphere, troposphere (0 to 11 km geopotential altitude).

Written with arithmetic operators only, so the same functions evaluate on Python floats,
NumPy arrays and CasADi SX/MX symbols.  Altitude ``h`` is geopotential altitude above
mean sea level in metres; a temperature offset ``dT`` (K) models a non-standard day
(ISA+dT: pressure law unchanged, temperature shifted, as in ICAO Doc 7488).

Equations (ICAO Doc 7488, troposphere)::

    T(h)   = T0 - L*h + dT                               (K)
    p(h)   = p0 * ((T0 - L*h) / T0) ** (g0 / (R*L))      (Pa)
    rho(h) = p / (R*T)                                   (kg/m^3)
    a(h)   = sqrt(gamma*R*T)                             (m/s)
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "T0",
    "P0",
    "RHO0",
    "LAPSE_RATE",
    "R_AIR",
    "GAMMA_AIR",
    "G0",
    "temperature",
    "pressure",
    "density",
    "speed_of_sound",
    "H_TROPOPAUSE",
]

T0 = 288.15  # sea-level temperature, K
P0 = 101325.0  # sea-level pressure, Pa
LAPSE_RATE = 0.0065  # temperature lapse rate, K/m
R_AIR = 287.05287  # specific gas constant of dry air, J/(kg K)
GAMMA_AIR = 1.4  # ratio of specific heats
G0 = 9.80665  # standard gravity, m/s^2
RHO0 = P0 / (R_AIR * T0)  # sea-level density, 1.225 kg/m^3
H_TROPOPAUSE = 11000.0  # upper validity limit, m

_EXPONENT = G0 / (R_AIR * LAPSE_RATE)  # 5.2559


def temperature(h: Any, dT: float = 0.0) -> Any:
    """Static temperature (K) at geopotential altitude ``h`` (m)."""
    return T0 - LAPSE_RATE * h + dT


def pressure(h: Any) -> Any:
    """Static pressure (Pa) at geopotential altitude ``h`` (m)."""
    return P0 * ((T0 - LAPSE_RATE * h) / T0) ** _EXPONENT


def density(h: Any, dT: float = 0.0) -> Any:
    """Air density (kg/m^3) at geopotential altitude ``h`` (m)."""
    return pressure(h) / (R_AIR * temperature(h, dT))


def speed_of_sound(h: Any, dT: float = 0.0) -> Any:
    """Speed of sound (m/s) at geopotential altitude ``h`` (m)."""
    return (GAMMA_AIR * R_AIR * temperature(h, dT)) ** 0.5
