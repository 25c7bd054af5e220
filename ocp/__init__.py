"""Flight physics and optimal control of landing approaches.

Public entry points (import the submodules for the rest)::

    from ocp import load_scenario, build_landing_ocp   # scenario -> landing OCP
    from ocp import LongitudinalDynamics, trim_glide, Simulator
"""

from ocp.config import ConfigError
from ocp.jsbsim.b737 import default_aircraft
from ocp.landing.recipe import LandingSetup, build_landing_ocp
from ocp.landing.solution import LandingSolution, Resimulation
from ocp.model.aircraft import Aircraft, Limits, aircraft_from_toml
from ocp.model.dynamics import (
    CONTROL_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    LongitudinalDynamics,
    state_from_paper_variables,
)
from ocp.model.objectives import Objectives, ObjectiveSpec, objectives
from ocp.model.simulate import ControlHistory, Simulator, simulate
from ocp.model.trajectory import Trajectory
from ocp.model.trim import TrimResult, trim_glide
from ocp.scenario import Scenario, load_scenario

__all__ = [
    "Aircraft",
    "CONTROL_NAMES",
    "ConfigError",
    "ControlHistory",
    "LandingSetup",
    "LandingSolution",
    "Limits",
    "LongitudinalDynamics",
    "OUTPUT_NAMES",
    "ObjectiveSpec",
    "Objectives",
    "STATE_NAMES",
    "Scenario",
    "Simulator",
    "Resimulation",
    "Trajectory",
    "TrimResult",
    "aircraft_from_toml",
    "build_landing_ocp",
    "default_aircraft",
    "load_scenario",
    "objectives",
    "simulate",
    "state_from_paper_variables",
    "trim_glide",
]
