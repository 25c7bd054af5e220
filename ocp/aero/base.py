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
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ocp.model.aero_box import AeroBox

__all__ = ["AeroSource", "KINK_WIDTHS", "source_breakpoints"]


#: Rounding width of the hinge features at a source's breakpoints, per coordinate
#: (alpha rad, Mach, delta_e rad): the smoothing width of the symbolic JSBSim model.
KINK_WIDTHS = (0.002, 0.002, 0.002)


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
