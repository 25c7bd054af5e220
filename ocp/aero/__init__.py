"""Exact aerodynamic sources (JSBSim, DATCOM, user tables) and the Kriging database."""

from ocp.aero.base import AeroSource
from ocp.aero.datcom import DatcomParseError, parse_datcom, read_datcom
from ocp.aero.sources import CallableSource, DatcomSource, TableSource
from ocp.model.aero_box import COEFFICIENTS, INPUTS, AeroBox

__all__ = [
    "AeroBox",
    "AeroSource",
    "COEFFICIENTS",
    "CallableSource",
    "DatcomParseError",
    "DatcomSource",
    "INPUTS",
    "TableSource",
    "parse_datcom",
    "read_datcom",
]
