"""JSBSim itself as an exact aerodynamic source (landing configuration, Cm about the CG).

Each point is evaluated by a reused, quiet JSBSim executive
(:func:`ocp.jsbsim.fdm.landing_fdm`): initial conditions (position, altitude, Mach,
``alpha``, ``theta = alpha``, ``q = 0``) and the elevator position are set, ``run_ic()``
computes the aerodynamics, and the totals are read back:

* ``CL = forces/fwz-aero-lbs / (qbar S)``, ``CD = forces/fwx-aero-lbs / (qbar S)``
  (JSBSim 1.3 reports lift and drag positive in these wind-axis properties);
* ``Cm = moments/m-aero-lbsft / (qbar S cbar)``: about the CG, including JSBSim's own
  transfer ``r x F`` from the aerodynamic reference point.

Two JSBSim details are corrected for:

* ``aero/alphadot-rad_sec`` is not zero after ``run_ic()`` (it comes from the
  accelerations of the state just initialised); every axis function that references
  an alpha rate is subtracted, so the result is the static coefficient (alpha_dot = 0);
* ``aero/cl-squared`` (induced drag) is the previous evaluation's lift coefficient
  squared; ``run_ic()`` is repeated until it equals the current ``CL**2``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import numpy as np

from ocp.jsbsim.aero import read_aero
from ocp.jsbsim.b737 import elevator_range_rad
from ocp.jsbsim.fdm import FT, landing_fdm, set_initial_state
from ocp.jsbsim.tables import model_xml
from ocp.model.aero_box import AeroBox

__all__ = ["JSBSimAeroSource", "DEFAULT_BOX"]

#: Landing-configuration box: alpha -8..16 deg, Mach 0.15..0.30, elevator +-0.3 rad.
DEFAULT_BOX = AeroBox(
    alpha=(math.radians(-8.0), math.radians(16.0)),
    mach=(0.15, 0.30),
    delta_e=(-0.3, 0.3),
)

_RATE_PROPS = ("aero/alphadot-rad_sec", "aero/alphadot-deg_sec")


def _rate_functions(xml: ET.Element) -> list[str]:
    """Names of the LIFT/DRAG/PITCH functions that reference an alpha rate."""
    out = []
    for axis in xml.findall("aerodynamics/axis"):
        if axis.get("name") not in ("LIFT", "DRAG", "PITCH"):
            continue
        for fn in axis.findall("function"):
            props = {(p.text or "").strip() for p in fn.iter("property")}
            if props & set(_RATE_PROPS):
                out.append((axis.get("name"), fn.get("name")))
    return out


class JSBSimAeroSource:
    """Exact static coefficients of a JSBSim aircraft in the landing configuration.

    Parameters
    ----------
    aircraft
        JSBSim aircraft name (default the 737 of the ``jsbsim`` wheel).
    root
        JSBSim root directory (default: the wheel's data).
    h_agl_m
        Height of the CG above ground, m; default 1500 ft, out of ground effect
        (``aero/h_b-mac-ft`` > 1.1 leaves ``kCLge = kCDge = 1``).
    box
        Valid input box; default :data:`DEFAULT_BOX`.
    """

    def __init__(
        self,
        aircraft: str = "737",
        root: str | Path | None = None,
        h_agl_m: float = 1500.0 * FT,
        box: AeroBox | None = None,
    ) -> None:
        if not (math.isfinite(h_agl_m) and h_agl_m > 0.0):
            raise ValueError(f"h_agl_m = {h_agl_m}: must be > 0")
        self.aircraft = aircraft
        self.root = root
        self.h_agl_m = float(h_agl_m)
        self.box = DEFAULT_BOX if box is None else box
        self.name = f"JSBSim {aircraft} {jsbsim.__version__} (flaps full, gear down)"
        self._de_max = elevator_range_rad(aircraft, root)
        if self.box.delta_e[0] < -self._de_max - 1e-12 or self.box.delta_e[1] > self._de_max:
            raise ValueError(f"box.delta_e {self.box.delta_e}: outside +-{self._de_max} rad")
        self._fdm = landing_fdm(aircraft, root)
        _, xml = model_xml(aircraft, root)
        self._rate_terms = _rate_functions(xml)
        if any(a != "PITCH" for a, _ in self._rate_terms):
            # Removing them from L and D would not remove their share of the CG transfer.
            raise ValueError(f"{aircraft}: alpha-rate terms in LIFT/DRAG are not supported")
        self._S = self._fdm["metrics/Sw-sqft"]
        self._cbar = self._fdm["metrics/cbarw-ft"]
        self._cmd_per_rad = 1.0 / self._de_max

    @property
    def fdm(self) -> jsbsim.FGFDMExec:
        """The JSBSim executive used for the evaluations (do not reconfigure it)."""
        return self._fdm

    def _point(self, alpha: float, mach: float, delta_e: float) -> tuple[float, float, float]:
        fdm = self._fdm
        set_initial_state(
            fdm,
            self.h_agl_m,
            0.0,
            alpha,
            alpha,
            0.0,
            mach=mach,
            delta_e_rad=delta_e,
            elevator_cmd_per_rad=self._cmd_per_rad,
        )
        for _ in range(5):  # cl-squared consistency (normally already at the 1st pass)
            qs = fdm["aero/qbar-psf"] * self._S
            CL = fdm["forces/fwz-aero-lbs"] / qs
            if abs(fdm["aero/cl-squared"] - CL * CL) <= 1e-13 * max(1.0, CL * CL):
                break
            fdm.run_ic()
        else:
            raise RuntimeError("JSBSim aero/cl-squared did not converge to CL**2")
        if abs(fdm["fcs/elevator-pos-rad"] - delta_e) > 1e-12:
            raise RuntimeError("JSBSim elevator position differs from the command")
        L = fdm["forces/fwz-aero-lbs"]
        D = fdm["forces/fwx-aero-lbs"]
        M = fdm["moments/m-aero-lbsft"]
        for axis, name in self._rate_terms:
            value = fdm[name]
            if axis == "LIFT":
                L -= value
            elif axis == "DRAG":
                D -= value
            else:
                M -= value
        return L / qs, D / qs, M / (qs * self._cbar)

    def evaluate(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """``CL``, ``CD``, ``Cm`` (about the CG) at rows ``X`` (n, 3) = (alpha, mach, de)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.ndim != 2 or X.shape[1] != 3:
            raise ValueError(f"X must have shape (n, 3), got {X.shape}")
        inside = self.box.contains(X)
        if not inside.all():
            i = int(np.argmin(inside))
            raise ValueError(
                f"point {i} = {X[i].tolist()} outside the box "
                f"(lower {self.box.lower.tolist()}, upper {self.box.upper.tolist()})"
            )
        out = np.empty((X.shape[0], 3))
        for i, (a, m, de) in enumerate(X):
            out[i] = self._point(float(a), float(m), float(de))
        return {"CL": out[:, 0], "CD": out[:, 1], "Cm": out[:, 2]}

    def breakpoints(self) -> dict[int, tuple[float, ...]]:
        """Corners of the static coefficients, ``{0: alpha, 1: Mach, 2: delta_e}`` (rad, -):
        the model file's table breakpoints and ``|delta_e|`` (``JSBSimAero.kinks``)."""
        kinks = read_aero(self._fdm, self.aircraft, self.root).kinks()
        return {j: kinks[v] for j, v in enumerate(("alpha", "mach", "delta_e")) if v in kinks}

    def dynamic_derivatives(self) -> dict[str, float]:
        """``CLq``, ``Cmq``, ``CLadot``, ``Cmadot`` of the model file (per unit rate hat)."""
        return read_aero(self._fdm, self.aircraft, self.root).dynamic_derivatives()
