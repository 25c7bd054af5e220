"""The turbine engines of a JSBSim aircraft: symbolic thrust and JSBSim's own numbers.

* :class:`TurbineThrust` / :func:`read_thrust` -- JSBSim's ``FGTurbine`` steady thrust
  and spool rate as a symbolic model read from the engine file (``IdleThrust`` and
  ``MilThrust`` tables smoothed inside :data:`THRUST_MACH_DOMAIN` x
  :data:`THRUST_ALT_DOMAIN_FT`);
* :func:`jsbsim_thrust`, :func:`measure_spool_lag` -- JSBSim itself as the truth: steady
  thrust at a throttle, and the N2 / thrust response to a throttle step (from which
  :data:`TAU_UP_S` and :data:`TAU_DOWN_S` were fitted).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.jsbsim.fdm import (
    FT,
    IN,
    LBF,
    landing_fdm,
    num_engines,
    set_controls,
    set_initial_state,
    trim,
)
from ocp.jsbsim.tables import Table2D, model_xml, xml_table_2d
from ocp.model import atmosphere
from ocp.model import symbolic as sym

__all__ = [
    "TAU_UP_S",
    "TAU_DOWN_S",
    "THRUST_MACH_DOMAIN",
    "THRUST_ALT_DOMAIN_FT",
    "TurbineThrust",
    "read_thrust",
    "jsbsim_thrust",
    "measure_spool_lag",
]

#: First-order fit of the CFM56 spool (N2norm) after +0.3 / -0.3 throttle steps from the
#: trimmed 3-deg glide at 140 kt, 1500 ft, measured with :func:`measure_spool_lag`
#: (least-squares fit over 4 s; re-measured by ``benchmarks/aircraft_tables.py``, the
#: spool block of ``docs/reference/aircraft.md``).
TAU_UP_S = 0.74
TAU_DOWN_S = 0.32

# Operating envelope of the landing approach in which the thrust tables are exact; the
# knots outside it are replaced by their exact linear/zero ramps (see ramp_basis).
THRUST_MACH_DOMAIN = (0.05, 0.6)
THRUST_ALT_DOMAIN_FT = (-2000.0, 15000.0)


@dataclass(frozen=True)
class TurbineThrust:
    """JSBSim ``FGTurbine`` thrust at a spooled ``power`` = N2norm in [0, 1] (steady).

    ``T = n * Fmil * (1 - bleed) * (I + (1 - I) * M * power^2)`` (N) with the tables
    ``I = IdleThrust(mach, h_ft)`` and ``M = MilThrust(mach, h_ft)`` (density altitude
    = ISA altitude ``h`` in ft).  ``z_offset_m``: thrust line below the CG.

    Spool dynamics (:meth:`power_rate`) follow FGTurbine: N2 seeks its target at the rate
    ``delay / (1 + 3 (1 - n)^3 + (1 - sigma))`` percent per second up and three times that
    down, ``n = min(N2norm + 0.1, 1)``, ``delay = 90 / (bypass ratio + 3)``: a *rate limit*,
    not a first-order lag.  The sign switch is smoothed by ``tanh(e / spool_width)`` (``e``
    the throttle-power error), which near the target behaves like a lag of
    ``spool_width / rate`` (about 0.1 s).  ``tau_up_s``/``tau_down_s`` are the best
    first-order fits, kept for aircraft models without :meth:`power_rate`.
    """

    n_engines: int
    milthrust_N: float
    bleed: float
    idle: Table2D
    mil: Table2D
    tau_up_s: float
    tau_down_s: float
    z_offset_m: float
    spool_delay_pct_s: float = 0.0
    n2_range_pct: float = 40.0
    spool_width: float = 0.02

    def __call__(self, power, mach, h):  # noqa: D102
        h_ft = h / FT
        idle = self.idle(mach, h_ft)
        mil = self.mil(mach, h_ft)
        scale = self.n_engines * self.milthrust_N * (1.0 - self.bleed)
        return scale * (idle + (1.0 - idle) * mil * power * power)

    def power_rate(self, power, throttle, h):
        """d(power)/dt (1/s) of JSBSim's rate-limited spool, smoothed (see the class)."""
        sigma = atmosphere.density(h) / atmosphere.RHO0
        n = sym.smooth_min(power + 0.1, 1.0, 0.01)
        up = self.spool_delay_pct_s / (1.0 + 3.0 * (1.0 - n) ** 3 + (1.0 - sigma))
        up = up / self.n2_range_pct
        e = throttle - power
        rate = up * (1.0 + 2.0 * sym.smooth_step(-e, 0.5 * self.spool_width))
        return rate * sym.tanh(e / self.spool_width)


def read_thrust(
    fdm: jsbsim.FGFDMExec,
    aircraft: str = "737",
    root: str | Path | None = None,
    tau_up_s: float = TAU_UP_S,
    tau_down_s: float = TAU_DOWN_S,
    width_mach: float = 0.002,
    width_alt_ft: float = 50.0,
) -> TurbineThrust:
    """Read the turbine engines of a loaded JSBSim aircraft (all engines identical)."""
    root_dir, xml = model_xml(aircraft, root)
    engines = xml.findall("propulsion/engine")
    if not engines or len({e.get("file") for e in engines}) != 1:
        raise ValueError(f"aircraft {aircraft!r}: need >= 1 engine, all of one type")
    eng = ET.parse(root_dir / "engine" / f"{engines[0].get('file')}.xml").getroot()
    if eng.tag != "turbine_engine":
        raise ValueError(f"engine {engines[0].get('file')}: only turbine_engine is supported")
    if int(float(eng.findtext("augmented", "0"))) or int(float(eng.findtext("injected", "0"))):
        raise ValueError("augmented or water-injected turbines are not supported")
    unit = (eng.find("milthrust").get("unit") or "LBS").upper()
    if unit != "LBS":
        raise ValueError(f"milthrust unit {unit!r}: LBS expected")
    fns = {f.get("name"): f for f in eng.findall("function")}
    z_thr = []
    for e in engines:
        th = e.find("thruster")
        if float(th.findtext("orient/pitch", "0")) != 0.0:
            raise ValueError("thrusters must be aligned with the body x axis (pitch 0)")
        loc = th.find("location")
        if (loc.get("unit") or "IN").upper() != "IN":
            raise ValueError("thruster locations must be in inches")
        z_thr.append(float(loc.findtext("z")))
    tables = [
        Table2D.from_grid(
            *xml_table_2d(fns[n]),
            row_width=width_mach,
            col_width=width_alt_ft,
            row_domain=THRUST_MACH_DOMAIN,
            col_domain=THRUST_ALT_DOMAIN_FT,
        )
        for n in ("IdleThrust", "MilThrust")
    ]
    return TurbineThrust(
        n_engines=len(engines),
        milthrust_N=float(eng.findtext("milthrust")) * LBF,
        bleed=float(eng.findtext("bleed", "0")),
        idle=tables[0],
        mil=tables[1],
        tau_up_s=tau_up_s,
        tau_down_s=tau_down_s,
        z_offset_m=(fdm["inertia/cg-z-in"] - float(np.mean(z_thr))) * IN,
        spool_delay_pct_s=90.0 / (float(eng.findtext("bypassratio", "0")) + 3.0),
        n2_range_pct=float(eng.findtext("maxn2", "100")) - float(eng.findtext("idlen2", "60")),
    )


# ----------------------------------------------------------------------------------------
# JSBSim as the truth: thrust and spool measurements
# ----------------------------------------------------------------------------------------


def jsbsim_thrust(
    power: float,
    mach: float,
    h_m: float,
    fdm: jsbsim.FGFDMExec | None = None,
    aircraft: str = "737",
    root: str | Path | None = None,
) -> float:
    """Steady thrust (N, all engines) computed by JSBSim itself at throttle = ``power``.

    Uses the engine's trim phase of ``run_ic()`` (N2 at its steady value for the
    throttle).  ``h_m`` is the altitude above sea level, m.
    """
    if fdm is None:
        fdm = landing_fdm(aircraft, root)
    set_initial_state(fdm, h_m, 0.0, 0.0, 0.0, above_ground=False, mach=mach, throttle=power)
    n = num_engines(fdm)
    return sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n)) * LBF


def measure_spool_lag(
    step: float,
    aircraft: str = "737",
    root: str | Path | None = None,
    V_kt: float = 140.0,
    gamma_deg: float = -3.0,
    h_agl_ft: float = 1500.0,
    duration_s: float = 4.0,
) -> dict[str, Any]:
    """Throttle step from the trimmed glide; N2norm and thrust histories and fits.

    Returns ``t`` (s), ``power`` (N2norm), ``thrust_N`` arrays, the initial throttle,
    ``tau_fit_s`` (least-squares first-order fit of N2norm), ``t63_power_s`` and
    ``t63_thrust_s`` (time to 63.2 % of the final change).
    """
    fdm = landing_fdm(aircraft, root)
    fdm["ic/lat-gc-deg"] = 0.0
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = h_agl_ft
    fdm["ic/vt-kts"] = V_kt
    fdm["ic/gamma-deg"] = gamma_deg
    fdm.run_ic()
    th0 = trim(fdm)["throttle"]
    if not (0.0 <= th0 + step <= 1.0):
        raise ValueError(f"step = {step}: throttle {th0 + step:.3f} outside [0, 1]")
    n = num_engines(fdm)

    def state() -> tuple[float, float]:
        thrust = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n)) * LBF
        return fdm["propulsion/engine[0]/n2"], thrust

    fdm.run()
    n2_0, T0 = state()
    set_controls(fdm, throttle=th0 + step)
    ts, n2s, Ts = [], [], []
    t0 = fdm.get_sim_time()
    while fdm.get_sim_time() - t0 < duration_s - 1e-9:
        fdm.run()
        n2, T = state()
        ts.append(fdm.get_sim_time() - t0)
        n2s.append(n2)
        Ts.append(T)
    t = np.array(ts)
    n2 = np.array(n2s)
    # N2norm = (N2 - N2idle)/(N2max - N2idle) is affine in N2 and equals the throttle at
    # steady state: scale the N2 history so that it runs from th0 to th0 + step.
    a = step / (n2[-1] - n2_0)
    power = th0 + a * (n2 - n2_0)
    thrust = np.array(Ts)
    frac = (power - th0) / step
    frac_T = (thrust - T0) / (thrust[-1] - T0)
    taus = np.linspace(0.05, 3.0, 2951)
    err = [np.sum((frac - (1.0 - np.exp(-t / tau))) ** 2) for tau in taus]
    return {
        "t": t,
        "power": power,
        "thrust_N": thrust,
        "throttle0": th0,
        "tau_fit_s": float(taus[int(np.argmin(err))]),
        "t63_power_s": float(t[np.argmax(frac >= 1 - math.exp(-1))]),
        "t63_thrust_s": float(t[np.argmax(frac_T >= 1 - math.exp(-1))]),
    }
