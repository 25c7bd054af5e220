"""The JSBSim Boeing 737 (shipped in the ``jsbsim`` wheel) as a symbolic aircraft model.

Every number comes from the installed JSBSim files at run time (they are GPL): the
aerodynamic tables and the CFM56 turbine from the XML (``xml.etree``), mass, inertia and
centre of gravity (with fuel) from a live, quiet JSBSim executive.  Nothing is copied
into this repository.  Model equations, smoothing errors and sign conventions are in
``docs/aircraft.md``.

The aerodynamic model interprets the ``LIFT``, ``DRAG`` and ``PITCH`` axes of the model
file: each axis function is a ``<product>`` of properties, constants and 1-D tables.
Properties are mapped to the model inputs (``aero/alpha-rad`` -> alpha, ...), the
configuration positions (flaps, gear, spoilers) to constants, and the dimensional
factors (``qbar``, ``S``, ``cbar``) are divided out.  Tables become smoothed
piecewise-linear functions (softplus ramps); JSBSim clamps tables at their ends, so do
we.  Aircraft using other building blocks raise ``ValueError`` naming the property.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.jsbsim.fdm import (
    FT,
    freeze_fuel,
    make_fdm,
    num_engines,
    set_controls,
    set_initial_state,
    set_landing_configuration,
    start_engines,
)
from ocp.model import symbolic as sym
from ocp.model.aircraft import Aircraft, Limits

__all__ = [
    "LANDING_CONFIG",
    "TAU_UP_S",
    "TAU_DOWN_S",
    "JSBSimAero",
    "TurbineThrust",
    "load_jsbsim_737",
    "read_aero",
    "read_thrust",
    "elevator_range_rad",
    "jsbsim_thrust",
    "measure_spool_lag",
    "ramp_basis",
]

LB = 0.45359237  # kg per pound mass
LBF = 4.4482216152605  # N per pound force
SLUGFT2 = 14.59390294 * FT**2  # kg m^2 per slug ft^2
IN = 0.0254  # m per inch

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

#: First-order fit of the CFM56 spool (N2norm) after +0.3 / -0.3 throttle steps from the
#: trimmed 3-deg glide at 140 kt, 1500 ft, measured with :func:`measure_spool_lag`
#: (least-squares fit over 4 s, JSBSim 1.3.3; 63 % times: 0.88 s up, 0.38 s down).
TAU_UP_S = 0.74
TAU_DOWN_S = 0.32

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


# ----------------------------------------------------------------------------------------
# smoothed tables
# ----------------------------------------------------------------------------------------


def _ramp_coefficients(xs: Sequence[float], ys: Sequence[float]) -> np.ndarray:
    """Coefficients (n+1,) of ``y0 + sum_k c_k ramp(x - x_k)`` for a clamped table."""
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    s = np.diff(ys) / np.diff(xs)
    s_ext = np.concatenate([[0.0], s, [0.0]])
    return np.concatenate([[ys[0]], np.diff(s_ext)])


_FAR = 20.0  # widths: beyond this the softplus ramp equals max(x, 0) to 2e-9 * width


def ramp_basis(
    x: Any,
    xs: Sequence[float],
    width: float,
    used: Sequence[bool],
    domain: tuple[float, float] | None = None,
) -> list[Any]:
    """``[1, ramp(x - x_0), ..., ramp(x - x_{n-1})]`` with softplus ramps (0 where unused).

    With an operating ``domain`` (lo, hi), a knot more than 20 widths below ``lo`` gives
    the exact linear ramp ``x - x_k`` and one more than 20 widths above ``hi`` gives 0:
    identical to the softplus ramp inside the domain (to 2e-9 widths) but far cheaper
    inside an NLP.  Outside the domain the table is then extended linearly instead of
    clamped at those knots.
    """
    out: list[Any] = [1.0]
    for xk, u in zip(xs, used, strict=True):
        if not u:
            out.append(0.0)
        elif domain is not None and xk < domain[0] - _FAR * width:
            out.append(x - xk)
        elif domain is not None and xk > domain[1] + _FAR * width:
            out.append(0.0)
        else:
            out.append(sym.softplus_kink(x - xk, width))
    return out


def _table1d(x: Any, xs: Sequence[float], ys: Sequence[float], width: float) -> Any:
    """Smoothed clamped piecewise-linear table (JSBSim semantics); zero kinks skipped."""
    return sym.piecewise_linear(x, xs, ys, width, extrapolate=False)


def _smooth_abs(x: Any, width: float) -> Any:
    """``|x|`` as ``ramp(x) + ramp(-x)``: exact away from 0, ``2 width ln2`` at 0."""
    return sym.softplus_kink(x, width) + sym.softplus_kink(-x, width)


@dataclass(frozen=True)
class Table2D:
    """Smoothed bilinear table ``f(r, c)`` clamped at its edges (JSBSim 2-D lookup).

    Stored as the tensor-product ramp coefficients ``C`` (n_r+1, n_c+1) with
    ``f = b_r(r)^T C b_c(c)``, ``b`` from :func:`ramp_basis`.
    """

    rows: tuple[float, ...]
    cols: tuple[float, ...]
    coef: tuple[tuple[float, ...], ...]
    row_width: float
    col_width: float
    row_domain: tuple[float, float] | None = None
    col_domain: tuple[float, float] | None = None

    @classmethod
    def from_grid(
        cls,
        rows,
        cols,
        values,
        row_width: float,
        col_width: float,
        row_domain: tuple[float, float] | None = None,
        col_domain: tuple[float, float] | None = None,
    ) -> Table2D:
        """Build from breakpoints ``rows`` (n_r,), ``cols`` (n_c,) and values (n_r, n_c).

        ``row_domain``/``col_domain``: operating ranges; see :func:`ramp_basis`.
        """
        V = np.asarray(values, float)
        Ar = np.column_stack([_ramp_coefficients(rows, e) for e in np.eye(len(rows))])
        Ac = np.column_stack([_ramp_coefficients(cols, e) for e in np.eye(len(cols))])
        C = Ar @ V @ Ac.T
        C[np.abs(C) < 1e-15 * max(1.0, np.abs(V).max())] = 0.0
        return cls(tuple(map(float, rows)), tuple(map(float, cols)),
                   tuple(tuple(map(float, r)) for r in C), row_width, col_width,
                   row_domain, col_domain)

    def __call__(self, r: Any, c: Any) -> Any:
        """Evaluate at row coordinate ``r`` and column coordinate ``c``."""
        C = np.asarray(self.coef)
        br = ramp_basis(
            r, self.rows, self.row_width, np.any(C[1:] != 0, axis=1), self.row_domain
        )
        bc = ramp_basis(
            c, self.cols, self.col_width, np.any(C[:, 1:] != 0, axis=0), self.col_domain
        )
        out: Any = 0.0
        for i, bi in enumerate(br):
            inner: Any = 0.0
            for j, bj in enumerate(bc):
                if C[i, j] != 0.0 and not (isinstance(bj, float) and bj == 0.0):
                    inner = inner + C[i, j] * bj
            if not (isinstance(bi, float) and bi == 0.0):
                out = out + bi * inner
        return out


# ----------------------------------------------------------------------------------------
# aerodynamics
# ----------------------------------------------------------------------------------------

# A factor is ("var", name) | ("abs", name) | ("table", name, xs, ys).
Factor = tuple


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
                        memo[f] = _table1d(env[f[1]], f[2], f[3], self._width(f[1]))
                term = term * memo[f]
            total = total + term
        return total

    def h_over_b(self, h_agl: Any) -> Any:
        """JSBSim's ``aero/h_b-mac-ft``: height of the reference point over span (theta=0)."""
        return (h_agl - self.rp_dz_m) / self.span_m

    def __call__(self, alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl):
        """``(CL, CD, Cm)``; Cm about the CG.  ``h_agl=None`` means out of ground effect."""
        hb = 1.0e3 if h_agl is None else self.h_over_b(h_agl)
        env = {"alpha": alpha, "mach": mach, "delta_e": delta_e, "q_hat": q_hat,
               "alpha_dot_hat": alpha_dot_hat, "hb": hb}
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


def _tabledata(table: ET.Element) -> np.ndarray:
    text = table.findtext("tableData")
    if text is None:
        raise ValueError("JSBSim table without <tableData>")
    return text


def _table_1d(table: ET.Element) -> tuple[str, tuple[float, ...], tuple[float, ...]]:
    ivs = table.findall("independentVar")
    if len(ivs) != 1:
        raise ValueError(f"only 1-D aerodynamic tables are supported, got {len(ivs)}-D")
    data = np.array([float(v) for v in _tabledata(table).split()]).reshape(-1, 2)
    return ivs[0].text.strip(), tuple(data[:, 0]), tuple(data[:, 1])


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
            var, xs, ys = _table_1d(k)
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


def _model_paths(aircraft: str, root: str | Path | None) -> tuple[Path, ET.Element]:
    root_dir = Path(root) if root is not None else Path(jsbsim.get_default_root_dir())
    path = root_dir / "aircraft" / aircraft / f"{aircraft}.xml"
    if not path.is_file():
        raise ValueError(f"aircraft {aircraft!r}: no model file {path}")
    return root_dir, ET.parse(path).getroot()


def _length_m(elem: ET.Element) -> float:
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
    _, xml = _model_paths(aircraft, root)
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
    dims_needed = {"LIFT": ["aero/qbar-psf", "metrics/Sw-sqft"],
                   "DRAG": ["aero/qbar-psf", "metrics/Sw-sqft"],
                   "PITCH": ["aero/qbar-psf", "metrics/Sw-sqft", "metrics/cbarw-ft"]}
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


# ----------------------------------------------------------------------------------------
# thrust
# ----------------------------------------------------------------------------------------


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
        from ocp.model import atmosphere

        sigma = atmosphere.density(h) / atmosphere.RHO0
        n = sym.smooth_min(power + 0.1, 1.0, 0.01)
        up = self.spool_delay_pct_s / (1.0 + 3.0 * (1.0 - n) ** 3 + (1.0 - sigma))
        up = up / self.n2_range_pct
        e = throttle - power
        rate = up * (1.0 + 2.0 * sym.smooth_step(-e, 0.5 * self.spool_width))
        return rate * sym.tanh(e / self.spool_width)


def _table_2d(fn: ET.Element) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    table = fn.find("table")
    ivs = [iv.text.strip() for iv in table.findall("independentVar")]
    if ivs != ["velocities/mach", "atmosphere/density-altitude"]:
        raise ValueError(f"turbine table {fn.get('name')}: unsupported variables {ivs}")
    lines = [ln.split() for ln in _tabledata(table).strip().splitlines() if ln.strip()]
    cols = np.array(lines[0], float)
    body = np.array(lines[1:], float)
    return body[:, 0], cols, body[:, 1:]


# Operating envelope of the landing approach in which the thrust tables are exact; the
# knots outside it are replaced by their exact linear/zero ramps (see ramp_basis).
THRUST_MACH_DOMAIN = (0.05, 0.6)
THRUST_ALT_DOMAIN_FT = (-2000.0, 15000.0)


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
    root_dir, xml = _model_paths(aircraft, root)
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
            *_table_2d(fns[n]),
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


def elevator_range_rad(aircraft: str = "737", root: str | Path | None = None) -> float:
    """Half-range (rad) of the FCS component whose output is ``fcs/elevator-pos-rad``."""
    _, xml = _model_paths(aircraft, root)
    for comp in xml.iter("aerosurface_scale"):
        if (comp.findtext("output") or "").strip() == "fcs/elevator-pos-rad":
            lo = float(comp.findtext("range/min"))
            hi = float(comp.findtext("range/max"))
            if not math.isclose(-lo, hi):
                raise ValueError(f"elevator range ({lo}, {hi}) is not symmetric")
            return hi
    raise ValueError(f"aircraft {aircraft!r}: no aerosurface_scale -> fcs/elevator-pos-rad")


# ----------------------------------------------------------------------------------------
# JSBSim as the truth: thrust and spool measurements
# ----------------------------------------------------------------------------------------


def _landing_fdm(aircraft: str, root) -> jsbsim.FGFDMExec:
    fdm = make_fdm(aircraft, root)
    set_landing_configuration(fdm)
    freeze_fuel(fdm)
    start_engines(fdm)
    return fdm


def jsbsim_thrust(
    power: float, mach: float, h_m: float, fdm: jsbsim.FGFDMExec | None = None,
    aircraft: str = "737", root: str | Path | None = None,
) -> float:
    """Steady thrust (N, all engines) computed by JSBSim itself at throttle = ``power``.

    Uses the engine's trim phase of ``run_ic()`` (N2 at its steady value for the
    throttle).  ``h_m`` is the altitude above sea level, m.
    """
    if fdm is None:
        fdm = _landing_fdm(aircraft, root)
    set_initial_state(fdm, h_m, 0.0, 0.0, 0.0, above_ground=False, mach=mach,
                      throttle=power)
    n = num_engines(fdm)
    return sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n)) * LBF


def measure_spool_lag(
    step: float, aircraft: str = "737", root: str | Path | None = None,
    V_kt: float = 140.0, gamma_deg: float = -3.0, h_agl_ft: float = 1500.0,
    duration_s: float = 4.0,
) -> dict[str, Any]:
    """Throttle step from the trimmed glide; N2norm and thrust histories and fits.

    Returns ``t`` (s), ``power`` (N2norm), ``thrust_N`` arrays, the initial throttle,
    ``tau_fit_s`` (least-squares first-order fit of N2norm), ``t63_power_s`` and
    ``t63_thrust_s`` (time to 63.2 % of the final change).
    """
    from ocp.jsbsim.fdm import trim

    fdm = _landing_fdm(aircraft, root)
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


# ----------------------------------------------------------------------------------------
# the aircraft
# ----------------------------------------------------------------------------------------


def load_jsbsim_737(root: str | Path | None = None, aircraft: str = "737") -> Aircraft:
    """The JSBSim 737 in the landing configuration (flaps full, gear down) as an Aircraft.

    Mass, Iyy and the CG (with the fuel of the model's tanks, which JSBSim adds to the
    inertia as point masses) are read from a live JSBSim executive; the tables from
    the XML.  Limits: see ``docs/aircraft.md``.
    """
    fdm = _landing_fdm(aircraft, root)
    set_initial_state(fdm, 1000.0, 70.0, 0.05, 0.05, throttle=0.5)
    aero = read_aero(fdm, aircraft, root)
    thrust = read_thrust(fdm, aircraft, root)
    de_max = elevator_range_rad(aircraft, root)
    root_dir, xml = _model_paths(aircraft, root)
    mb = xml.find("mass_balance")
    limits = Limits(
        alpha_max_rad=0.20,
        alpha_min_rad=-0.10,
        delta_e_min_rad=-de_max,
        delta_e_max_rad=de_max,
        delta_e_rate_max_rad_s=0.35,
        throttle_min=0.0,
        throttle_max=1.0,
        throttle_rate_max_per_s=0.5,
    )
    return Aircraft(
        name=f"JSBSim {aircraft} (landing configuration)",
        mass_kg=fdm["inertia/weight-lbs"] * LB,
        iyy_kgm2=fdm["inertia/iyy-slugs_ft2"] * SLUGFT2,
        wing_area_m2=fdm["metrics/Sw-sqft"] * FT**2,
        chord_m=aero.chord_m,
        span_m=aero.span_m,
        aero=aero,
        thrust=thrust,
        limits=limits,
        source=str(root_dir / "aircraft" / aircraft / f"{aircraft}.xml"),
        elevator_cmd_per_rad=1.0 / de_max,
        metadata={
            "jsbsim_version": jsbsim.__version__,
            "cg_x_in": fdm["inertia/cg-x-in"],
            "cg_z_in": fdm["inertia/cg-z-in"],
            "aerorp_x_in": fdm["metrics/aero-rp-x-in"],
            "aerorp_z_in": fdm["metrics/aero-rp-z-in"],
            "empty_weight_lbs": float(mb.findtext("emptywt")),
            "weight_lbs": fdm["inertia/weight-lbs"],
            "iyy_slugft2": fdm["inertia/iyy-slugs_ft2"],
            "configuration": dict(LANDING_CONFIG),
        },
    )
