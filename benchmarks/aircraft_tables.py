"""The JSBSim 737 against its symbolic model: the measured figures of
``docs/reference/aircraft.md``.

Runs JSBSim 1.x on the 737 in the landing configuration and the symbolic model of
``ocp.jsbsim`` and writes what they give as one result file::

    python benchmarks/aircraft_tables.py [--json-out FILE]

* The symbolic aerodynamics against JSBSim's own coefficients along the dense sweeps of
  :data:`SWEEPS` at Mach :data:`SWEEP_MACH` (each across a smoothed kink of the tables),
  and the symbolic thrust against JSBSim's along :data:`THRUST_SWEEP` (the Mach-0.2 row of
  the thrust tables): the largest differences, the smoothing error.
* JSBSim's full trim of the reference glide (:data:`GLIDE`: true airspeed, path angle,
  height above ground), and at that state the symbolic model's pitch balance
  (``Cm + T z_offset / (qbar S cbar)``) and its thrust against JSBSim's.
* Throttle steps of :data:`STEPS` from that trim
  (:func:`ocp.jsbsim.engine.measure_spool_lag`): the least-squares first-order fit of
  N2norm, the times to 63 % of the N2norm and thrust changes and to the target, and the
  largest N2norm difference to JSBSim of the model's spool (``TurbineThrust.power_rate``)
  and of the first-order lag of ``TAU_UP_S`` / ``TAU_DOWN_S``, both integrated at the
  trim's height (:func:`ocp.model.integrator.spool_history`).

The tables (:func:`smoothing_table`, :func:`trim_table`, :func:`spool_table`) are printed
at the end and rendered into the page from the result file by ``render_results.py``.
Angles deg, times s.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/aircraft_tables.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: The reference glide: true airspeed kt, path angle deg, height above ground ft.
GLIDE = {"V_kt": 140.0, "gamma_deg": -3.0, "h_agl_ft": 1500.0}
#: Throttle steps from the trimmed glide.
STEPS = (0.3, -0.3, 0.5)
#: N2norm within this of its final value counts as at the target.
AT_TARGET = 1e-6
#: Mach number of the aerodynamic sweeps.
SWEEP_MACH = 0.2
#: Elevator (rad) and angle of attack (rad) held while another input is swept, and the
#: height above ground (ft) out of ground effect.
HELD = {"delta_e_rad": -0.1, "alpha_rad": 0.08, "h_agl_ft": 1500.0}
#: Aerodynamic sweeps: name -> (what the page calls it, swept input, first, last, points);
#: inputs alpha and delta_e in rad, h_rp (height of the aerodynamic reference point above
#: ground, theta = 0: JSBSim's ``aero/h_b-mac-ft`` times the span) in ft.
SWEEPS: dict[str, tuple[str, str, float, float, int]] = {
    "clmax": ("CLmax break (above `alpha_max`)", "alpha", 0.2, 0.26, 601),
    "alpha": ("CD0 kink at alpha = 0, and all angles up to `alpha_max`", "alpha", -0.1, 0.2, 1201),
    "delta_e": ("abs smoothing at `delta_e` = 0", "delta_e", -0.02, 0.02, 401),
    "ground": ("ground-effect table knots", "h_rp", 0.0, 60.0, 601),
}
#: What the page calls each swept input, and its unit.
INPUTS = {"alpha": ("alpha", "rad"), "delta_e": ("delta_e", "rad"), "h_rp": ("height", "ft")}
#: The thrust sweep: Mach, altitudes (ft, first, last, points), powers (idle, full).
THRUST_SWEEP = {"mach": 0.2, "h_ft": (0.0, 3000.0, 121), "powers": (0.0, 1.0)}


def aero_sweep(fdm: Any, ac: Any, swept: str, values: Any) -> dict[str, float]:
    """The largest ``|model - JSBSim|`` of CL, CD and Cm over ``values`` of the input
    ``swept``, the others held at :data:`HELD` (``h_agl`` below the aerodynamic reference
    point is skipped)."""
    import numpy as np

    from ocp.jsbsim.aero import fdm_coefficients, model_at_fdm_state
    from ocp.jsbsim.fdm import FT, set_initial_state

    err = np.zeros(3)
    for v in values:
        alpha, de, h = HELD["alpha_rad"], HELD["delta_e_rad"], HELD["h_agl_ft"] * FT
        theta = alpha
        if swept == "alpha":
            alpha = theta = float(v)
        elif swept == "delta_e":
            de = float(v)
        else:
            h, theta = float(v) * FT + ac.aero.rp_dz_m, 0.0
        set_initial_state(fdm, h, 0.0, alpha, theta, 0.0, mach=SWEEP_MACH, delta_e_rad=de)
        model = np.array(model_at_fdm_state(ac.aero, fdm), float)
        err = np.maximum(err, np.abs(model - np.array(fdm_coefficients(fdm))))
    return dict(zip(("CL", "CD", "Cm"), map(float, err), strict=True))


def smoothing() -> dict[str, Any]:
    """The aerodynamic sweeps of :data:`SWEEPS` and the thrust sweep of :data:`THRUST_SWEEP`."""
    import numpy as np

    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.jsbsim.engine import jsbsim_thrust
    from ocp.jsbsim.fdm import FT, landing_fdm

    ac, fdm = load_jsbsim_737(), landing_fdm("737", None)
    aero = {}
    for name, (label, swept, lo, hi, n) in SWEEPS.items():
        print(f"aerodynamic sweep: {label}", flush=True)
        err = aero_sweep(fdm, ac, swept, np.linspace(lo, hi, n))
        aero[name] = {"label": label, "swept": swept, "range": [lo, hi], "points": n, **err}
    m, (lo, hi, n) = THRUST_SWEEP["mach"], THRUST_SWEEP["h_ft"]
    thrust = []
    for p in THRUST_SWEEP["powers"]:
        print(f"thrust sweep at power {p:g}", flush=True)
        rel = [
            abs(float(ac.thrust(p, m, h * FT)) / jsbsim_thrust(p, m, h * FT, fdm=fdm) - 1.0)
            for h in np.linspace(lo, hi, n)
        ]
        thrust.append({"power": p, "max_relative_error": max(rel)})
    return {
        "mach": SWEEP_MACH,
        "held": HELD,
        "aero": aero,
        "thrust_sweep": THRUST_SWEEP,
        "thrust": thrust,
    }


def glide_trim() -> dict[str, Any]:
    """JSBSim's trim of :data:`GLIDE` and the symbolic model at the trimmed state."""
    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.jsbsim.fdm import FT, LBF, landing_fdm, trim

    f = landing_fdm("737", None)
    f["ic/lat-gc-deg"] = 0.0
    f["ic/long-gc-deg"] = 0.0
    f["ic/terrain-elevation-ft"] = 0.0
    f["ic/h-agl-ft"] = GLIDE["h_agl_ft"]
    f["ic/vt-kts"] = GLIDE["V_kt"]
    f["ic/gamma-deg"] = GLIDE["gamma_deg"]
    f.run_ic()
    t = trim(f)
    f.run()  # engines leave the trim phase; N2 at its steady value
    ac = load_jsbsim_737()
    qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
    mach = f["velocities/mach"]
    T = float(ac.thrust(t["throttle"], mach, f["atmosphere/density-altitude"] * FT))
    T_jsbsim = f["forces/fbx-prop-lbs"] * LBF
    _, _, Cm = ac.aero(
        f["aero/alpha-rad"], mach, f["fcs/elevator-pos-rad"], 0.0, 0.0, f["position/h-agl-ft"] * FT
    )
    m_thrust = T * ac.thrust.z_offset_m / (qs * LBF * f["metrics/cbarw-ft"] * FT)
    return {
        **{k: float(v) for k, v in t.items()},
        "pitch_balance": float(Cm) + m_thrust,
        "thrust_relative_error": T / T_jsbsim - 1.0,
    }


def spool_step(step: float) -> dict[str, Any]:
    """One throttle step: JSBSim's response and the two spool models against it."""
    import numpy as np

    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.jsbsim.engine import TAU_DOWN_S, TAU_UP_S, measure_spool_lag
    from ocp.jsbsim.fdm import FT
    from ocp.model.integrator import spool_history

    m = measure_spool_lag(step, **GLIDE)
    th0 = m["throttle0"]
    t = np.concatenate([[0.0], m["t"]])
    power = np.concatenate([[th0], m["power"]])
    throttle = np.full(t.size, th0 + step)
    h = np.full(t.size, GLIDE["h_agl_ft"] * FT)
    lag = SimpleNamespace(tau_up_s=TAU_UP_S, tau_down_s=TAU_DOWN_S)
    at = np.nonzero(np.abs(power - power[-1]) <= AT_TARGET)[0]
    return {
        "step": step,
        "throttle0": th0,
        "tau_fit_s": m["tau_fit_s"],
        "t63_power_s": m["t63_power_s"],
        "t63_thrust_s": m["t63_thrust_s"],
        "t_at_target_s": float(t[at[0]]),
        "duration_s": float(t[-1]),
        "model_max_dpower": float(
            np.max(np.abs(spool_history(load_jsbsim_737().thrust, th0, t, throttle, h) - power))
        ),
        "lag_max_dpower": float(np.max(np.abs(spool_history(lag, th0, t, throttle, h) - power))),
        "tau_up_s": TAU_UP_S,
        "tau_down_s": TAU_DOWN_S,
    }


def measure() -> dict[str, Any]:
    """Every figure of the page (see the module docstring)."""
    print("JSBSim trim of the reference glide", flush=True)
    out: dict[str, Any] = {"smoothing": smoothing(), "glide": GLIDE, "trim": glide_trim()}
    out["steps"] = []
    for s in STEPS:
        print(f"throttle step {s:+g}", flush=True)
        out["steps"].append(spool_step(s))
    return out


def smoothing_table(result: Mapping[str, Any]) -> list[str]:
    """The largest model - JSBSim difference of each coefficient per sweep, then the
    thrust's largest relative error per power."""
    sm = result["smoothing"]
    held = sm["held"]
    lines = [
        f"Mach {sm['mach']:g}; held: elevator {held['delta_e_rad']:g} rad, alpha "
        f"{held['alpha_rad']:g} rad, {held['h_agl_ft']:g} ft above ground.",
        "",
        "| where | CL | CD | Cm |",
        "| --- | --- | --- | --- |",
    ]
    for r in sm["aero"].values():
        lo, hi = r["range"]
        name, unit = INPUTS[r["swept"]]
        where = f"{r['label']}: {name} {lo:g} to {hi:g} {unit}"
        lines.append(f"| {where} | {r['CL']:.2g} | {r['CD']:.2g} | {r['Cm']:.2g} |")
    ts = sm["thrust_sweep"]
    lo, hi, _ = ts["h_ft"]
    per = ", ".join(f"{t['max_relative_error']:.2g} at power {t['power']:g}" for t in sm["thrust"])
    lines += ["", f"Thrust at Mach {ts['mach']:g}, {lo:g}-{hi:g} ft: largest relative error {per}."]
    return lines


def trim_table(result: Mapping[str, Any]) -> list[str]:
    """JSBSim's trim of the reference glide, and the symbolic model there."""
    g, t = result["glide"], result["trim"]
    return [
        f"JSBSim's full trim (`do_trim(1)`), {g['V_kt']:g} kt true airspeed, gamma "
        f"{g['gamma_deg']:g} deg, {g['h_agl_ft']:g} ft above ground:",
        "",
        "| alpha | theta | elevator | throttle | Mach |",
        "| --- | --- | --- | --- | --- |",
        f"| {math.degrees(t['alpha_rad']):.2f} deg ({t['alpha_rad']:.4f} rad) | "
        f"{math.degrees(t['theta_rad']):.2f} deg | {t['delta_e_rad']:.3f} rad | "
        f"{t['throttle']:.3f} | {t['mach']:.4f} |",
        "",
        f"The symbolic model there: pitch balance `Cm + T z_offset/(qbar S cbar)` = "
        f"{t['pitch_balance']:+.1e}; thrust {t['thrust_relative_error']:+.1e} relative to "
        "JSBSim's.",
    ]


def spool_table(result: Mapping[str, Any]) -> list[str]:
    """Per throttle step: JSBSim's response and the two spool models' largest error."""
    steps = result["steps"]
    lines = [
        f"| step | least-squares first-order fit of N2norm over {steps[0]['duration_s']:.0f} s "
        "| 63 % of N2norm | 63 % of thrust | N2 at target | model spool: max \\|dN2norm\\| "
        "| first-order lag: max \\|dN2norm\\| |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in steps:
        lines.append(
            f"| {s['step']:+g} from {s['throttle0']:.3f} | {s['tau_fit_s']:.2f} s | "
            f"{s['t63_power_s']:.2f} s | {s['t63_thrust_s']:.2f} s | "
            f"{s['t_at_target_s']:.2f} s | {s['model_max_dpower']:.2g} | "
            f"{s['lag_max_dpower']:.2g} |"
        )
    s = steps[0]
    lines += [
        "",
        f"First-order lag: `TAU_UP_S = {s['tau_up_s']:g}`, `TAU_DOWN_S = {s['tau_down_s']:g}` s.",
    ]
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    prov = provenance(PACKAGES)
    result = measure()
    for lines in (smoothing_table(result), trim_table(result), spool_table(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "aircraft_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
