"""Replay of a planned approach in JSBSim's nonlinear 6-DoF Boeing 737.

The plan is a :class:`~ocp.model.trajectory.Trajectory` (the optimizer's solution): its initial
state starts JSBSim, its elevator and throttle histories drive JSBSim (open loop, or with
a tracking controller added, see :mod:`ocp.validate.closed_loop`), and the wind field that
the optimizer used is evaluated at JSBSim's *current* position at every step.

Frames (``docs/results/validation.md``): the aircraft flies due north (heading 0) along a meridian
from ``(lat, lon)``; our along-track ``x`` is north, so ``Wx`` maps onto JSBSim's
``atmosphere/wind-north-fps`` and the updraft ``Wh`` onto ``wind-down-fps = -Wh``.  Flying
north, the Coriolis acceleration of the rotating Earth is purely lateral; at the default
geodetic latitude of 45 deg the effective gravity (gravitation minus centrifugal) is within
0.03 % of the model's ``g0``.

Step order (JSBSim 1.3 integrates first, then evaluates the models at the new state):
before run ``k`` the controls for ``t_k`` and the wind at the position predicted for
``t_k`` (``x_{k-1} + vx dt``, an error below 1e-4 m/s of wind) are written; after the run
the state and every force are consistent at ``t_k``.  ``x`` is the trapezoidal integral of
the north ground speed.  ``acc_x``, ``acc_z`` are central differences of the NED ground
velocity at the JSBSim rate (Earth-frame accelerations, as in the 3-DoF model); the value
at ``t = 0`` is taken two steps (1/60 s) later, past the integrator's start-up jump.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.jsbsim.engine import read_thrust
from ocp.jsbsim.fdm import (
    FT,
    freeze_fuel,
    make_fdm,
    num_engines,
    set_controls,
    set_landing_configuration,
    start_engines,
)
from ocp.model.dynamics import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
from ocp.model.integrator import spool_history
from ocp.model.simulate import ControlHistory
from ocp.model.trajectory import Trajectory

__all__ = [
    "DEFAULT_LAT_DEG",
    "ENGINE_COMMANDS",
    "JSBSIM_AIRCRAFT",
    "ReplayOptions",
    "Replay",
    "Measurement",
    "check_jsbsim_aircraft",
    "plan_controls",
    "replay",
    "engine_n2_range",
    "n2_command",
]

#: The scenario's ``aircraft.model`` of the JSBSim 737 (the only aircraft JSBSim flies here).
JSBSIM_AIRCRAFT = "jsbsim:737"

LBF = 4.4482216152605  # N per pound force
LB = 0.45359237  # kg per pound mass
PSF = 47.88025898  # Pa per pound per square foot

#: Replay latitude (deg, geodetic) at which JSBSim's apparent gravity at 190 m and 72 m/s
#: (the middle of the default approach) equals ``g0``, as
#: :func:`ocp.validate.gravity.apparent_gravity` measures it (per latitude and along the
#: approach's heights: ``docs/results/validation.md``, block ``validation-latitude``).
DEFAULT_LAT_DEG = 47.0

#: Values of ``ReplayOptions.engine_command``.
ENGINE_COMMANDS = ("n2", "throttle")


def check_jsbsim_aircraft(aircraft: Any) -> None:
    """Refuse a plan made for another aircraft than JSBSim's 737.

    Parameters
    ----------
    aircraft
        A scenario's ``aircraft.model`` string (``"jsbsim:737"`` or a TOML path) or an
        :class:`~ocp.model.aircraft.Aircraft`.

    Raises
    ------
    ValueError
        Naming the aircraft, when it is not the JSBSim 737.
    """
    if isinstance(aircraft, str):
        if aircraft == JSBSIM_AIRCRAFT:
            return
        name = aircraft
    else:
        src = str(getattr(aircraft, "source", ""))
        name = str(getattr(aircraft, "name", aircraft))
        if src.replace("\\", "/").endswith("aircraft/737/737.xml"):
            return
    raise ValueError(
        f"aircraft {name!r}: the solution was made for another aircraft than JSBSim's 737 "
        f"({JSBSIM_AIRCRAFT!r}); a JSBSim replay would validate a different aircraft "
        "(see docs/results/validation.md, 'Validating your own aircraft')"
    )


#: JSBSim's ``atmosphere/turb-type`` of the MIL-F-8785C Dryden model.
DRYDEN_MILSPEC = 3
#: Its probability-of-exceedance index above 2000 ft (moderate); the approach flies below
#: 1000 ft, where only the 20 ft wind speed sets the intensities.
MILSPEC_SEVERITY = 3


@dataclass(frozen=True)
class ReplayOptions:
    """Settings of a JSBSim replay.

    Attributes
    ----------
    dt
        JSBSim integration step, s (default 1/120).
    output_every
        Record one output sample every this many steps (12: 0.1 s).
    lat_deg, lon_deg
        Geodetic latitude and longitude of the initial point, deg; the flight goes north.
    wind_scale
        Multiplier of the wind field (0: still air).
    elevator_cmd_per_rad
        Elevator position (rad) to ``fcs/elevator-cmd-norm`` (737: 1/0.3); the command
        is clipped to [-1, 1].
    aircraft, root
        JSBSim aircraft folder and root (default: the 737 of the ``jsbsim`` wheel).
    engine_command
        ``"n2"``: command the plan's N2norm history (see the module docstring and
        :func:`n2_command`); ``"throttle"``: the plan's throttle.
    turbulence_w20_mps
        JSBSim's own turbulence (MIL-F-8785C Dryden, ``atmosphere/turb-type`` 3) with
        this wind speed at 20 ft, m/s, on top of the wind field; 0: smooth air.  The
        standard's light, moderate and severe levels are 15, 30 and 45 kt (7.7, 15.4 and
        23.2 m/s); below 1000 ft the Dryden intensities depend on it alone.
    random_seed
        JSBSim's random seed (``atmosphere/randomseed``): the turbulence of one seed is
        the same in every flight.
    """

    dt: float = 1.0 / 120.0
    output_every: int = 12
    lat_deg: float = DEFAULT_LAT_DEG
    lon_deg: float = 0.0
    wind_scale: float = 1.0
    elevator_cmd_per_rad: float = 1.0 / 0.3
    aircraft: str = "737"
    root: str | None = None
    engine_command: str = "n2"
    turbulence_w20_mps: float = 0.0
    random_seed: int = 0

    def __post_init__(self) -> None:
        if self.engine_command not in ENGINE_COMMANDS:
            raise ValueError(
                f"ReplayOptions.engine_command = {self.engine_command!r}: allowed {ENGINE_COMMANDS}"
            )
        if not (0.0 < self.dt <= 0.02):
            raise ValueError(f"ReplayOptions.dt = {self.dt} s: allowed (0, 0.02]")
        if not (isinstance(self.output_every, int) and 1 <= self.output_every <= 10000):
            raise ValueError(f"ReplayOptions.output_every = {self.output_every}: allowed 1..10000")
        if not (-80.0 <= self.lat_deg <= 80.0):
            raise ValueError(f"ReplayOptions.lat_deg = {self.lat_deg}: allowed [-80, 80] deg")
        if not (-180.0 <= self.lon_deg <= 180.0):
            raise ValueError(f"ReplayOptions.lon_deg = {self.lon_deg}: allowed [-180, 180] deg")
        if not (math.isfinite(self.wind_scale) and 0.0 <= self.wind_scale <= 10.0):
            raise ValueError(f"ReplayOptions.wind_scale = {self.wind_scale}: allowed [0, 10]")
        if not (math.isfinite(self.turbulence_w20_mps) and 0.0 <= self.turbulence_w20_mps <= 30.0):
            raise ValueError(
                f"ReplayOptions.turbulence_w20_mps = {self.turbulence_w20_mps}: allowed [0, 30]"
            )
        if not (isinstance(self.random_seed, int) and 0 <= self.random_seed < 2**31):
            raise ValueError(f"ReplayOptions.random_seed = {self.random_seed}: allowed 0..2^31-1")
        if not (self.elevator_cmd_per_rad > 0.0):
            raise ValueError(
                f"ReplayOptions.elevator_cmd_per_rad = {self.elevator_cmd_per_rad}: must be > 0"
            )


@dataclass(frozen=True)
class Measurement:
    """What a controller sees at one JSBSim step (SI units, radians).

    ``x`` along track, ``h`` CG height above ground, ``vx``/``vh`` ground velocity (north,
    up), ``theta``, ``q``, ``V`` true airspeed, ``alpha``, ``power`` (N2norm).
    """

    t: float
    x: float
    h: float
    vx: float
    vh: float
    theta: float
    q: float
    V: float
    alpha: float
    power: float


#: ``law(t, measurement, u_feedforward) -> (delta_e, throttle)``
ControlLaw = Callable[[float, Measurement, np.ndarray], tuple[float, float]]


@dataclass(frozen=True)
class Replay:
    """A JSBSim replay.

    Attributes
    ----------
    trajectory
        Named series on the output grid (states, controls, outputs as the 3-DoF model).
    weight_kg
        JSBSim's mass at the start and end of the replay (fuel frozen: equal), kg.
    sim_time_s
        JSBSim's simulation time at the end, s.
    jsbsim_distance_m
        JSBSim's own ``position/distance-from-start-mag-mt`` at the end (cross-check
        of the integrated ``x``), m.
    """

    trajectory: Trajectory
    weight_kg: tuple[float, float]
    sim_time_s: float
    jsbsim_distance_m: float


def engine_n2_range(aircraft: str = "737", root: str | None = None) -> tuple[float, float]:
    """``(idleN2, maxN2)`` (%) of the aircraft's turbine, read from the installed files."""
    root_dir = Path(root) if root is not None else Path(jsbsim.get_default_root_dir())
    xml = ET.parse(root_dir / "aircraft" / aircraft / f"{aircraft}.xml").getroot()
    eng = xml.find("propulsion/engine")
    if eng is None:
        raise ValueError(f"aircraft {aircraft!r}: no engine")
    e = ET.parse(root_dir / "engine" / f"{eng.get('file')}.xml").getroot()
    return float(e.findtext("idlen2")), float(e.findtext("maxn2"))


def plan_controls(plan: Trajectory, per_interval: int = 12) -> ControlHistory:
    """The plan's elevator and throttle as a dense piecewise-linear history.

    A Hermite-Simpson solution lists nodes and interval midpoints (an odd number of samples
    with every odd sample at the middle of its neighbours); its controls are quadratic in
    each interval (``ocp.landing.solution.control_history``): the three samples of an
    interval give the rates at its ends, and :meth:`ControlHistory.from_rates` integrates
    them, ``per_interval`` samples an interval, reproducing the samples exactly.  Other
    grids are interpolated linearly.  Duplicate times are dropped.
    """
    t = np.asarray(plan.t, float) - float(plan.t[0])
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    t, u = t[keep], np.asarray(plan.controls, float)[keep]
    n = t.size
    hs = (
        n >= 3
        and n % 2 == 1
        and np.allclose(t[1::2], 0.5 * (t[0:-1:2] + t[2::2]), rtol=0.0, atol=1e-9)
    )
    if not hs:
        return ControlHistory(t, u, kind="linear")
    u0, um, u1 = u[0:-1:2], u[1::2], u[2::2]
    H = (t[2::2] - t[0:-1:2])[:, None]
    # The parabola through s = 0, H/2, H: slopes of the chord (A) and of the first half (B).
    A, B = (u1 - u0) / H, (um - u0) / H
    return ControlHistory.from_rates(
        t[0::2], u[0::2], 4.0 * B - A, per_interval, rates_end=3.0 * A - 4.0 * B
    )


def n2_command(
    plan: Trajectory, thrust: Any, dt: float = 1.0 / 120.0, controls: ControlHistory | None = None
) -> ControlHistory:
    """The plan's controls with the throttle replaced by the plan's N2norm history.

    The plan's engine state is integrated (classical RK4, step ``dt``,
    :func:`ocp.model.integrator.spool_history`) from ``power(0)`` with the plan's own spool
    model (:func:`ocp.model.dynamics.spool_rate`: ``thrust.power_rate(power, throttle, h)``,
    or the first-order lag of ``tau_up_s``/``tau_down_s``) driven by the plan's throttle
    along the plan's altitude.  Commanded as throttle in JSBSim (N2 target = idleN2 + command *
    range), it makes FGTurbine's rate-limited ``Seek`` reproduce that N2 history: the
    smoothed rate never exceeds the exact one.  How closely JSBSim's N2norm follows the
    plan's with this command and with the plan's throttle flown literally, on the default
    plan: ``docs/results/validation.md``, block ``validation-inputs``.

    Parameters
    ----------
    plan
        The optimizer's trajectory.
    thrust
        The plan aircraft's thrust model (``Aircraft.thrust``).
    dt
        Integration and output step, s.
    controls
        The plan's controls; default :func:`plan_controls` of the plan.

    Returns
    -------
    ControlHistory
        ``(delta_e, N2norm command)`` sampled every ``dt``, shape (n, 2).
    """
    u = controls or plan_controls(plan)
    t_plan = np.asarray(plan.t, float) - float(plan.t[0])
    T = float(t_plan[-1])
    n = max(int(math.ceil(T / dt - 1e-9)), 1)
    t = np.linspace(0.0, T, n + 1)
    h = np.interp(t, t_plan, np.asarray(plan["h"], float))
    U = np.asarray(u(t), float)
    ps = spool_history(thrust, float(plan.states[0, 6]), t, U[:, 1], h)
    return ControlHistory(t, np.column_stack([U[:, 0], ps]), kind="linear")


def set_turbulence(fdm: Any, w20_mps: float, seed: int) -> None:
    """JSBSim's random seed, and its Dryden turbulence at ``w20_mps`` (m/s at 20 ft; 0:
    none) on top of the wind the replay sets."""
    fdm["atmosphere/randomseed"] = int(seed)
    if w20_mps > 0.0:
        fdm["atmosphere/turb-type"] = DRYDEN_MILSPEC
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20_mps / FT
        fdm["atmosphere/turbulence/milspec/severity"] = MILSPEC_SEVERITY


def _initial_conditions(fdm, plan: Trajectory, opts: ReplayOptions, de0: float) -> None:
    s0 = plan.states[0]
    _, h0, vx0, vh0, th0, q0, p0 = (float(v) for v in s0)
    if not (h0 > 0.0 and vx0 > 1.0):
        raise ValueError(f"plan initial state h = {h0} m, vx = {vx0} m/s: need h > 0, vx > 1")
    cmd_lim = 1.0 / opts.elevator_cmd_per_rad
    set_controls(
        fdm,
        float(np.clip(de0, -cmd_lim, cmd_lim)),
        float(np.clip(p0, 0.0, 1.0)),
        opts.elevator_cmd_per_rad,
    )
    # Order: position, altitude, speed (NED ground velocity, heading north), angles, rates.
    fdm["ic/lat-geod-deg"] = opts.lat_deg
    fdm["ic/long-gc-deg"] = opts.lon_deg
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = h0 / FT
    fdm["ic/psi-true-rad"] = 0.0
    fdm["ic/vn-fps"] = vx0 / FT
    fdm["ic/ve-fps"] = 0.0
    fdm["ic/vd-fps"] = -vh0 / FT
    fdm["ic/phi-rad"] = 0.0
    fdm["ic/theta-rad"] = th0
    fdm["ic/p-rad_sec"] = 0.0
    fdm["ic/q-rad_sec"] = q0
    fdm["ic/r-rad_sec"] = 0.0
    if not fdm.run_ic():
        raise RuntimeError("JSBSim run_ic() failed")


def replay(
    plan: Trajectory,
    wind: Any = None,
    options: ReplayOptions | None = None,
    controls: ControlHistory | None = None,
    law: ControlLaw | None = None,
    duration: float | None = None,
    label: str = "JSBSim",
    thrust: Any = None,
) -> Replay:
    """Fly a plan in JSBSim's 737 with its controls (and an optional control law).

    Parameters
    ----------
    plan
        The optimizer's trajectory; its first sample is the initial state (``x``, ``h``,
        ground velocity, ``theta``, ``q``; the engines start spooled at ``power``).
    wind
        Wind field with ``wind(x, h) -> (Wx, Wh)`` on floats (the OCP's field); ``None``
        for still air.
    options
        :class:`ReplayOptions`.
    controls
        Feed-forward controls; default by ``options.engine_command``: the plan's
        elevator with :func:`n2_command` (``"n2"``) or :func:`plan_controls`
        (``"throttle"``).
    law
        Optional ``law(t, measurement, u_ff) -> (delta_e, throttle)`` replacing the
        feed-forward (e.g. :class:`~ocp.validate.closed_loop.TrackingController`).
    duration
        Seconds to fly; default the plan's horizon.
    label
        Trajectory label.
    thrust
        The plan aircraft's thrust model for :func:`n2_command`; default read from the
        JSBSim files (:func:`ocp.jsbsim.engine.read_thrust`).

    Returns
    -------
    Replay
    """
    opts = options or ReplayOptions()
    if controls is not None:
        u_ff = controls
    elif opts.engine_command == "n2":
        if thrust is None:
            fdm0 = make_fdm(opts.aircraft, opts.root, opts.dt)
            thrust = read_thrust(fdm0, opts.aircraft, opts.root)
        u_ff = n2_command(plan, thrust, opts.dt)
    else:
        u_ff = plan_controls(plan)
    T = float(plan.t[-1] - plan.t[0]) if duration is None else float(duration)
    if not (math.isfinite(T) and T > 0.0):
        raise ValueError(f"duration = {duration}: must be > 0 s")
    n_steps = int(round(T / opts.dt))
    idle_n2, max_n2 = engine_n2_range(opts.aircraft, opts.root)
    cmd_lim = 1.0 / opts.elevator_cmd_per_rad

    fdm = make_fdm(opts.aircraft, opts.root, opts.dt)
    set_turbulence(fdm, opts.turbulence_w20_mps, opts.random_seed)
    set_landing_configuration(fdm)
    freeze_fuel(fdm)
    start_engines(fdm)
    fdm.set_sim_time(0.0)
    _initial_conditions(fdm, plan, opts, float(u_ff(0.0)[0]))
    ne = num_engines(fdm)
    ws = opts.wind_scale

    def wind_at(x: float, h: float) -> tuple[float, float]:
        if wind is None or ws == 0.0:
            return 0.0, 0.0
        wx, wh = wind.wind(x, h)
        return ws * float(wx), ws * float(wh)

    def set_wind(x: float, h: float) -> None:
        wx, wh = wind_at(x, h)
        fdm["atmosphere/wind-north-fps"] = wx / FT
        fdm["atmosphere/wind-east-fps"] = 0.0
        fdm["atmosphere/wind-down-fps"] = -wh / FT

    x = float(plan.states[0, 0])
    set_wind(x, float(plan.states[0, 1]))
    # Evaluate the models at t = 0 with the wind (no integration): forces consistent.
    fdm.suspend_integration()
    fdm.run()
    fdm.resume_integration()
    w0 = fdm["inertia/weight-lbs"] * LB

    fine_t, fine_vx, fine_vh = [], [], []
    rows: list[list[float]] = []

    p_start = float(np.clip(plan.states[0, 6], 0.0, 1.0))

    def read(t: float, x: float, rec: bool) -> Measurement:
        vx = fdm["velocities/v-north-fps"] * FT
        vh = -fdm["velocities/v-down-fps"] * FT
        fine_t.append(t)
        fine_vx.append(vx)
        fine_vh.append(vh)
        m = Measurement(
            t=t,
            x=x,
            h=fdm["position/h-agl-ft"] * FT,
            vx=vx,
            vh=vh,
            theta=fdm["attitude/theta-rad"],
            q=fdm["velocities/q-rad_sec"],
            V=fdm["velocities/vt-fps"] * FT,
            alpha=fdm["aero/alpha-rad"],
            # run_ic() spools the engines to the IC throttle (thrust steady) but shows
            # N2 only after the first integrated step: use the IC throttle at t = 0.
            power=p_start
            if not fine_t[:-1]
            else (fdm["propulsion/engine[0]/n2"] - idle_n2) / (max_n2 - idle_n2),
        )
        if rec:
            qbar = fdm["aero/qbar-psf"] * PSF
            S = fdm["metrics/Sw-sqft"] * FT**2
            c = fdm["metrics/cbarw-ft"] * FT
            lift = fdm["forces/fwz-aero-lbs"] * LBF
            drag = fdm["forces/fwx-aero-lbs"] * LBF
            thrust = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(ne)) * LBF
            wx = fdm["atmosphere/wind-north-fps"] * FT
            wh = -fdm["atmosphere/wind-down-fps"] * FT
            mass = fdm["inertia/weight-lbs"] * LB
            a = m.alpha
            rows.append(
                [
                    t,
                    m.x,
                    m.h,
                    m.vx,
                    m.vh,
                    m.theta,
                    m.q,
                    m.power,
                    fdm["fcs/elevator-pos-rad"],
                    fdm["fcs/throttle-cmd-norm[0]"],
                    a,
                    m.V,
                    fdm["velocities/mach"],
                    math.atan2(vh - wh, vx - wx),
                    math.atan2(vh, vx),
                    0.0,
                    0.0,
                    0.0,
                    (lift * math.cos(a) + drag * math.sin(a)) / (mass * 9.80665),
                    wx,
                    wh,
                    thrust,
                    qbar,
                    lift / (qbar * S),
                    drag / (qbar * S),
                    fdm["moments/m-aero-lbsft"] * LBF * FT / (qbar * S * c),
                    fdm["aero/alphadot-rad_sec"],
                ]
            )
        return m

    meas = read(0.0, x, True)
    vx_prev = meas.vx
    for k in range(1, n_steps + 1):
        t = k * opts.dt
        set_wind(x + meas.vx * opts.dt, meas.h + meas.vh * opts.dt)
        u = np.asarray(u_ff(t), float)
        if law is not None:
            u = np.asarray(law(t, meas, u), float)
        de = float(np.clip(u[0], -cmd_lim, cmd_lim))
        th = float(np.clip(u[1], 0.0, 1.0))
        set_controls(fdm, de, th, opts.elevator_cmd_per_rad)
        fdm.run()
        vx_new = fdm["velocities/v-north-fps"] * FT
        x += 0.5 * (vx_prev + vx_new) * opts.dt
        vx_prev = vx_new
        meas = read(t, x, k % opts.output_every == 0 or k == n_steps)
        # stop far below ground or once the state diverged (after a crash JSBSim's ground
        # reactions can give NaN); a sum is not finite when any term is not (0.6 us)
        finite = math.isfinite(
            meas.x + meas.h + meas.vx + meas.vh + meas.theta + meas.q + meas.V + meas.alpha
        )
        if not (meas.h > -50.0 and finite):
            break
    sim_time = fdm.get_sim_time()
    w1 = fdm["inertia/weight-lbs"] * LB
    dist = fdm["position/distance-from-start-mag-mt"]

    Y = np.array(rows)
    ft = np.array(fine_t)
    ax = np.gradient(np.array(fine_vx), ft)
    az = np.gradient(np.array(fine_vh), ft)
    if ft.size > 3:
        # The first JSBSim step after run_ic() carries a start-up jump of the ground
        # velocity (~2 mm/s, multistep integrator start): take t = 0 two steps later.
        ax[:2], az[:2] = ax[2], az[2]
    idx = np.searchsorted(ft, Y[:, 0] - 1e-9)
    ns, nc = len(STATE_NAMES), len(CONTROL_NAMES)
    Yo = Y[:, 1 + ns + nc :]
    io = OUTPUT_NAMES.index
    Yo[:, io("acc_x")] = ax[idx]
    Yo[:, io("acc_z")] = az[idx]
    Yo[:, io("acc")] = np.hypot(ax[idx], az[idx])
    traj = Trajectory(
        t=Y[:, 0],
        states=Y[:, 1 : 1 + ns],
        controls=Y[:, 1 + ns : 1 + ns + nc],
        outputs=Yo,
        label=label,
    )
    return Replay(traj, (w0, w1), float(sim_time), float(dist))
