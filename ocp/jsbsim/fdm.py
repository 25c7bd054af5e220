"""A safe, quiet JSBSim executive for evaluation and replay.

JSBSim aircraft files may declare ``<input port=...>`` (the 737 of the ``jsbsim`` wheel
opens a telnet property server on TCP 5137 and a UDP input on 5139, bound to all
interfaces) and ``<output>`` sockets or files.  They are created lazily, at the first
``run_ic()``.  :func:`make_fdm` loads the model and disables both input and output
*before* any ``run_ic()``, so landing-opt never opens a socket or writes a file.

Pitfalls handled here (see ``docs/reference/aircraft.md``):

* sockets: ``disable_input()`` / ``disable_output()`` right after ``load_model``;
* console chatter: the start-up banner is printed through JSBSim's logger in the
  constructor, before ``set_debug_level(0)`` can act; a null logger is installed while
  the executive is built and loaded, then the previous logger is restored;
* initial conditions: set position, then altitude, then speed, then angles (each
  ``ic/`` setter recomputes the others from what is already set), then ``run_ic()``;
* flaps and gear: the kinematic components move at their scheduled rate (seconds);
  :func:`set_landing_configuration` writes the positions as well as the commands;
* the trim routine moves ``fcs/pitch-trim-cmd-norm``, not ``fcs/elevator-cmd-norm``;
  :func:`set_initial_state` resets the trim command when it sets an elevator position;
* engines start "off": :func:`start_engines` sets ``propulsion/set-running``.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from pathlib import Path

import jsbsim

__all__ = [
    "FT",
    "KT",
    "LB",
    "LBF",
    "SLUGFT2",
    "IN",
    "make_fdm",
    "landing_fdm",
    "quiet_jsbsim",
    "set_landing_configuration",
    "start_engines",
    "freeze_fuel",
    "set_initial_state",
    "set_controls",
    "num_engines",
    "trim",
]

FT = 0.3048  # metres per foot
KT = 1852.0 / 3600.0  # metres per second per knot
LB = 0.45359237  # kg per pound mass
LBF = 4.4482216152605  # N per pound force
SLUGFT2 = 14.59390294 * FT**2  # kg m^2 per slug ft^2
IN = 0.0254  # m per inch


class _NullLogger(jsbsim.FGLogger):  # type: ignore[misc]
    """A JSBSim logger that drops every record."""

    def set_level(self, level):  # noqa: D102
        pass

    def file_location(self, filename, line):  # noqa: D102
        pass

    def message(self, message):  # noqa: D102
        pass

    def format(self, format):  # noqa: D102
        pass

    def flush(self):  # noqa: D102
        pass


@contextlib.contextmanager
def quiet_jsbsim() -> Iterator[None]:
    """Silence JSBSim's logger inside the block (no-op on JSBSim without loggers)."""
    if not (hasattr(jsbsim, "set_logger") and hasattr(jsbsim, "get_logger")):
        yield
        return
    previous = jsbsim.get_logger()
    jsbsim.set_logger(_NullLogger())
    try:
        yield
    finally:
        jsbsim.set_logger(previous)


def make_fdm(
    aircraft: str = "737", root: str | Path | None = None, dt: float = 1.0 / 120.0
) -> jsbsim.FGFDMExec:
    """Load a JSBSim aircraft with input and output disabled before any ``run_ic``.

    Parameters
    ----------
    aircraft
        Aircraft folder name under ``<root>/aircraft``.
    root
        JSBSim root directory; default: the data shipped in the ``jsbsim`` wheel.
    dt
        Integration time step, s.

    Returns
    -------
    jsbsim.FGFDMExec
        Quiet executive (debug level 0) that never opens sockets or output files.
    """
    if not (0.0 < dt <= 0.1):
        raise ValueError(f"dt = {dt} s: must be in (0, 0.1]")
    root_dir = str(root) if root is not None else jsbsim.get_default_root_dir()
    xml = Path(root_dir) / "aircraft" / aircraft / f"{aircraft}.xml"
    if not xml.is_file():
        raise ValueError(f"aircraft {aircraft!r}: no model file {xml}")
    with quiet_jsbsim():
        fdm = jsbsim.FGFDMExec(root_dir)
        fdm.set_debug_level(0)
        if not fdm.load_model(aircraft):
            raise ValueError(f"aircraft {aircraft!r}: JSBSim could not load {xml}")
        # Must precede the first run_ic(): that is when the sockets would be opened.
        fdm.disable_input()
        fdm.disable_output()
    fdm.set_dt(dt)
    return fdm


def set_landing_configuration(fdm: jsbsim.FGFDMExec, flaps: float = 1.0, gear: float = 1.0) -> None:
    """Flaps and gear commanded AND positioned (no kinematic travel); spoilers retracted.

    The kinematic "Flaps Control" takes seconds to travel; writing the output property
    puts the surface at its command at once (JSBSim keeps the written value, the
    kinematic only moves when command and position differ).
    """
    for name, value in (("flaps", flaps), ("gear", gear)):
        if not (0.0 <= value <= 1.0):
            raise ValueError(f"{name} = {value}: must be in [0, 1]")
    fdm["fcs/flap-cmd-norm"] = flaps
    fdm["fcs/flap-pos-norm"] = flaps
    fdm["gear/gear-cmd-norm"] = gear
    fdm["gear/gear-pos-norm"] = gear
    fdm["fcs/speedbrake-cmd-norm"] = 0.0
    fdm["fcs/speedbrake-pos-norm"] = 0.0
    fdm["fcs/spoiler-cmd-norm"] = 0.0
    fdm["fcs/spoiler-pos-norm"] = 0.0


def start_engines(fdm: jsbsim.FGFDMExec) -> None:
    """Start all engines (they are off after loading); takes effect at ``run_ic``."""
    fdm["propulsion/set-running"] = -1


def freeze_fuel(fdm: jsbsim.FGFDMExec, frozen: bool = True) -> None:
    """Freeze (or unfreeze) fuel consumption so mass and CG stay constant."""
    fdm["propulsion/fuel_freeze"] = 1.0 if frozen else 0.0


def set_controls(
    fdm: jsbsim.FGFDMExec,
    delta_e_rad: float | None = None,
    throttle: float | None = None,
    elevator_cmd_per_rad: float = 1.0 / 0.3,
) -> None:
    """Set the elevator (as a position, rad) and/or the throttle of every engine.

    The elevator command is ``delta_e_rad * elevator_cmd_per_rad`` on
    ``fcs/elevator-cmd-norm`` with the pitch-trim command reset to 0.
    """
    if delta_e_rad is not None:
        cmd = delta_e_rad * elevator_cmd_per_rad
        if not (-1.0 - 1e-12 <= cmd <= 1.0 + 1e-12):
            raise ValueError(
                f"delta_e_rad = {delta_e_rad}: command {cmd:.4g} outside [-1, 1] "
                f"(range +-{1.0 / elevator_cmd_per_rad:.4g} rad)"
            )
        fdm["fcs/pitch-trim-cmd-norm"] = 0.0
        fdm["fcs/elevator-cmd-norm"] = cmd
    if throttle is not None:
        if not (0.0 <= throttle <= 1.0):
            raise ValueError(f"throttle = {throttle}: must be in [0, 1]")
        for i in range(num_engines(fdm)):
            fdm[f"fcs/throttle-cmd-norm[{i}]"] = throttle


def landing_fdm(aircraft: str = "737", root: str | Path | None = None) -> jsbsim.FGFDMExec:
    """A quiet executive (:func:`make_fdm`) in the landing configuration, fuel frozen,
    engines started (they run from the next ``run_ic()``)."""
    fdm = make_fdm(aircraft, root)
    set_landing_configuration(fdm)
    freeze_fuel(fdm)
    start_engines(fdm)
    return fdm


def num_engines(fdm: jsbsim.FGFDMExec) -> int:
    """Number of engines of the loaded model."""
    return int(fdm.get_propulsion().get_num_engines())


def set_initial_state(
    fdm: jsbsim.FGFDMExec,
    h_m: float,
    V_true_mps: float,
    alpha_rad: float,
    theta_rad: float,
    q_rad_s: float = 0.0,
    *,
    above_ground: bool = True,
    lat_deg: float = 0.0,
    lon_deg: float = 0.0,
    terrain_elevation_m: float = 0.0,
    mach: float | None = None,
    delta_e_rad: float | None = None,
    throttle: float | None = None,
    elevator_cmd_per_rad: float = 1.0 / 0.3,
    run: bool = True,
) -> None:
    """Set the initial conditions in a safe order, then ``run_ic()``.

    Order: position (lat, lon, terrain), altitude, speed, angles, rates.

    Parameters
    ----------
    h_m
        Height of the CG above ground (``above_ground``) or above sea level, m.
    V_true_mps
        True airspeed, m/s (ignored when ``mach`` is given).
    alpha_rad, theta_rad
        Angle of attack and pitch angle, rad (wings level, no sideslip).
    q_rad_s
        Pitch rate, rad/s.
    mach
        If given, the speed is set as a Mach number instead of ``V_true_mps``.
    delta_e_rad, throttle
        Optional controls, see :func:`set_controls`.
    run
        Call ``run_ic()`` at the end.
    """
    for name, v in (
        ("h_m", h_m),
        ("V_true_mps", V_true_mps),
        ("alpha_rad", alpha_rad),
        ("theta_rad", theta_rad),
        ("q_rad_s", q_rad_s),
    ):
        if not math.isfinite(v):
            raise ValueError(f"{name} = {v}: must be finite")
    if mach is None and V_true_mps <= 0.0:
        raise ValueError(f"V_true_mps = {V_true_mps}: must be > 0")
    if mach is not None and not (0.0 < mach < 5.0):
        raise ValueError(f"mach = {mach}: must be in (0, 5)")
    if abs(alpha_rad) >= math.pi / 2 or abs(theta_rad) >= math.pi / 2:
        raise ValueError("alpha_rad and theta_rad must lie in (-pi/2, pi/2)")
    set_controls(fdm, delta_e_rad, throttle, elevator_cmd_per_rad)
    fdm["ic/lat-gc-deg"] = lat_deg
    fdm["ic/long-gc-deg"] = lon_deg
    fdm["ic/terrain-elevation-ft"] = terrain_elevation_m / FT
    if above_ground:
        fdm["ic/h-agl-ft"] = h_m / FT
    else:
        fdm["ic/h-sl-ft"] = h_m / FT
    if mach is not None:
        fdm["ic/mach"] = mach
    else:
        fdm["ic/vt-kts"] = V_true_mps / KT
    fdm["ic/beta-rad"] = 0.0
    fdm["ic/phi-rad"] = 0.0
    fdm["ic/alpha-rad"] = alpha_rad
    fdm["ic/theta-rad"] = theta_rad
    fdm["ic/p-rad_sec"] = 0.0
    fdm["ic/q-rad_sec"] = q_rad_s
    fdm["ic/r-rad_sec"] = 0.0
    if run and not fdm.run_ic():
        raise RuntimeError("JSBSim run_ic() failed")


def trim(fdm: jsbsim.FGFDMExec, mode: int = 1) -> dict[str, float]:
    """Run JSBSim's trim (``mode`` 1 = full longitudinal trim) and return the result.

    Returns
    -------
    dict
        ``alpha_rad``, ``theta_rad``, ``gamma_rad``, ``delta_e_rad`` (elevator position),
        ``throttle`` (engine 0 command), ``V_true_mps``, ``mach``.

    Raises
    ------
    RuntimeError
        When JSBSim reports a trim failure.
    """
    try:
        with quiet_jsbsim():
            fdm.do_trim(mode)
    except Exception as exc:  # jsbsim.TrimFailureError and older RuntimeErrors
        raise RuntimeError(f"JSBSim trim (mode {mode}) failed: {exc}") from None
    return {
        "alpha_rad": fdm["aero/alpha-rad"],
        "theta_rad": fdm["attitude/theta-rad"],
        "gamma_rad": fdm["flight-path/gamma-rad"],
        "delta_e_rad": fdm["fcs/elevator-pos-rad"],
        "throttle": fdm["fcs/throttle-cmd-norm[0]"],
        "V_true_mps": fdm["velocities/vt-fps"] * FT,
        "mach": fdm["velocities/mach"],
    }
