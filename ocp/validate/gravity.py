"""JSBSim's apparent gravity along a north-going flight: the constant the 3-DoF model's
``g0`` stands for in a replay (``docs/results/validation.md``)."""

from __future__ import annotations

import math

import numpy as np

from ocp.jsbsim.fdm import (
    FT,
    LB,
    LBF,
    freeze_fuel,
    make_fdm,
    set_controls,
    set_landing_configuration,
    start_engines,
)
from ocp.validate.replay import ReplayOptions

__all__ = ["apparent_gravity"]


def apparent_gravity(
    lat_deg: float, h_m: float = 190.0, V_mps: float = 72.0, options: ReplayOptions | None = None
) -> float:
    """JSBSim's apparent vertical gravity (m/s^2) flying north at ``lat_deg``.

    Flies the landing-configured aircraft north (level attitude, 3 % descent) for 2 s and
    averages ``dv_down/dt - F_down/m`` (``F`` the total non-gravitational force from
    ``forces/fb[xz]-total-lbs``): gravitation minus centrifugal, plus the Earth-curvature
    term ``V^2/R`` of a north-going flight (Coriolis is lateral).  The 3-DoF model's
    counterpart is ``g0``.
    """
    opts = options or ReplayOptions()
    if not (-80.0 <= lat_deg <= 80.0):
        raise ValueError(f"lat_deg = {lat_deg}: allowed [-80, 80] deg")
    fdm = make_fdm(opts.aircraft, opts.root, opts.dt)
    set_landing_configuration(fdm)
    freeze_fuel(fdm)
    start_engines(fdm)
    set_controls(fdm, 0.0, 0.45, opts.elevator_cmd_per_rad)
    fdm["ic/lat-geod-deg"] = lat_deg
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = h_m / FT
    fdm["ic/psi-true-rad"] = 0.0
    fdm["ic/vn-fps"] = V_mps / FT
    fdm["ic/vd-fps"] = 0.03 * V_mps / FT
    fdm["ic/theta-rad"] = 0.0
    if not fdm.run_ic():
        raise RuntimeError("JSBSim run_ic() failed")
    vd, fd = [], []
    for _ in range(int(round(2.0 / opts.dt))):
        fdm.run()
        m = fdm["inertia/weight-lbs"] * LB
        th = fdm["attitude/theta-rad"]
        fx = fdm["forces/fbx-total-lbs"] * LBF / m
        fz = fdm["forces/fbz-total-lbs"] * LBF / m
        vd.append(fdm["velocities/v-down-fps"] * FT)
        fd.append(-math.sin(th) * fx + math.cos(th) * fz)
    a = np.gradient(np.array(vd), opts.dt)
    return float(np.mean((a - np.array(fd))[10:-10]))
