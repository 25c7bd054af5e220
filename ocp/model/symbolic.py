"""Backend-agnostic elementary functions and C-infinity smoothings of kinks.

Model code (wind, aerodynamics, thrust, dynamics) is written once and must evaluate on
Python floats, NumPy arrays and CasADi SX/MX symbols.  The functions here dispatch on the
argument type: CasADi symbols go to ``casadi``, everything else to ``numpy``.

The smoothings replace the non-differentiable ``max``, ``min``, ``abs`` and the kinks of
piecewise-linear tables by C-infinity functions whose deviation from the exact kink is
bounded and documented:

* ``smooth_abs(x, eps) = sqrt(x^2 + eps^2) - eps``: exact at 0, error at most ``eps``
  (approaches ``|x| - eps`` as ``|x| -> inf``; the shift by ``eps`` keeps ``f(0) = 0``).
* ``smooth_max(a, b, eps) = (a + b + sqrt((a-b)^2 + eps^2)) / 2``: error at most ``eps/2``,
  largest where ``a == b``.
* ``softplus_kink(x, width)``: ``width * log(1 + exp(x/width))``, the smoothed ``max(x, 0)``,
  error at most ``width*log 2`` at ``x = 0`` and below ``width*exp(-|x|/width)`` away.
* ``piecewise_linear(x, xs, ys, width)``: a piecewise-linear table as a sum of softplus
  ramps; away from the breakpoints by more than a few ``width`` it equals the table to
  machine precision, which is what lets tests compare against JSBSim to 1e-6.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

__all__ = [
    "is_symbolic",
    "exp",
    "log",
    "sqrt",
    "sin",
    "cos",
    "tan",
    "tanh",
    "atan2",
    "arctan",
    "if_else",
    "smooth_abs",
    "smooth_max",
    "smooth_min",
    "softplus_kink",
    "smooth_step",
    "piecewise_linear",
    "clip_smooth",
]

_SYMBOLIC = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*args: Any) -> bool:
    """True when any argument is a CasADi SX, MX or DM."""
    return any(isinstance(a, _SYMBOLIC) for a in args)


def exp(x: Any) -> Any:
    """Exponential."""
    return ca.exp(x) if is_symbolic(x) else np.exp(x)


def log(x: Any) -> Any:
    """Natural logarithm."""
    return ca.log(x) if is_symbolic(x) else np.log(x)


def sqrt(x: Any) -> Any:
    """Square root."""
    return ca.sqrt(x) if is_symbolic(x) else np.sqrt(x)


def sin(x: Any) -> Any:
    """Sine (rad)."""
    return ca.sin(x) if is_symbolic(x) else np.sin(x)


def cos(x: Any) -> Any:
    """Cosine (rad)."""
    return ca.cos(x) if is_symbolic(x) else np.cos(x)


def tan(x: Any) -> Any:
    """Tangent (rad)."""
    return ca.tan(x) if is_symbolic(x) else np.tan(x)


def tanh(x: Any) -> Any:
    """Hyperbolic tangent."""
    return ca.tanh(x) if is_symbolic(x) else np.tanh(x)


def arctan(x: Any) -> Any:
    """Arc tangent (rad)."""
    return ca.atan(x) if is_symbolic(x) else np.arctan(x)


def atan2(y: Any, x: Any) -> Any:
    """Four-quadrant arc tangent of ``y / x`` (rad)."""
    return ca.atan2(y, x) if is_symbolic(y, x) else np.arctan2(y, x)


def if_else(cond: Any, a: Any, b: Any) -> Any:
    """``a`` where ``cond`` else ``b``.  Not smooth: use only on non-decision quantities."""
    if is_symbolic(cond, a, b):
        return ca.if_else(cond, a, b)
    return np.where(cond, a, b)


def softplus_kink(x: Any, width: float) -> Any:
    """Smoothed ``max(x, 0)``: ``width * log(1 + exp(x / width))``, overflow-safe.

    Written as ``max(x,0) + width*log(1 + exp(-|x|/width))`` for numbers, and in the
    algebraically equal form with ``log1p``-free CasADi operations for symbols.
    """
    if is_symbolic(x):
        # Overflow-safe and smooth: for x >> 0 use x + w*log(1+exp(-x/w)).
        z = x / width
        return width * ca.if_else(z > 0, z + ca.log1p(ca.exp(-z)), ca.log1p(ca.exp(z)))
    z = np.asarray(x, dtype=float) / width
    out = width * (np.maximum(z, 0.0) + np.log1p(np.exp(-np.abs(z))))
    return out if np.ndim(x) else float(out)


def smooth_abs(x: Any, eps: float) -> Any:
    """``sqrt(x^2 + eps^2) - eps``; equals 0 at 0, within ``eps`` of ``|x|``."""
    return sqrt(x * x + eps * eps) - eps


def smooth_max(a: Any, b: Any, eps: float) -> Any:
    """Smoothed ``max(a, b)``, within ``eps/2`` of the exact value (worst at ``a == b``)."""
    d = a - b
    return 0.5 * (a + b + sqrt(d * d + eps * eps))


def smooth_min(a: Any, b: Any, eps: float) -> Any:
    """Smoothed ``min(a, b)``, within ``eps/2`` of the exact value (worst at ``a == b``)."""
    d = a - b
    return 0.5 * (a + b - sqrt(d * d + eps * eps))


def smooth_step(x: Any, width: float) -> Any:
    """Logistic step from 0 (``x << 0``) to 1 (``x >> 0``): ``(1 + tanh(x/width)) / 2``."""
    return 0.5 * (1.0 + tanh(x / width))


def clip_smooth(x: Any, lo: float, hi: float, width: float) -> Any:
    """Smoothed ``clip(x, lo, hi)`` built from two softplus kinks."""
    return lo + softplus_kink(x - lo, width) - softplus_kink(x - hi, width)


def piecewise_linear(
    x: Any, xs: Sequence[float], ys: Sequence[float], width: float, extrapolate: bool = True
) -> Any:
    """Smoothed piecewise-linear interpolation of the table ``(xs, ys)``.

    The table is rewritten as ``y0 + s0*(x - x0) + sum_k (s_k - s_{k-1}) * ramp(x - x_k)``
    with ``ramp`` the softplus kink of the given ``width``.  With ``extrapolate`` the end
    slopes continue beyond the table (JSBSim instead clamps: pass ``extrapolate=False``
    to add the clamping kinks at both ends as well).

    Parameters
    ----------
    x
        Abscissa (float, array or CasADi symbol).
    xs, ys
        Breakpoints (strictly increasing) and values, shape (n,), n >= 2.
    width
        Smoothing width in the units of ``x``; the deviation from the exact table is
        ``|slope change| * width * log 2`` at a breakpoint and decays like
        ``exp(-distance / width)``.
    """
    xs = [float(v) for v in xs]
    ys = [float(v) for v in ys]
    n_min = 2 if extrapolate else 1
    if len(xs) != len(ys) or len(xs) < n_min:
        raise ValueError(
            f"piecewise_linear needs >= {n_min} breakpoints of equal length, got {len(xs)}"
        )
    if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
        raise ValueError(f"piecewise_linear breakpoints must increase strictly: {xs}")
    slopes = [(ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]) for i in range(len(xs) - 1)]
    if extrapolate:
        out = ys[0] + slopes[0] * (x - xs[0])
        knots = xs[1:-1]
    else:
        slopes = [0.0, *slopes, 0.0]
        out = ys[0] + 0.0 * x
        knots = xs
    for k, xk in enumerate(knots):
        change = slopes[k + 1] - slopes[k]
        if change != 0.0:  # a straight run of the table adds no kink
            out = out + change * softplus_kink(x - xk, width)
    return out
