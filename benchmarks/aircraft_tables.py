"""The JSBSim 737 against its symbolic model: the measured figures of
``docs/reference/aircraft.md``.

Runs JSBSim 1.x on the 737 in the landing configuration and the symbolic model of
``ocp.jsbsim`` and writes what they give as one result file::

    python benchmarks/aircraft_tables.py [--json-out FILE]

* JSBSim's full trim of the reference glide (:data:`GLIDE`: true airspeed, path angle,
  height above ground), and at that state the symbolic model's pitch balance
  (``Cm + T z_offset / (qbar S cbar)``) and its thrust against JSBSim's.
* Throttle steps of :data:`STEPS` from that trim
  (:func:`ocp.jsbsim.engine.measure_spool_lag`): the least-squares first-order fit of
  N2norm, the times to 63 % of the N2norm and thrust changes and to the target, and the
  largest N2norm difference to JSBSim of the model's spool (``TurbineThrust.power_rate``)
  and of the first-order lag of ``TAU_UP_S`` / ``TAU_DOWN_S``, both integrated at the
  trim's height (:func:`ocp.model.integrator.spool_history`).

The tables (:func:`trim_table`, :func:`spool_table`) are printed at the end and rendered
into the page from the result file by ``render_results.py``.  Angles deg, times s.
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
    out: dict[str, Any] = {"glide": GLIDE, "trim": glide_trim(), "steps": []}
    for s in STEPS:
        print(f"throttle step {s:+g}", flush=True)
        out["steps"].append(spool_step(s))
    return out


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
    for lines in (trim_table(result), spool_table(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "aircraft_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
