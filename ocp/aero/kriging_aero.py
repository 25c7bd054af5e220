"""The Kriging database as an aircraft's symbolic aerodynamics.

:class:`KrigingAero` is an :class:`ocp.model.aircraft.AeroModel`: the Kriging means of a
database (exported to a ``casadi.Function``, exact derivatives by AD) plus its constant
dynamic derivatives and, optionally, the ground-effect increments of the aircraft's own
JSBSim model (:class:`JSBSimGroundEffect`).  :func:`database_aircraft` puts it into an
:class:`~ocp.model.aircraft.Aircraft`, with the database's box as ``aero_box``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol

import casadi as ca
import numpy as np

from ocp.jsbsim.aero import JSBSimAero
from ocp.model.aero_box import COEFFICIENTS, AeroBox
from ocp.model.aircraft import Aircraft
from surrogate import Kriging, OutputSelection
from surrogate import to_casadi as _to_casadi

__all__ = ["JSBSimGroundEffect", "KrigingAero", "database_aircraft"]


@dataclass(frozen=True, eq=False)
class JSBSimGroundEffect:
    """Ground-effect increments of a symbolic JSBSim model, added to the database.

    ``dC(alpha, mach, delta_e, h_agl) = C_model(h_agl) - C_model(out of ground effect)``
    at zero rates, for C in (CL, CD, Cm about the CG).  For the 737 this is
    ``dCL = (kCLge - 1) CL_wing``, ``dCD = k_i (kCDge CL_ge^2 - CL^2)`` and the CG transfer
    of these forces, taken from the symbolic model (the database itself is out of ground
    effect); zero above ``h/b`` of about 1.1 (32 m for the 737).
    """

    model: Any  # ocp.jsbsim.aero.JSBSimAero

    def __call__(self, alpha: Any, mach: Any, delta_e: Any, h_agl: Any) -> tuple[Any, Any, Any]:
        """Increments (dCL, dCD, dCm); zeros when ``h_agl`` is None."""
        if h_agl is None:
            return 0.0, 0.0, 0.0
        ge = self.model(alpha, mach, delta_e, 0.0, 0.0, h_agl)
        oge = self.model(alpha, mach, delta_e, 0.0, 0.0, None)
        return tuple(a - b for a, b in zip(ge, oge, strict=True))


@dataclass(frozen=True, eq=False)
class KrigingAero:
    """Aerodynamics from a Kriging database (an :class:`ocp.model.aircraft.AeroModel`).

    ``CL = CL_K + CLq q_hat``, ``CD = CD_K``, ``Cm = Cm_K + Cmq q_hat + Cmadot alpha_dot_hat``
    (+ ground-effect increments), with ``C_K`` the Kriging means of the static source
    coefficients (Cm about the source's CG).  ``CLadot`` is dropped: the dynamics need
    CL and CD independent of ``alpha_dot_hat`` (an explicit ODE); for the JSBSim 737 it
    is 0 anyway; for the DATCOM 737 (CLadot = 2.0 per rad, cbar 4.36 m) the neglected
    lift at 70 m/s is ``0.062 alpha_dot`` (rad/s), 6e-3 at 0.1 rad/s.

    Works on floats, NumPy arrays (broadcast) and CasADi SX/MX: symbols call the
    exported :attr:`function` (inlined for SX, a call node for MX), numbers evaluate
    it.  Picklable: the CasADi Function is rebuilt lazily from the fitted model.

    Parameters
    ----------
    model : surrogate.Kriging or surrogate.OutputSelection
        Fitted on the free coordinates of ``(alpha, mach, delta_e)``, outputs (CL, CD, Cm):
        ordinary Kriging, or per output ordinary or gradient-enhanced Kriging (any model
        ``surrogate.to_casadi`` exports).
    free : tuple of 3 bool
        Which of (alpha, mach, delta_e) the model takes.
    CLq, Cmq, Cmadot : float
        Dynamic derivatives per unit ``q_hat`` / ``alpha_dot_hat``.
    ground_effect : callable or None
        ``(alpha, mach, delta_e, h_agl) -> (dCL, dCD, dCm)`` (e.g. :class:`JSBSimGroundEffect`);
        None: out of ground effect at every height.
    name : str
        Name of the exported function.
    """

    model: Kriging | OutputSelection
    free: tuple[bool, bool, bool]
    CLq: float = 0.0
    Cmq: float = 0.0
    Cmadot: float = 0.0
    ground_effect: Any = None
    name: str = "aero_db"
    _fn: Any = field(default=None, init=False, repr=False)

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_fn", None)  # casadi Functions are rebuilt after unpickling
        return state

    @property
    def function(self) -> ca.Function:
        """``casadi.Function(alpha, mach, delta_e) -> (CL, CD, Cm)`` of the Kriging means."""
        fn = self.__dict__.get("_fn")
        if fn is None:
            k = _to_casadi(self.model, check_smoothness=False)
            x = [ca.SX.sym(n) for n in ("alpha", "mach", "delta_e")]
            y = k(ca.vertcat(*[xi for xi, f in zip(x, self.free, strict=True) if f]))
            fn = ca.Function(
                self.name, x, [y[0], y[1], y[2]], ["alpha", "mach", "delta_e"], list(COEFFICIENTS)
            )
            object.__setattr__(self, "_fn", fn)
        return fn

    def static(self, alpha: Any, mach: Any, delta_e: Any) -> tuple[Any, Any, Any]:
        """Kriging means (CL, CD, Cm) at zero rates, out of ground effect."""
        if any(isinstance(v, ca.SX | ca.MX | ca.DM) for v in (alpha, mach, delta_e)):
            return tuple(self.function(alpha, mach, delta_e))
        a, m, d = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (alpha, mach, delta_e)))
        shape = a.shape
        n = max(a.size, 1)
        fm = self.function if n == 1 else self.function.map(n)
        out = fm(a.reshape(1, -1), m.reshape(1, -1), d.reshape(1, -1))
        res = [np.asarray(o, dtype=float).reshape(shape) for o in out]
        if shape == ():
            return tuple(float(r) for r in res)
        return tuple(res)

    def __call__(
        self, alpha: Any, mach: Any, delta_e: Any, q_hat: Any, alpha_dot_hat: Any, h_agl: Any = None
    ) -> tuple[Any, Any, Any]:
        """``(CL, CD, Cm)``, Cm about the CG; ``h_agl=None``: out of ground effect."""
        CL, CD, Cm = self.static(alpha, mach, delta_e)
        CL = CL + self.CLq * q_hat
        Cm = Cm + self.Cmq * q_hat + self.Cmadot * alpha_dot_hat
        if self.ground_effect is not None and h_agl is not None:
            dCL, dCD, dCm = self.ground_effect(alpha, mach, delta_e, h_agl)
            CL, CD, Cm = CL + dCL, CD + dCD, Cm + dCm
        return CL, CD, Cm

    def dynamic_derivatives(self) -> dict[str, float]:
        """``CLq``, ``Cmq``, ``CLadot`` (always 0 here, dropped), ``Cmadot``."""
        return {"CLq": self.CLq, "Cmq": self.Cmq, "CLadot": 0.0, "Cmadot": self.Cmadot}


class FittedDatabase(Protocol):
    """What :func:`database_aircraft` reads of a database (an
    :class:`ocp.aero.database.AeroDatabase`, which imports this module)."""

    @property
    def source_name(self) -> str: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def box(self) -> AeroBox: ...

    def aero(self, ground_effect: JSBSimGroundEffect | None = None) -> KrigingAero:
        """The database as symbolic aerodynamics."""
        ...


def database_aircraft(
    aircraft: Aircraft, database: FittedDatabase, ground_effect: bool | Literal["auto"] = "auto"
) -> Aircraft:
    """``aircraft`` with the database as its aerodynamics (:class:`KrigingAero`).

    Parameters
    ----------
    aircraft : Aircraft
        Mass, inertia, geometry, thrust and limits are kept.
    database : FittedDatabase
        Its box (rad, -, rad) becomes the aircraft's ``aero_box`` (the OCP keeps alpha,
        Mach and elevator inside it, :func:`ocp.landing.config.with_aero_box`).
    ground_effect : bool or "auto"
        Add the ground-effect increments of the aircraft's own symbolic JSBSim model
        (:class:`JSBSimGroundEffect`). "auto": when the aircraft's aero is a JSBSim model.
        False: out of ground effect at every height.
    """
    is_jsb = isinstance(aircraft.aero, JSBSimAero)
    if ground_effect is True and not is_jsb:
        raise ValueError(
            f"ground_effect=True needs a JSBSim aircraft model; "
            f"{aircraft.name!r} has {type(aircraft.aero).__name__}"
        )
    if ground_effect not in (True, False, "auto"):
        raise ValueError(f"ground_effect={ground_effect!r}: allowed True, False, 'auto'")
    ge = JSBSimGroundEffect(aircraft.aero) if (ground_effect and is_jsb) else None
    desc = f"aero: Kriging database of {database.source_name} ({database.n_samples} samples)"
    ac = aircraft.with_aero(database.aero(ge), source=f"{aircraft.source}; {desc}")
    return replace(ac, aero_box=database.box)
