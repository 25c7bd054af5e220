"""Wind fields in the vertical x-h plane of a landing approach.

Conventions (used by every model):

* ``x`` is the along-track position (m), positive in the direction of flight, towards the
  runway; ``h`` is the altitude above the ground (m), positive up.
* ``Wx`` is the horizontal wind (m/s) along ``+x``: a **tailwind is positive**, a headwind
  negative.  ``Wh`` is the vertical wind (m/s), positive up: a **downdraft is negative**.

Every model is a frozen dataclass deriving from :class:`WindField`.  Its
:meth:`WindField.wind` evaluates on Python floats, NumPy arrays (broadcasting) and CasADi
SX/MX symbols alike, and is smooth (C1 at least) so that IPOPT can differentiate it.
:meth:`WindField.casadi_function` returns the field as a ``casadi.Function`` and
:meth:`WindField.jacobian` its exact Jacobian at numeric points.

Models: :class:`NoWind`, :class:`PaperMicroburst` (this module), and
:class:`~ocp.wind_models.OsegueraBowles`, :class:`~ocp.wind_models.MieleWindshear`
(module ``ocp.wind_models``, re-exported here).  :func:`wind_from_config` builds a model
from a TOML table.  Formulas, sources and figures: ``docs/wind.md``.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from functools import cached_property
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from ocp.config import ConfigError, Key, parse_table
from ocp.model import symbolic as sym

__all__ = [
    "WindField",
    "NoWind",
    "PaperMicroburst",
    "OsegueraBowles",  # noqa: F822 (lazy re-export from ocp.wind_models)
    "MieleWindshear",  # noqa: F822
    "WIND_MODELS",
    "DEFAULT_WIND_MODEL",
    "wind_schema",
    "wind_from_config",
    "check_range",
]

_LN2 = math.log(2.0)


def check_range(
    owner: str,
    name: str,
    value: float,
    lo: float | None = None,
    hi: float | None = None,
    unit: str = "",
    lo_open: bool = False,
) -> None:
    """Raise ``ValueError`` naming ``owner.name`` unless ``value`` lies in the range.

    The range is ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``); ``None`` is unbounded.
    Non-finite and non-numeric values are always rejected.
    """
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    ok = ok and math.isfinite(float(value))
    if ok and lo is not None:
        ok = value > lo if lo_open else value >= lo
    if ok and hi is not None:
        ok = value <= hi
    if not ok:
        left = "(" if lo_open else "["
        lo_t = "-inf" if lo is None else f"{lo:g}"
        hi_t = "inf" if hi is None else f"{hi:g}"
        u = f" {unit}" if unit else ""
        raise ValueError(
            f"{owner}.{name} = {value!r} out of range; allowed {left}{lo_t}, {hi_t}]{u}"
        )


def _unit(unit: str) -> dict[str, str]:
    return {"unit": unit}


class WindField(ABC):
    """Protocol and shared machinery of a 2-D wind field ``(Wx, Wh) = wind(x, h)``.

    Subclasses implement :meth:`_wind` with backend-agnostic arithmetic (``ocp.symbolic``),
    and are frozen dataclasses whose fields (with ``metadata={"unit": ...}``) are the
    model parameters in SI units.
    """

    name: ClassVar[str] = "wind"

    @abstractmethod
    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        """Model formula; must use only backend-agnostic operations."""

    def wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        """Wind components at along-track position ``x`` (m) and altitude ``h`` (m).

        Parameters
        ----------
        x, h
            Floats, NumPy arrays (broadcast against each other) or CasADi SX/MX.

        Returns
        -------
        (Wx, Wh)
            Horizontal wind (m/s, tailwind positive) and vertical wind (m/s, up positive).
            Floats for float input, arrays of the broadcast shape for array input, CasADi
            expressions for symbolic input.
        """
        if sym.is_symbolic(x, h):
            return self._wind(x, h)
        xa = np.asarray(x, dtype=float)
        ha = np.asarray(h, dtype=float)
        shape = np.broadcast_shapes(xa.shape, ha.shape)
        wx, wh = self._wind(xa, ha)
        wx = np.broadcast_to(np.asarray(wx, dtype=float), shape).copy()
        wh = np.broadcast_to(np.asarray(wh, dtype=float), shape).copy()
        if shape == ():
            return float(wx), float(wh)
        return wx, wh

    def casadi_function(self) -> ca.Function:
        """``casadi.Function('wind', [x, h], [Wx, Wh])`` built with SX scalars."""
        x = ca.SX.sym("x")
        h = ca.SX.sym("h")
        wx, wh = self._wind(x, h)
        return ca.Function(
            "wind", [x, h], [ca.SX(wx) + 0 * x, ca.SX(wh) + 0 * h], ["x", "h"], ["Wx", "Wh"]
        )

    @cached_property
    def _jacobian_function(self) -> ca.Function:
        x = ca.SX.sym("x")
        h = ca.SX.sym("h")
        wx, wh = self._wind(x, h)
        w = ca.vertcat(ca.SX(wx) + 0 * x, ca.SX(wh) + 0 * h)
        jac = ca.jacobian(w, ca.vertcat(x, h))
        return ca.Function("wind_jac", [x, h], [jac], ["x", "h"], ["J"])

    def jacobian(self, x: Any, h: Any) -> np.ndarray:
        """Exact Jacobian of the wind at numeric points (via CasADi AD).

        Parameters
        ----------
        x, h
            Floats or arrays (broadcast), m.

        Returns
        -------
        numpy.ndarray
            Shape ``broadcast_shape + (2, 2)``:
            ``[[dWx/dx, dWx/dh], [dWh/dx, dWh/dh]]`` in 1/s.
        """
        xa, ha = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(h, dtype=float))
        shape = xa.shape
        n = max(xa.size, 1)
        out = self._jacobian_function(xa.reshape(1, -1), ha.reshape(1, -1)).full()
        jac = out.reshape(2, n, 2).transpose(1, 0, 2)
        return jac.reshape(shape + (2, 2))

    def region(self) -> tuple[float, float] | None:
        """Along-track interval ``(x_start, x_end)`` (m) where the wind is significant.

        ``None`` when the field has no such interval (still air).  Used to shade plots.
        """
        return None

    def parameters(self) -> dict[str, float]:
        """Model parameters (SI units) by field name."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]

    def describe(self) -> str:
        """One-line description: model name and parameters with units."""
        parts = []
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            unit = f.metadata.get("unit", "")
            unit = "" if unit in ("", "-") else f" {unit}"
            parts.append(f"{f.name}={getattr(self, f.name):g}{unit}")
        return f"{self.name}({', '.join(parts)})"


@dataclasses.dataclass(frozen=True)
class NoWind(WindField):
    """Still air: ``Wx = Wh = 0`` everywhere."""

    name: ClassVar[str] = "none"

    def _wind(self, x: Any, h: Any) -> tuple[Any, Any]:
        zero = 0.0 * x + 0.0 * h
        return zero, zero


def _logcosh(u: Any) -> Any:
    """``log(cosh(u))`` without overflow, C-infinity: ``softplus(2u) - u - log 2``."""
    return sym.softplus_kink(2.0 * u, 1.0) - u - _LN2


@dataclasses.dataclass(frozen=True)
class PaperMicroburst(WindField):
    """Microburst of Othman & Kanazaki: headwind ``-KW``, reversal, tailwind ``+KW``.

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

    KW: float = dataclasses.field(default=15.0, metadata=_unit("m/s"))
    X1: float = dataclasses.field(default=1500.0, metadata=_unit("m"))
    XL: float = dataclasses.field(default=4000.0, metadata=_unit("m"))
    h_top: float = dataclasses.field(default=1000.0, metadata=_unit("m"))
    w_top: float = dataclasses.field(default=100.0, metadata=_unit("m"))
    h_bl: float = dataclasses.field(default=0.0, metadata=_unit("m"))

    name: ClassVar[str] = "microburst"
    #: max over s of sin(2 pi s) sin(pi s)^2 = 2 sin^3 cos at pi s = pi/3.
    SHAPE_PEAK: ClassVar[float] = 3.0 * math.sqrt(3.0) / 8.0

    def __post_init__(self) -> None:
        c = type(self).__name__
        check_range(c, "KW", self.KW, 0.0, 100.0, "m/s")
        check_range(c, "X1", self.X1, -1e6, 1e6, "m")
        check_range(c, "XL", self.XL, 1.0, 1e6, "m")
        check_range(c, "h_top", self.h_top, 0.0, 1e5, "m", lo_open=True)
        check_range(c, "w_top", self.w_top, 0.0, 1e5, "m", lo_open=True)
        check_range(c, "h_bl", self.h_bl, 0.0, 1e4, "m")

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


# Models living in ocp.wind_models, re-exported lazily (that module imports this one).
_LAZY = ("OsegueraBowles", "MieleWindshear")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from ocp.model import wind_models

        return getattr(wind_models, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


DEFAULT_WIND_MODEL = "microburst"
WIND_MODELS: tuple[str, ...] = ("none", "microburst", "oseguera_bowles", "miele")


def wind_schema(model: str) -> dict[str, Key]:
    """Config keys of one wind model (besides ``model``), with defaults, units and ranges."""
    if model == "none":
        return {}
    if model == "microburst":
        return {
            "KW": Key(15.0, "m/s", 0.0, 100.0, doc="peak horizontal wind (headwind/tailwind)"),
            "X1": Key(1500.0, "m", -1e6, 1e6, doc="start of the microburst along track"),
            "XL": Key(4000.0, "m", 1.0, 1e6, doc="length of the microburst"),
            "h_top": Key(1000.0, "m", 1.0, 1e5, doc="altitude where the outflow halves"),
            "w_top": Key(100.0, "m", 1.0, 1e5, doc="width of the outflow decay aloft"),
            "h_bl": Key(0.0, "m", 0.0, 1e4, doc="ground boundary layer (0: none)"),
        }
    if model == "oseguera_bowles":
        return {
            "u_max": Key(15.0, "m/s", 0.0, 100.0, doc="peak radial outflow speed"),
            "R": Key(1000.0, "m", 10.0, 1e5, doc="downdraft column radius"),
            "zstar": Key(200.0, "m", 1.0, 1e5, doc="outflow depth scale z*"),
            "eps": Key(30.0, "m", 0.1, 1e4, doc="boundary-layer depth scale epsilon"),
            "x_core": Key(3500.0, "m", -1e6, 1e6, doc="along-track position of the core"),
        }
    if model == "miele":
        return {
            "k": Key(1.0, "-", 0.0, 5.0, doc="windshear intensity (1 = published)"),
            "x0": Key(0.0, "m", -1e6, 1e6, doc="along-track position of the shear's x=0"),
        }
    raise ConfigError(f"unknown wind model {model!r}; allowed: {', '.join(WIND_MODELS)}")


def wind_from_config(table: Mapping[str, Any] | None, prefix: str = "wind") -> WindField:
    """Build a wind model from a TOML table such as ``{model = "microburst", KW = "30 kt"}``.

    ``model`` is one of :data:`WIND_MODELS` (default :data:`DEFAULT_WIND_MODEL`); the other
    keys are that model's (see :func:`wind_schema`) and may carry units.

    Raises
    ------
    ConfigError
        Unknown key or model, wrong unit, value out of range, inconsistent parameters;
        the one-line message names the key.
    """
    table = dict(table or {})
    model_key = Key(DEFAULT_WIND_MODEL, None, choices=WIND_MODELS, kind="str", doc="wind model")
    model = parse_table(
        {"model": table["model"]} if "model" in table else {}, {"model": model_key}, prefix
    )["model"]
    schema = {"model": model_key, **wind_schema(model)}
    values = parse_table(table, schema, prefix)
    values.pop("model")
    try:
        if model == "none":
            return NoWind()
        if model == "microburst":
            return PaperMicroburst(**values)
        from ocp.model import wind_models

        if model == "oseguera_bowles":
            return wind_models.OsegueraBowles(**values)
        return wind_models.MieleWindshear(**values)
    except ValueError as exc:  # cross-parameter checks of the model constructors
        raise ConfigError(f"{prefix}: {exc}") from exc
