"""Literature wind models: Oseguera-Bowles downburst and the Miele abort-landing windshear.

Both follow the conventions of :mod:`ocp.wind` (``x`` along track towards the runway,
``h`` up; ``Wx`` tailwind positive, ``Wh`` up positive) and evaluate on floats, NumPy
arrays and CasADi symbols.  Formulas and references: ``docs/wind.md``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

from ocp.model import symbolic as sym
from ocp.model.wind import WindField, check_range

__all__ = [
    "OsegueraBowles",
    "MieleWindshear",
    "radial_shape",
    "RADIAL_PEAK_S",
    "RADIAL_PEAK",
    "FT",
    "MIELE_A",
    "MIELE_B",
    "MIELE_C",
    "MIELE_D",
    "MIELE_E",
    "MIELE_H_STAR_FT",
    "miele_A",
    "miele_B",
    "miele_dA",
    "miele_dB",
]

FT = 0.3048  # m per ft


# --------------------------------------------------------------------------------------
# Oseguera-Bowles downburst
# --------------------------------------------------------------------------------------


def _radial_peak() -> tuple[float, float]:
    """Maximiser and maximum of ``(1 - exp(-s^2)) / s``: root of ``(1 + 2q) e^-q = 1``."""
    q = 1.25
    for _ in range(50):
        f = (1.0 + 2.0 * q) * math.exp(-q) - 1.0
        df = (1.0 - 2.0 * q) * math.exp(-q)
        q -= f / df
    s = math.sqrt(q)
    return s, (1.0 - math.exp(-q)) / s


RADIAL_PEAK_S, RADIAL_PEAK = _radial_peak()  # 1.1209, 0.6382

_Q_SERIES = 1e-3  # below this q the Taylor series of (1 - e^-q)/q is used


def radial_shape(q: Any) -> Any:
    """``phi(q) = (1 - exp(-q)) / q``, entire and positive, ``phi(0) = 1``.

    For ``q < 1e-3`` the series ``1 - q/2 + q^2/6 - q^3/24`` (error < 1e-14) is used; the
    exact branch is evaluated on a substituted argument there, so neither branch nor its
    derivative ever divides by zero (the "double where" trick).
    """
    small = q < _Q_SERIES
    q_safe = sym.if_else(small, 1.0 + 0.0 * q, q)
    exact = (1.0 - sym.exp(-q_safe)) / q_safe
    series = 1.0 - q / 2.0 + q * q / 6.0 - q * q * q / 24.0
    return sym.if_else(small, series, exact)


def _unit(unit: str) -> dict[str, str]:
    return {"unit": unit}


@dataclasses.dataclass(frozen=True)
class OsegueraBowles(WindField):
    """Axisymmetric analytic downburst of Oseguera & Bowles (NASA TM-100632, 1988).

    In cylindrical coordinates (``r`` from the core, ``z`` up, ``q = (r/R)^2``)::

        u(r, z) = (lam R^2 / (2 r)) (1 - exp(-q)) F(z) = (lam r / 2) phi(q) F(z)
        w(r, z) = -lam exp(-q) Phi(z)
        F(z)    = exp(-z/zstar) - exp(-z/eps)
        Phi(z)  = integral_0^z F = zstar (1 - exp(-z/zstar)) - eps (1 - exp(-z/eps))

    which satisfies ``(1/r) d(r u)/dr + dw/dz = 0`` exactly.  Along the track (the vertical
    plane through the core, ``r = |x - x_core|``, outflow pointing away from the core)::

        Wx = lam (x - x_core) / 2 * phi((x - x_core)^2 / R^2) * F(h)
        Wh = w(|x - x_core|, h)

    smooth in ``x`` (``phi`` is entire), headwind before the core, tailwind after it.
    Peak outflow ``u_max`` at ``r = 1.1209 R`` and ``z = z_peak``; strongest downdraft on
    the axis; ``Wx = Wh = 0`` at ``h = 0``.

    Parameters
    ----------
    u_max
        Peak radial outflow speed (m/s); sets ``lam`` (see :attr:`lam`,
        :meth:`from_lambda`).
    R
        Radius of the downdraft column (m).
    zstar
        Characteristic depth of the outflow (m), must exceed ``eps``.
    eps
        Characteristic depth of the ground boundary layer (m).
    x_core
        Along-track position of the downburst axis (m).
    """

    u_max: float = dataclasses.field(default=15.0, metadata=_unit("m/s"))
    R: float = dataclasses.field(default=1000.0, metadata=_unit("m"))
    zstar: float = dataclasses.field(default=200.0, metadata=_unit("m"))
    eps: float = dataclasses.field(default=30.0, metadata=_unit("m"))
    x_core: float = dataclasses.field(default=3500.0, metadata=_unit("m"))

    name: ClassVar[str] = "oseguera_bowles"

    def __post_init__(self) -> None:
        c = type(self).__name__
        check_range(c, "u_max", self.u_max, 0.0, 100.0, "m/s")
        check_range(c, "R", self.R, 0.0, 1e5, "m", lo_open=True)
        check_range(c, "zstar", self.zstar, 0.0, 1e5, "m", lo_open=True)
        check_range(c, "eps", self.eps, 0.0, 1e5, "m", lo_open=True)
        check_range(c, "x_core", self.x_core, -1e6, 1e6, "m")
        if not self.zstar > self.eps:
            raise ValueError(
                f"{c}: zstar ({self.zstar:g} m) must be greater than eps ({self.eps:g} m)"
            )

    @property
    def z_peak(self) -> float:
        """Altitude of the peak outflow (m): ``ln(zstar/eps) zstar eps / (zstar - eps)``."""
        zs, ep = self.zstar, self.eps
        return math.log(zs / ep) * zs * ep / (zs - ep)

    @property
    def lam(self) -> float:
        """Scale factor ``lam`` (1/s) giving the peak outflow :attr:`u_max`."""
        f_peak = math.exp(-self.z_peak / self.zstar) - math.exp(-self.z_peak / self.eps)
        return 2.0 * self.u_max / (self.R * RADIAL_PEAK * f_peak)

    @classmethod
    def from_lambda(
        cls,
        lam: float,
        R: float = 1000.0,
        zstar: float = 200.0,
        eps: float = 30.0,
        x_core: float = 3500.0,
    ) -> OsegueraBowles:
        """Build from the published scale factor ``lam`` (1/s) instead of ``u_max``."""
        check_range(cls.__name__, "lam", lam, 0.0, 10.0, "1/s")
        probe = cls(1.0, R, zstar, eps, x_core)
        return cls(lam / probe.lam, R, zstar, eps, x_core)

    def region(self) -> tuple[float, float]:
        """``x_core -/+ 3 R`` (m), the downdraft column and the peak outflow ring.

        Beyond it the downdraft is below 1.3e-4 of its axis value, but the outflow decays
        only like ``1/r`` (52 % of its peak at ``3 R``).
        """
        return (self.x_core - 3.0 * self.R, self.x_core + 3.0 * self.R)

    def vertical(self, z: Any) -> tuple[Any, Any]:
        """``F(z)`` (-) and its integral ``Phi(z)`` (m)."""
        ez = sym.exp(-z / self.zstar)
        ee = sym.exp(-z / self.eps)
        return ez - ee, self.zstar * (1.0 - ez) - self.eps * (1.0 - ee)

    def radial(self, r: Any, z: Any) -> tuple[Any, Any]:
        """Cylindrical components ``(u, w)`` (m/s) at radius ``r`` (m) and height ``z`` (m)."""
        q = (r / self.R) ** 2
        f, phi_z = self.vertical(z)
        lam = self.lam
        return 0.5 * lam * r * radial_shape(q) * f, -lam * sym.exp(-q) * phi_z

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        # u(r) * sign(x - x_core) = lam (x - x_core)/2 phi(q) F: odd and smooth in x.
        return self.radial(x - self.x_core, h)


# --------------------------------------------------------------------------------------
# Miele / Bulirsch-Montrone-Pesch abort-landing windshear (feet units)
# --------------------------------------------------------------------------------------

MIELE_A = 6e-8  # ft^-2 s^-1
MIELE_B = -4e-11  # ft^-3 s^-1
MIELE_C = -math.log(25.0 / 30.6) * 1e-12  # ft^-4
MIELE_H_STAR_FT = 1000.0  # ft


def _miele_b2(x: float) -> tuple[float, float]:
    v = -51.0 * math.exp(-MIELE_C * (x - 2300.0) ** 4)
    return v, v * (-4.0 * MIELE_C * (x - 2300.0) ** 3)


def _miele_de() -> tuple[float, float]:
    """``d, e`` making ``d x^3 + e x^4`` meet ``-51 exp(-c (x-2300)^4)`` C1 at 500 ft."""
    v, dv = _miele_b2(500.0)
    # [500^3 500^4; 3*500^2 4*500^3] [d; e] = [v; dv], solved by Cramer's rule
    a11, a12, a21, a22 = 500.0**3, 500.0**4, 3 * 500.0**2, 4 * 500.0**3
    det = a11 * a22 - a12 * a21
    return (v * a22 - a12 * dv) / det, (a11 * dv - a21 * v) / det


MIELE_D, MIELE_E = _miele_de()  # -8.028808625e-8 ft^-2 s^-1, 6.280834899e-11 ft^-3 s^-1


def _pieces(x: Any, p0: Any, p1: Any, p2: Any, p3: Any, p4: Any) -> Any:
    """Select the piece of the 0 / 500 / 4100 / 4600 ft partition."""
    return sym.if_else(
        x <= 0.0,
        p0,
        sym.if_else(x <= 500.0, p1, sym.if_else(x <= 4100.0, p2, sym.if_else(x <= 4600.0, p3, p4))),
    )


def miele_A(x: Any) -> Any:
    """Horizontal wind shape ``A(x)`` (ft/s) at ``x`` (ft); ``Wx = k A``."""
    y = 4600.0 - x
    return _pieces(
        x,
        -50.0 + 0.0 * x,
        -50.0 + MIELE_A * x**3 + MIELE_B * x**4,
        0.025 * (x - 2300.0),
        50.0 - MIELE_A * y**3 - MIELE_B * y**4,
        50.0 + 0.0 * x,
    )


def miele_dA(x: Any) -> Any:
    """``dA/dx`` (1/s) at ``x`` (ft)."""
    y = 4600.0 - x
    return _pieces(
        x,
        0.0 * x,
        3.0 * MIELE_A * x**2 + 4.0 * MIELE_B * x**3,
        0.025 + 0.0 * x,
        3.0 * MIELE_A * y**2 + 4.0 * MIELE_B * y**3,
        0.0 * x,
    )


def miele_B(x: Any) -> Any:
    """Vertical wind shape ``B(x)`` (ft/s) at ``x`` (ft); ``Wh = k (h / 1000 ft) B``."""
    y = 4600.0 - x
    return _pieces(
        x,
        0.0 * x,
        MIELE_D * x**3 + MIELE_E * x**4,
        -51.0 * sym.exp(-MIELE_C * (x - 2300.0) ** 4),
        MIELE_D * y**3 + MIELE_E * y**4,
        0.0 * x,
    )


def miele_dB(x: Any) -> Any:
    """``dB/dx`` (1/s) at ``x`` (ft)."""
    y = 4600.0 - x
    u = x - 2300.0
    return _pieces(
        x,
        0.0 * x,
        3.0 * MIELE_D * x**2 + 4.0 * MIELE_E * x**3,
        204.0 * MIELE_C * u**3 * sym.exp(-MIELE_C * u**4),
        -(3.0 * MIELE_D * y**2 + 4.0 * MIELE_E * y**3),
        0.0 * x,
    )


@dataclasses.dataclass(frozen=True)
class MieleWindshear(WindField):
    """Windshear of the abort-landing problem (Miele et al. 1987; Bulirsch et al. 1991).

    In feet and ft/s, with ``xf = (x - x0) / 0.3048 ft`` and ``hf = h / 0.3048 ft``::

        Wx = k A(xf),      Wh = k (hf / 1000) B(xf)

    ``A`` and ``B`` are piecewise (joins at 0, 500, 4100 and 4600 ft, constant outside
    [0, 4600] ft); see :func:`miele_A`, :func:`miele_B`.  This class converts to SI.
    The joins are C1 (A exactly by construction, B with ``d, e`` re-derived from the C1
    conditions, equal to the published constants to 6 digits); see ``docs/wind.md``.

    Parameters
    ----------
    k
        Windshear intensity (-); 1 is the published case.
    x0
        Along-track position (m) of the shear's origin ``x = 0 ft``.
    """

    k: float = dataclasses.field(default=1.0, metadata=_unit("-"))
    x0: float = dataclasses.field(default=0.0, metadata=_unit("m"))

    name: ClassVar[str] = "miele"
    A: ClassVar = staticmethod(miele_A)
    B: ClassVar = staticmethod(miele_B)
    dA: ClassVar = staticmethod(miele_dA)
    dB: ClassVar = staticmethod(miele_dB)

    def __post_init__(self) -> None:
        c = type(self).__name__
        check_range(c, "k", self.k, 0.0, 5.0, "-")
        check_range(c, "x0", self.x0, -1e6, 1e6, "m")

    def region(self) -> tuple[float, float]:
        """The shear zone ``x0 + [0, 4600 ft]`` (m); the wind is constant outside it."""
        return (self.x0, self.x0 + 4600.0 * FT)

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        xf = (x - self.x0) / FT
        hf = h / FT
        wx = self.k * miele_A(xf) * FT
        wh = self.k * (hf / MIELE_H_STAR_FT) * miele_B(xf) * FT
        return wx, wh
