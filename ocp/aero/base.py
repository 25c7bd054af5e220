"""The exact-aerodynamic-source interface shared by JSBSim, DATCOM and user sources.

An *exact source* answers static longitudinal coefficients at points of its valid box,
plus constant dynamic derivatives.  It is sampled (never differentiated) to build the
Kriging aerodynamic database, and used as the truth when the database is validated.  Its
valid box is an :class:`~ocp.model.aero_box.AeroBox`.

Conventions (SI, radians):

* inputs ``alpha`` (rad), ``mach`` (-), ``delta_e`` (rad, trailing edge down positive);
* outputs ``CL``, ``CD`` (wind axes) and ``Cm`` about the source's centre of gravity,
  for zero pitch rate and zero alpha rate, out of ground effect;
* dynamic derivatives per unit of the non-dimensional rates ``q_hat = q cbar / (2V)`` and
  ``alpha_dot_hat = alpha_dot cbar / (2V)``: keys ``"CLq"``, ``"Cmq"``, ``"CLadot"``,
  ``"Cmadot"`` (0 where the source has none).

Two optional declarations: ``breakpoints()`` (corners of the coefficients, where the
inputs are warped) and exact input derivatives, ``gradient(X) -> {"CL", "CD", "Cm"}`` of
shape (n, 3) = d/d(alpha, mach, delta_e) (a DATCOM deck's PCHIP tables, a Python function
with its derivatives), which the database can fit by gradient-enhanced Kriging
(:func:`source_gradient`, :func:`gradient_use`). A source whose ``gradient`` exists but is
not available says so with ``has_gradient = False``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from ocp.model.aero_box import AeroBox

__all__ = [
    "AeroSource",
    "DYNAMIC_KEYS",
    "GRADIENT_CHOICES",
    "KINK_WIDTHS",
    "check_points",
    "dynamic_dict",
    "gradient_use",
    "refuse_points",
    "source_breakpoints",
    "source_gradient",
]

#: Values of the database's ``gradient`` setting (:func:`gradient_use`).
GRADIENT_CHOICES = ("auto", "on", "off")


#: Rounding width of the hinge features at a source's breakpoints, per coordinate
#: (alpha rad, Mach, delta_e rad): the smoothing width of the symbolic JSBSim model.
KINK_WIDTHS = (0.002, 0.002, 0.002)


#: Keys of the dynamic derivatives of every source.
DYNAMIC_KEYS = ("CLq", "Cmq", "CLadot", "Cmadot")
_BOX_TOL = 1e-9


def _fmt_box(box: AeroBox) -> str:
    a, m, d = box.alpha, box.mach, box.delta_e
    return (
        f"alpha [{math.degrees(a[0]):g}, {math.degrees(a[1]):g}] deg, "
        f"mach [{m[0]:g}, {m[1]:g}], "
        f"delta_e [{math.degrees(d[0]):g}, {math.degrees(d[1]):g}] deg"
    )


def check_points(X: np.ndarray, box: AeroBox, name: str) -> np.ndarray:
    """Validate query points and clip them onto ``box`` (within 1e-9).

    Parameters
    ----------
    X : array_like, shape (n, 3) or (3,)
        Rows (alpha [rad], mach [-], delta_e [rad]).
    box : AeroBox
    name : str
        Source name used in messages.

    Returns
    -------
    numpy.ndarray, shape (n, 3)

    Raises
    ------
    ValueError
        Wrong shape, non-finite entries, or a point outside the box; the message names the
        first offending row with its angles in degrees.
    """
    X = np.asarray(X, dtype=float)
    if X.ndim == 1 and X.size == 3:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != 3:
        raise ValueError(
            f"{name}: X must have shape (n, 3) = (alpha, mach, delta_e), got {X.shape}"
        )
    bad = ~np.all(np.isfinite(X), axis=1) | ~box.contains(X, tol=_BOX_TOL)
    refuse_points(X, bad, name, f"outside the valid box {_fmt_box(box)}")
    return np.clip(X, box.lower, box.upper)


def refuse_points(X: np.ndarray, bad: np.ndarray, name: str, what: str) -> None:
    """Raise ``ValueError`` naming the first row of ``X`` (n, 3) = (alpha rad, mach,
    delta_e rad) where ``bad`` (n,) holds, its angles in degrees: ``"<name>: point i
    (alpha=... deg, mach=..., delta_e=... deg) is <what>"``; nothing when none is bad."""
    if np.any(bad):
        i = int(np.argmax(bad))
        a, m, d = X[i]
        raise ValueError(
            f"{name}: point {i} (alpha={math.degrees(a):g} deg, mach={m:g}, "
            f"delta_e={math.degrees(d):g} deg) is {what}"
        )


def dynamic_dict(dynamic: Mapping[str, float] | None, name: str) -> dict[str, float]:
    """All of :data:`DYNAMIC_KEYS` from ``dynamic`` (missing ones 0); unknown keys and
    non-finite values raise ``ValueError`` naming the source."""
    out = dict.fromkeys(DYNAMIC_KEYS, 0.0)
    for k, v in (dynamic or {}).items():
        if k not in out:
            raise ValueError(f"{name}: unknown dynamic derivative {k!r}; allowed {DYNAMIC_KEYS}")
        if not math.isfinite(float(v)):
            raise ValueError(f"{name}: dynamic derivative {k}={v} must be finite")
        out[k] = float(v)
    return out


@runtime_checkable
class AeroSource(Protocol):
    """An exact aerodynamic source (see the module docstring)."""

    name: str
    box: AeroBox

    def evaluate(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """Coefficients at the rows of ``X`` (n, 3) = (alpha, mach, delta_e).

        Returns a dict with keys ``"CL"``, ``"CD"``, ``"Cm"``, each of shape (n,).
        Raises ``ValueError`` naming the first point outside :attr:`box`.
        """
        ...

    def dynamic_derivatives(self) -> dict[str, float]:
        """Constant dynamic derivatives ``{"CLq", "Cmq", "CLadot", "Cmadot"}``."""
        ...


def source_breakpoints(source: object) -> dict[int, tuple[float, ...]]:
    """``{coordinate: breakpoints}`` where ``source`` declares corners (optional method
    ``breakpoints()``; coordinates 0 alpha, 1 Mach, 2 delta_e, raw units); ``{}`` if not."""
    fn = getattr(source, "breakpoints", None)
    if fn is None:
        return {}
    return {int(j): tuple(float(b) for b in bs) for j, bs in fn().items() if len(bs)}


def source_gradient(source: object) -> Callable[[np.ndarray], dict[str, np.ndarray]] | None:
    """The source's exact input derivatives ``gradient(X) -> {"CL", "CD", "Cm"}`` (each
    (n, 3), raw units), or None when it declares none (no ``gradient`` method, or
    ``has_gradient`` false)."""
    fn = getattr(source, "gradient", None)
    if not callable(fn) or not getattr(source, "has_gradient", True):
        return None
    return fn


def gradient_use(source: object, gradient: str) -> Literal["auto", "on", "off"]:
    """What the database build does with the ``gradient`` setting for ``source``.

    ``"off"``: ordinary Kriging only (also what ``"auto"`` becomes for a source without
    exact derivatives, e.g. JSBSim); ``"auto"``: ordinary and gradient-enhanced Kriging,
    per output the lower leave-one-out error; ``"on"``: gradient-enhanced Kriging for every
    output.

    Raises
    ------
    ValueError
        ``gradient`` not in :data:`GRADIENT_CHOICES`, or ``"on"`` for a source without
        exact derivatives.
    """
    if gradient not in GRADIENT_CHOICES:
        raise ValueError(f"gradient={gradient!r}: allowed 'auto', 'on' or 'off'")
    if gradient == "off" or source_gradient(source) is not None:
        return gradient  # type: ignore[return-value]
    if gradient == "on":
        raise ValueError(
            f"gradient='on': source {getattr(source, 'name', source)!r} gives no exact "
            "derivatives (no gradient()); use 'auto' or 'off'"
        )
    return "off"
