"""The aerodynamics of a JSBSim aircraft file as a symbolic model (:class:`JSBSimAero`).

:func:`read_aero` interprets the ``LIFT``, ``DRAG`` and ``PITCH`` axes of the model file:
each axis function is a ``<product>`` of properties, constants and 1-D tables.
Properties are mapped to the model inputs (``aero/alpha-rad`` -> alpha, ...), the
configuration positions (flaps, gear, spoilers, :data:`LANDING_CONFIG`) to constants,
and the dimensional factors (``qbar``, ``S``, ``cbar``) are divided out.  Tables become
smoothed piecewise-linear functions (softplus ramps, :mod:`ocp.jsbsim.tables`); JSBSim
clamps tables at their ends, so do we.  Aircraft using other building blocks raise
``ValueError`` naming the property.  Model equations, smoothing errors and sign
conventions are in ``docs/reference/aircraft.md``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.jsbsim.fdm import FT, IN
from ocp.jsbsim.tables import model_xml, smooth_table1d, xml_table_1d
from ocp.model import symbolic as sym

__all__ = [
    "LANDING_CONFIG",
    "Factor",
    "JSBSimAero",
    "fdm_coefficients",
    "model_at_fdm_state",
    "read_aero",
]

#: Configuration positions of the landing configuration (flaps full, gear down, clean).
LANDING_CONFIG: Mapping[str, float] = {
    "fcs/flap-pos-norm": 1.0,
    "gear/gear-pos-norm": 1.0,
    "fcs/speedbrake-pos-norm": 0.0,
    "fcs/spoiler-pos-norm": 0.0,
    "aero/beta-rad": 0.0,
    "aero/mag-beta-rad": 0.0,
    "velocities/p-aero-rad_sec": 0.0,
    "velocities/r-aero-rad_sec": 0.0,
    "fcs/left-aileron-pos-rad": 0.0,
    "fcs/rudder-pos-rad": 0.0,
}

_VARS = {
    "aero/alpha-rad": "alpha",
    "velocities/mach": "mach",
    "fcs/elevator-pos-rad": "delta_e",
    "aero/h_b-mac-ft": "hb",
    "aero/cl-squared": "cl2",
}
_DIMS = {"aero/qbar-psf", "metrics/Sw-sqft", "metrics/cbarw-ft"}
_Q = {"velocities/q-aero-rad_sec", "velocities/q-rad_sec"}
_ADOT = {"aero/alphadot-rad_sec"}

# A factor is ("var", name) | ("abs", name) | ("table", name, xs, ys).
Factor = tuple


def _smooth_abs(x: Any, width: float) -> Any:
    """``|x|`` as ``ramp(x) + ramp(-x)``: exact away from 0, ``2 width ln2`` at 0."""
    return sym.softplus_kink(x, width) + sym.softplus_kink(-x, width)


@dataclass(frozen=True)
class JSBSimAero:
    """Symbolic LIFT/DRAG/PITCH of a JSBSim aircraft in one configuration (Cm about CG).

    ``terms`` are ``(axis, name, gain, factors)``; a term's coefficient is ``gain`` times
    the product of its factors.  ``rp_dx_m``, ``rp_dz_m``: body-axis vector (x forward,
    z down) from the CG to the aerodynamic reference point, m.
    """

    terms: tuple[tuple[str, str, float, tuple[Factor, ...]], ...]
    chord_m: float
    span_m: float
    rp_dx_m: float
    rp_dz_m: float
    width_alpha: float = 0.002
    width_mach: float = 0.002
    width_hb: float = 0.002
    width_abs: float = 0.001

    def _width(self, var: str) -> float:
        return {"alpha": self.width_alpha, "mach": self.width_mach, "hb": self.width_hb}.get(
            var, self.width_alpha
        )

    def _axis(self, axis: str, env: dict[str, Any], memo: dict) -> Any:
        total: Any = 0.0
        for ax, _name, gain, factors in self.terms:
            if ax != axis:
                continue
            term: Any = gain
            for f in factors:
                if f not in memo:
                    if f[0] == "var":
                        memo[f] = env[f[1]]
                    elif f[0] == "abs":
                        memo[f] = _smooth_abs(env[f[1]], self.width_abs)
                    else:
                        memo[f] = smooth_table1d(env[f[1]], f[2], f[3], self._width(f[1]))
                term = term * memo[f]
            total = total + term
        return total

    def h_over_b(self, h_agl: Any) -> Any:
        """JSBSim's ``aero/h_b-mac-ft``: height of the reference point over span (theta=0)."""
        return (h_agl - self.rp_dz_m) / self.span_m

    def __call__(self, alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl):
        """``(CL, CD, Cm)``; Cm about the CG.  ``h_agl=None`` means out of ground effect."""
        hb = 1.0e3 if h_agl is None else self.h_over_b(h_agl)
        env = {
            "alpha": alpha,
            "mach": mach,
            "delta_e": delta_e,
            "q_hat": q_hat,
            "alpha_dot_hat": alpha_dot_hat,
            "hb": hb,
        }
        memo: dict = {}
        CL = self._axis("LIFT", env, memo)
        env["cl2"] = CL * CL  # self-consistent CL^2 (JSBSim: previous frame's value)
        CD = self._axis("DRAG", env, memo)
        Cm_rp = self._axis("PITCH", env, memo)
        ca, sa = sym.cos(alpha), sym.sin(alpha)
        CX = -CD * ca + CL * sa  # body x (forward) force coefficient
        CZ = -CD * sa - CL * ca  # body z (down) force coefficient
        Cm = Cm_rp + (self.rp_dz_m * CX - self.rp_dx_m * CZ) / self.chord_m  # r x F
        return CL, CD, Cm

    def kinks(self) -> dict[str, tuple[float, ...]]:
        """Where the static coefficients have corners: ``{"alpha"|"mach"|"delta_e": xs}``.

        The interior breakpoints of every 1-D table in these variables at which the slope
        changes (JSBSim interpolates linearly), and 0 for an ``|x|`` factor. ``CL^2`` in
        the drag inherits the lift tables' corners (already listed).
        """
        out: dict[str, set[float]] = {}
        for _ax, _name, _gain, factors in self.terms:
            for f in factors:
                if f[0] == "abs" and f[1] in ("alpha", "mach", "delta_e"):
                    out.setdefault(f[1], set()).add(0.0)
                elif f[0] == "table" and f[1] in ("alpha", "mach", "delta_e"):
                    xs, ys = np.asarray(f[2], float), np.asarray(f[3], float)
                    slopes = np.diff(ys) / np.diff(xs)
                    bend = np.abs(np.diff(slopes)) > 1e-12 * (1.0 + np.abs(slopes[1:]))
                    out.setdefault(f[1], set()).update(float(x) for x in xs[1:-1][bend])
        return {k: tuple(sorted(v)) for k, v in out.items()}

    def dynamic_derivatives(self) -> dict[str, float]:
        """``CLq``, ``Cmq``, ``CLadot``, ``Cmadot`` (per unit ``q_hat``/``alpha_dot_hat``)."""
        out = {}
        for key, var in (("q", "q_hat"), ("adot", "alpha_dot_hat")):
            for axis, c in (("LIFT", "CL"), ("PITCH", "Cm")):
                v = 0.0
                for ax, _n, gain, factors in self.terms:
                    if ax == axis and ("var", var) in factors:
                        if any(f != ("var", var) for f in factors):
                            raise ValueError(f"{c}{key}: rate term is not a constant derivative")
                        v += gain
                out[f"{c}{key}"] = v
        return out


def fdm_coefficients(fdm: jsbsim.FGFDMExec) -> tuple[float, float, float]:
    """JSBSim's own ``(CL, CD, Cm)`` at the executive's current state: its aerodynamic
    forces (wind axes) and pitching moment about the CG divided by ``qbar S`` (and
    ``cbar``)."""
    qs = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    return (
        fdm["forces/fwz-aero-lbs"] / qs,
        fdm["forces/fwx-aero-lbs"] / qs,
        fdm["moments/m-aero-lbsft"] / (qs * fdm["metrics/cbarw-ft"]),
    )


def model_at_fdm_state(aero: Any, fdm: jsbsim.FGFDMExec) -> tuple[Any, Any, Any]:
    """The aerodynamic model ``aero`` (``(alpha, mach, delta_e, q_hat, alpha_dot_hat,
    h_agl) -> (CL, CD, Cm)``) at the executive's current state, to set against
    :func:`fdm_coefficients`."""
    ci2vel = fdm["aero/ci2vel"]
    return aero(
        fdm["aero/alpha-rad"],
        fdm["velocities/mach"],
        fdm["fcs/elevator-pos-rad"],
        fdm["velocities/q-aero-rad_sec"] * ci2vel,
        fdm["aero/alphadot-rad_sec"] * ci2vel,
        fdm["position/h-agl-ft"] * FT,
    )


def _factors(elem: ET.Element, functions: dict[str, ET.Element], config: Mapping[str, float]):
    """(gain, factors, dims) of a function body; gain 0 means the term vanishes."""
    kids = [k for k in elem if k.tag != "description"]
    if elem.tag == "function":
        if len(kids) != 1:
            raise ValueError(f"function {elem.get('name')}: expected one child")
        return _factors(kids[0], functions, config)
    items = kids if elem.tag == "product" else [elem]
    gain, factors, props = 1.0, [], []
    for k in items:
        if k.tag == "value":
            gain *= float(k.text)
        elif k.tag == "property":
            props.append(k.text.strip())
        elif k.tag == "table":
            var, xs, ys = xml_table_1d(k)
            if var in config:
                gain *= float(np.interp(config[var], xs, ys))
            elif var in _VARS:
                factors.append(("table", _VARS[var], xs, ys))
            else:
                raise ValueError(f"unsupported table variable {var!r}")
        else:
            raise ValueError(f"unsupported JSBSim function element <{k.tag}>")
    dims = []
    if "aero/ci2vel" in props:
        rate = [p for p in props if p in _Q | _ADOT]
        if len(rate) != 1:
            raise ValueError("aero/ci2vel must multiply exactly one pitch or alpha rate")
        props.remove("aero/ci2vel")
        props.remove(rate[0])
        factors.append(("var", "q_hat" if rate[0] in _Q else "alpha_dot_hat"))
    for p in props:
        if p in _DIMS:
            dims.append(p)
        elif p in config:
            gain *= config[p]
        elif p in _VARS:
            factors.append(("var", _VARS[p]))
        elif p == "fcs/mag-elevator-pos-rad":
            factors.append(("abs", "delta_e"))
        elif p in functions:
            g, f, d = _factors(functions[p], functions, config)
            if d:
                raise ValueError(f"{p}: dimensional factors inside a helper function")
            gain *= g
            factors.extend(f)
        elif gain != 0.0:
            raise ValueError(f"unsupported property {p!r} in an aerodynamic function")
    return gain, tuple(factors), sorted(dims)


def _length_m(elem: ET.Element) -> float:
    """A ``<metrics>`` length (unit FT, M or IN; default FT) in metres."""
    unit = (elem.get("unit") or "FT").upper()
    scale = {"FT": FT, "M": 1.0, "IN": IN}.get(unit)
    if scale is None:
        raise ValueError(f"<{elem.tag}>: unsupported length unit {unit!r}")
    return float(elem.text) * scale


def read_aero(
    fdm: jsbsim.FGFDMExec,
    aircraft: str = "737",
    root: str | Path | None = None,
    config: Mapping[str, float] = LANDING_CONFIG,
    **widths: float,
) -> JSBSimAero:
    """Build the symbolic aerodynamic model of a loaded JSBSim aircraft.

    Geometry comes from the XML ``<metrics>``, the CG (with fuel) from ``fdm``
    (``inertia/cg-x-in``, ``inertia/cg-z-in``).  ``widths`` override the smoothing widths
    (``width_alpha``, ``width_mach``, ``width_hb``, ``width_abs``).
    """
    _, xml = model_xml(aircraft, root)
    metrics = xml.find("metrics")
    aero = xml.find("aerodynamics")
    if metrics is None or aero is None:
        raise ValueError(f"aircraft {aircraft!r}: missing <metrics> or <aerodynamics>")
    chord = _length_m(metrics.find("chord"))
    span = _length_m(metrics.find("wingspan"))
    rp = metrics.find("location[@name='AERORP']")
    if rp is None or (rp.get("unit") or "IN").upper() != "IN":
        raise ValueError("AERORP location in inches is required")
    rp_x, rp_z = float(rp.findtext("x")), float(rp.findtext("z"))
    cg_x, cg_z = fdm["inertia/cg-x-in"], fdm["inertia/cg-z-in"]
    functions = {f.get("name"): f for f in aero.findall("function")}
    dims_needed = {
        "LIFT": ["aero/qbar-psf", "metrics/Sw-sqft"],
        "DRAG": ["aero/qbar-psf", "metrics/Sw-sqft"],
        "PITCH": ["aero/qbar-psf", "metrics/Sw-sqft", "metrics/cbarw-ft"],
    }
    terms = []
    for axis in aero.findall("axis"):
        name = axis.get("name")
        if name not in dims_needed:
            if name in ("AXIAL", "NORMAL", "X", "Z"):
                raise ValueError(f"axis {name}: only LIFT/DRAG/PITCH models are supported")
            continue
        for fn in axis.findall("function"):
            gain, factors, dims = _factors(fn, functions, config)
            if gain == 0.0:
                continue
            if dims != sorted(dims_needed[name]):
                raise ValueError(f"{fn.get('name')}: expected factors {dims_needed[name]}")
            terms.append((name, fn.get("name"), gain, factors))
    return JSBSimAero(
        terms=tuple(terms),
        chord_m=chord,
        span_m=span,
        rp_dx_m=(cg_x - rp_x) * IN,
        rp_dz_m=(cg_z - rp_z) * IN,
        **widths,
    )
