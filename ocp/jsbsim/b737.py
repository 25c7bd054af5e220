"""The JSBSim Boeing 737 (shipped in the ``jsbsim`` wheel) as a symbolic aircraft model.

Every number comes from the installed JSBSim files at run time (they are GPL): the
aerodynamic tables (:mod:`ocp.jsbsim.aero`) and the CFM56 turbine
(:mod:`ocp.jsbsim.engine`) from the XML (``xml.etree``), mass, inertia and centre of
gravity (with fuel) from a live, quiet JSBSim executive.  Nothing is copied into this
repository.  Model equations, smoothing errors and sign conventions are in
``docs/reference/aircraft.md``.

:func:`load_jsbsim_737` assembles the :class:`~ocp.model.aircraft.Aircraft`;
:func:`default_aircraft` is the project's built-in aircraft (the same 737).
"""

from __future__ import annotations

import math
from pathlib import Path

import jsbsim

from ocp.jsbsim.aero import LANDING_CONFIG, read_aero
from ocp.jsbsim.engine import read_thrust
from ocp.jsbsim.fdm import FT, LB, SLUGFT2, landing_fdm, set_initial_state
from ocp.jsbsim.tables import model_xml
from ocp.model.aircraft import Aircraft, Limits

__all__ = [
    "default_aircraft",
    "elevator_range_rad",
    "load_jsbsim_737",
]


def elevator_range_rad(aircraft: str = "737", root: str | Path | None = None) -> float:
    """Half-range (rad) of the FCS component whose output is ``fcs/elevator-pos-rad``."""
    _, xml = model_xml(aircraft, root)
    for comp in xml.iter("aerosurface_scale"):
        if (comp.findtext("output") or "").strip() == "fcs/elevator-pos-rad":
            lo = float(comp.findtext("range/min"))
            hi = float(comp.findtext("range/max"))
            if not math.isclose(-lo, hi):
                raise ValueError(f"elevator range ({lo}, {hi}) is not symmetric")
            return hi
    raise ValueError(f"aircraft {aircraft!r}: no aerosurface_scale -> fcs/elevator-pos-rad")


def load_jsbsim_737(root: str | Path | None = None, aircraft: str = "737") -> Aircraft:
    """The JSBSim 737 in the landing configuration (flaps full, gear down) as an Aircraft.

    Mass, Iyy and the CG (with the fuel of the model's tanks, which JSBSim adds to the
    inertia as point masses) are read from a live JSBSim executive; the tables from
    the XML.  Limits: see ``docs/reference/aircraft.md``.
    """
    fdm = landing_fdm(aircraft, root)
    set_initial_state(fdm, 1000.0, 70.0, 0.05, 0.05, throttle=0.5)
    aero = read_aero(fdm, aircraft, root)
    thrust = read_thrust(fdm, aircraft, root)
    de_max = elevator_range_rad(aircraft, root)
    root_dir, xml = model_xml(aircraft, root)
    mb = xml.find("mass_balance")
    limits = Limits(
        alpha_max_rad=0.20,
        alpha_min_rad=-0.10,
        delta_e_min_rad=-de_max,
        delta_e_max_rad=de_max,
        delta_e_rate_max_rad_s=0.35,
        throttle_min=0.0,
        throttle_max=1.0,
        throttle_rate_max_per_s=0.5,
    )
    return Aircraft(
        name=f"JSBSim {aircraft} (landing configuration)",
        mass_kg=fdm["inertia/weight-lbs"] * LB,
        iyy_kgm2=fdm["inertia/iyy-slugs_ft2"] * SLUGFT2,
        wing_area_m2=fdm["metrics/Sw-sqft"] * FT**2,
        chord_m=aero.chord_m,
        span_m=aero.span_m,
        aero=aero,
        thrust=thrust,
        limits=limits,
        source=str(root_dir / "aircraft" / aircraft / f"{aircraft}.xml"),
        elevator_cmd_per_rad=1.0 / de_max,
        metadata={
            "jsbsim_version": jsbsim.__version__,
            "cg_x_in": fdm["inertia/cg-x-in"],
            "cg_z_in": fdm["inertia/cg-z-in"],
            "aerorp_x_in": fdm["metrics/aero-rp-x-in"],
            "aerorp_z_in": fdm["metrics/aero-rp-z-in"],
            "empty_weight_lbs": float(mb.findtext("emptywt")),
            "weight_lbs": fdm["inertia/weight-lbs"],
            "iyy_slugft2": fdm["inertia/iyy-slugs_ft2"],
            "configuration": dict(LANDING_CONFIG),
        },
    )


def default_aircraft() -> Aircraft:
    """The built-in default: the Boeing 737 of the installed ``jsbsim`` package."""
    return load_jsbsim_737()
