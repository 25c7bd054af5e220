"""Independent validation of optimal approaches in JSBSim's nonlinear 6-DoF 737."""

from ocp.validate.replay import (
    JSBSIM_AIRCRAFT,
    Measurement,
    Replay,
    ReplayOptions,
    check_jsbsim_aircraft,
    plan_controls,
    replay,
)

__all__ = [
    "JSBSIM_AIRCRAFT",
    "Measurement",
    "Replay",
    "ReplayOptions",
    "check_jsbsim_aircraft",
    "plan_controls",
    "replay",
]
