"""The landing gear's ground contact points of a JSBSim aircraft, and their heights.

The points are the ``<ground_reactions>`` contacts of the aircraft file (read from the
installed ``jsbsim`` package at run time), taken relative to the centre of gravity of a
live executive in the landing configuration (fuel included).  The 737's wheels sit
1.12 m below its CG: a flight whose CG is 1 m above the runway has its wheels on it.

Frames.  The aircraft file's structural frame has ``X`` aft, ``Z`` up (inches).  A point
at body offsets ``dx`` (forward) and ``dz`` (down) of the CG is, in a wings-level
attitude of pitch ``theta``, at height::

    h_point = h_cg + dx * sin(theta) - dz * cos(theta)

above the runway, with ``dx = -(X - X_cg)`` and ``dz = -(Z - Z_cg)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ocp.jsbsim.fdm import FT, landing_fdm, set_initial_state
from ocp.jsbsim.tables import model_xml

__all__ = ["ContactPoints", "read_contact_points"]

#: Metres per inch.
INCH = FT / 12.0

_UNIT_M = {"IN": INCH, "FT": FT, "M": 1.0}


@dataclass(frozen=True)
class ContactPoints:
    """Ground contact points in body axes relative to the CG.

    Attributes
    ----------
    names
        The contacts' names in the aircraft file (``"Nose Gear"``, ...).
    dx_m
        Offsets forward of the CG, m.
    dz_m
        Offsets below the CG, m (positive: below).
    """

    names: tuple[str, ...]
    dx_m: tuple[float, ...]
    dz_m: tuple[float, ...]

    def __post_init__(self) -> None:
        if not (len(self.names) == len(self.dx_m) == len(self.dz_m) > 0):
            raise ValueError("ContactPoints: names, dx_m and dz_m need one entry per point")

    def heights_m(self, h_cg_m: np.ndarray, theta_rad: np.ndarray) -> np.ndarray:
        """Height of every point above the runway, m, shape ``(samples, points)``, for CG
        heights ``h_cg_m`` (m) and pitch angles ``theta_rad`` (rad), wings level."""
        h = np.asarray(h_cg_m, float).reshape(-1, 1)
        th = np.asarray(theta_rad, float).reshape(-1, 1)
        dx = np.asarray(self.dx_m, float).reshape(1, -1)
        dz = np.asarray(self.dz_m, float).reshape(1, -1)
        return h + dx * np.sin(th) - dz * np.cos(th)

    def lowest_m(self, h_cg_m: np.ndarray, theta_rad: np.ndarray) -> np.ndarray:
        """Height of the lowest point above the runway at each sample, m."""
        return self.heights_m(h_cg_m, theta_rad).min(axis=1)


def _location_m(elem) -> tuple[float, float]:
    loc = elem.find("location")
    if loc is None:
        raise ValueError(f"contact {elem.get('name')!r} has no <location>")
    unit = (loc.get("unit") or "IN").upper()
    if unit not in _UNIT_M:
        raise ValueError(f"contact {elem.get('name')!r}: unit {unit!r}, allowed IN, FT, M")
    s = _UNIT_M[unit]
    return float(loc.findtext("x")) * s, float(loc.findtext("z")) * s


@lru_cache(maxsize=8)
def read_contact_points(
    aircraft: str = "737", root: str | Path | None = None, kind: str = "BOGEY"
) -> ContactPoints:
    """The ``kind`` contacts (``"BOGEY"``: the wheels) of a JSBSim aircraft relative to
    its CG in the landing configuration (a live executive's ``inertia/cg-*-in``)."""
    _, xml = model_xml(aircraft, root)
    contacts = [c for c in xml.iter("contact") if (c.get("type") or "").upper() == kind]
    if not contacts:
        raise ValueError(f"aircraft {aircraft!r}: no <contact type={kind!r}> in the file")
    fdm = landing_fdm(aircraft, root)
    set_initial_state(fdm, 1000.0, 70.0, 0.05, 0.05, throttle=0.5)
    x_cg, z_cg = fdm["inertia/cg-x-in"] * INCH, fdm["inertia/cg-z-in"] * INCH
    names, dx, dz = [], [], []
    for c in contacts:
        x, z = _location_m(c)
        names.append(str(c.get("name") or f"contact {len(names)}"))
        dx.append(-(x - x_cg))
        dz.append(-(z - z_cg))
    if not all(math.isfinite(v) for v in dx + dz):
        raise ValueError(f"aircraft {aircraft!r}: contact locations are not finite")
    return ContactPoints(tuple(names), tuple(dx), tuple(dz))
