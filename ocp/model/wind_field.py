"""The wind-field base: the :class:`WindField` protocol and shared machinery, the range
check of model parameters, and still air (:class:`NoWind`).

Conventions (every model): ``x`` along track towards the runway, ``h`` up; ``Wx`` tailwind
positive, ``Wh`` up positive.  A model evaluates on floats, NumPy arrays and CasADi
symbols alike.  The models themselves live in :mod:`ocp.model.wind_models`; the registry
and the ``[wind]`` table in :mod:`ocp.model.wind`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from abc import ABC, abstractmethod
from functools import cached_property
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from ocp.config import key_of
from ocp.model import symbolic as sym

__all__ = ["WindField", "NoWind", "check_range"]


# --------------------------------------------------------------------------------------
# The base: range check, WindField, still air
# --------------------------------------------------------------------------------------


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


class WindField(ABC):
    """Protocol and shared machinery of a 2-D wind field ``(Wx, Wh) = wind(x, h)``.

    Subclasses implement :meth:`_wind` with backend-agnostic arithmetic (``ocp.model.symbolic``),
    and are frozen dataclasses whose fields (declared with :func:`ocp.config.tunable`) are
    the model parameters in SI units; their ``__post_init__`` calls
    :meth:`_check_ranges`.
    """

    name: ClassVar[str] = "wind"

    def _check_ranges(self) -> None:
        """Raise ``ValueError`` (:func:`check_range`) for a parameter outside its declared
        range, in field order."""
        owner = type(self).__name__
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            spec = key_of(f)
            if spec is None or spec.unit is None:
                continue
            lo, hi = spec.si_bounds()
            value = getattr(self, f.name)
            check_range(owner, f.name, value, lo, hi, spec.si_unit or "", spec.lo_open)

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

    def with_symbols(self, values: dict[str, Any]) -> WindField:
        """A copy whose parameters ``values`` (field name -> CasADi symbol or expression)
        replace the numeric ones, for a wind model inside an NLP (its parameters as NLP
        parameters or decision variables). The range checks are not run on symbols; a
        model that needs a parameter as a number (``math`` functions, a branch) raises
        ``ValueError`` when evaluated with it symbolic (see ``LongitudinalDynamics``).

        Raises
        ------
        ValueError
            A name that is not a parameter of the model.
        """
        names = {f.name for f in dataclasses.fields(self)}  # type: ignore[arg-type]
        bad = sorted(set(values) - names)
        if bad:
            raise ValueError(
                f"{type(self).__name__}: no parameter {', '.join(bad)}; "
                f"parameters: {', '.join(sorted(names))}"
            )
        out = copy.copy(self)
        out.__dict__.pop("_jacobian_function", None)  # a cached numeric Function
        for k, v in values.items():
            object.__setattr__(out, k, v)
        return out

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
