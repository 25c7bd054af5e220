"""The wind models: the :class:`WindField` base, still air, the project's KW/X1/XL
microburst, the Oseguera-Bowles downburst and the Miele abort-landing windshear.

All follow the conventions of :mod:`ocp.model.wind` (``x`` along track towards the
runway, ``h`` up; ``Wx`` tailwind positive, ``Wh`` up positive) and evaluate on floats,
NumPy arrays and CasADi symbols.  Their parameters are fields declared with
:func:`ocp.config.tunable`: default, unit, range and doc, once, for both the ``[wind]``
table (:func:`ocp.model.wind.wind_from_config`) and the constructors' range checks.
Formulas and references: ``docs/reference/wind.md``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

from ocp.config import tunable
from ocp.model import symbolic as sym
from ocp.model.wind_field import NoWind, WindField, check_range

__all__ = [
    "WindField",
    "NoWind",
    "KWMicroburst",
    "check_range",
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

_LN2 = math.log(2.0)
FT = 0.3048  # m per ft


# --------------------------------------------------------------------------------------
# The project's KW/X1/XL microburst (parameters after Othman & Kanazaki; formula ours)
# --------------------------------------------------------------------------------------


def _logcosh(u: Any) -> Any:
    """``log(cosh(u))`` without overflow, C-infinity: ``softplus(2u) - u - log 2``."""
    return sym.softplus_kink(2.0 * u, 1.0) - u - _LN2


@dataclasses.dataclass(frozen=True)
class KWMicroburst(WindField):
    """The project's KW/X1/XL microburst: headwind ``-KW``, reversal, tailwind ``+KW``.

    Othman & Kanazaki describe their microburst by its peak horizontal wind ``KW``, start
    ``X1`` and length ``XL`` but give no formula that can be checked; this is our formula
    for that description, written in stream-function form so that continuity holds
    exactly (the standard construction of 2-D downburst models), with its downdraft
    checked for scale against the Oseguera-Bowles model and measured microbursts
    (``docs/reference/wind.md``).

    Divergence-free in the x-h plane by construction (stream-function form)::

        s      = (x - X1) / XL                       (0 <= s <= 1 inside the burst)
        A(x)   = -(KW / c) * sin(2 pi s) * sin(pi s)^2,   c = 3*sqrt(3)/8,  0 outside
        Wx     =  A(x)  * g(h)
        Wh     = -A'(x) * G(h),        G(h) = integral_0^h g,   so dWx/dx + dWh/dh = 0

    ``A`` peaks at ``-KW`` (headwind) at ``s = 1/3`` and ``+KW`` (tailwind) at ``s = 2/3``;
    ``A, A', A''`` vanish at both ends, so ``Wx`` is C2 and ``Wh`` C1 across the edges
    (C-infinity elsewhere).  The vertical shape ``g`` is 1 through the approach band and
    decays above ``h_top`` (so ``G`` saturates near ``h_top`` and the downdraft stays
    bounded); an optional boundary layer of thickness ``h_bl`` takes ``Wx`` to 0 at
    ``h = 0``::

        top(h) = (1 + tanh((h_top - h) / w_top)) / 2
        g(h)   = top(h) - top(0) * sech(h / h_bl)^2            (second term only if h_bl > 0)
        G(h)   = [h + w_top*logcosh(h_top/w_top) - w_top*logcosh((h_top - h)/w_top)] / 2
                 - top(0) * h_bl * tanh(h / h_bl)

    ``G(0) = 0``: the downdraft vanishes at the ground.

    Parameters
    ----------
    KW
        Peak horizontal wind (m/s), >= 0.
    X1
        Start of the microburst along track (m).
    XL
        Length of the microburst (m), > 0; the core (wind reversal) is at ``X1 + XL/2``.
    h_top
        Altitude (m) where the horizontal outflow has decayed to half.
    w_top
        Width (m) of that decay.
    h_bl
        Ground boundary-layer thickness (m); 0 disables it (full ``Wx`` down to ``h = 0``).
    """

    KW: float = tunable(15.0, "m/s", 0.0, 100.0, doc="peak horizontal wind (headwind/tailwind)")
    X1: float = tunable(1500.0, "m", -1e6, 1e6, doc="start of the microburst along track")
    XL: float = tunable(4000.0, "m", 1.0, 1e6, doc="length of the microburst")
    h_top: float = tunable(1000.0, "m", 1.0, 1e5, doc="altitude where the outflow halves")
    w_top: float = tunable(100.0, "m", 1.0, 1e5, doc="width of the outflow decay aloft")
    h_bl: float = tunable(0.0, "m", 0.0, 1e4, doc="ground boundary layer (0: none)")

    name: ClassVar[str] = "microburst"
    #: max over s of sin(2 pi s) sin(pi s)^2 = 2 sin^3 cos at pi s = pi/3.
    SHAPE_PEAK: ClassVar[float] = 3.0 * math.sqrt(3.0) / 8.0

    def __post_init__(self) -> None:
        self._check_ranges()

    @property
    def x_core(self) -> float:
        """Centre of the microburst (wind reversal, strongest downdraft), m."""
        return self.X1 + 0.5 * self.XL

    def region(self) -> tuple[float, float]:
        """The support ``(X1, X1 + XL)`` of the microburst, m."""
        return (self.X1, self.X1 + self.XL)

    def shape_x(self, x: Any) -> tuple[Any, Any]:
        """Along-track shape ``A(x)`` (m/s) and its derivative ``A'(x)`` (1/s)."""
        s = (x - self.X1) / self.XL
        inside = (s > 0.0) * (s < 1.0)
        # Evaluate the trig form on a clamped argument so the outside branch stays tame.
        sp = sym.if_else(inside, s, 0.0 * s)
        k = self.KW / self.SHAPE_PEAK
        sn = sym.sin(math.pi * sp)
        cs = sym.cos(math.pi * sp)
        # sin(2 pi s) sin(pi s)^2 = 2 sin^3 cos
        a = -k * 2.0 * sn**3 * cs
        # d/ds (2 sin^3 cos) = 2 pi (3 sin^2 cos^2 - sin^4)
        da = -k * 2.0 * math.pi * (3.0 * sn**2 * cs**2 - sn**4) / self.XL
        return sym.if_else(inside, a, 0.0 * s), sym.if_else(inside, da, 0.0 * s)

    def _top(self, h: Any) -> Any:
        return 0.5 * (1.0 + sym.tanh((self.h_top - h) / self.w_top))

    def shape_h(self, h: Any) -> tuple[Any, Any]:
        """Vertical shape ``g(h)`` (-) and its integral ``G(h)`` (m), ``G(0) = 0``."""
        w = self.w_top
        g = self._top(h)
        big_g = 0.5 * (h + w * _logcosh(self.h_top / w) - w * _logcosh((self.h_top - h) / w))
        if self.h_bl > 0.0:  # a parameter, not a symbol
            top0 = 0.5 * (1.0 + math.tanh(self.h_top / w))
            t = sym.tanh(h / self.h_bl)
            g = g - top0 * (1.0 - t * t)
            big_g = big_g - top0 * self.h_bl * t
        return g, big_g

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        a, da = self.shape_x(x)
        g, big_g = self.shape_h(h)
        return a * g, -da * big_g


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

    u_max: float = tunable(15.0, "m/s", 0.0, 100.0, doc="peak radial outflow speed")
    R: float = tunable(1000.0, "m", 10.0, 1e5, doc="downdraft column radius")
    zstar: float = tunable(200.0, "m", 1.0, 1e5, doc="outflow depth scale z*")
    eps: float = tunable(30.0, "m", 0.1, 1e4, doc="boundary-layer depth scale epsilon")
    x_core: float = tunable(3500.0, "m", -1e6, 1e6, doc="along-track position of the core")

    name: ClassVar[str] = "oseguera_bowles"

    def __post_init__(self) -> None:
        self._check_ranges()
        c = type(self).__name__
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
    conditions, equal to the published constants to 6 digits); see ``docs/reference/wind.md``.

    Parameters
    ----------
    k
        Windshear intensity (-); 1 is the published case.
    x0
        Along-track position (m) of the shear's origin ``x = 0 ft``.
    """

    k: float = tunable(1.0, "-", 0.0, 5.0, doc="windshear intensity (1 = published)")
    x0: float = tunable(0.0, "m", -1e6, 1e6, doc="along-track position of the shear's x=0")

    name: ClassVar[str] = "miele"
    A: ClassVar = staticmethod(miele_A)
    B: ClassVar = staticmethod(miele_B)
    dA: ClassVar = staticmethod(miele_dA)
    dB: ClassVar = staticmethod(miele_dB)

    def __post_init__(self) -> None:
        self._check_ranges()

    def region(self) -> tuple[float, float]:
        """The shear zone ``x0 + [0, 4600 ft]`` (m); the wind is constant outside it."""
        return (self.x0, self.x0 + 4600.0 * FT)

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        xf = (x - self.x0) / FT
        hf = h / FT
        wx = self.k * miele_A(xf) * FT
        wh = self.k * (hf / MIELE_H_STAR_FT) * miele_B(xf) * FT
        return wx, wh
