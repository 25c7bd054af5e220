"""Hermite-Simpson collocation (separated form), fourth order.

On ``[t_k, t_k + h]`` with node values ``x_k, x_{k+1}``, ``f_k, f_{k+1}`` and the midpoint
state ``x_m`` as a decision variable::

    x_m - (x_k + x_{k+1}) / 2 - h/8 (f_k - f_{k+1}) = 0        Hermite interpolant
    x_{k+1} - x_k - h/6 (f_k + 4 f(x_m, u_m) + f_{k+1}) = 0     Simpson defect
    u_m = (u_k + u_{k+1}) / 2                                  piecewise-linear control

The *separated* form (midpoint states are variables) is mathematically the same as the
compressed one but keeps every evaluation of ``f`` on decision variables directly, so the
Hessian of the Lagrangian is a sum of small per-point blocks: on the landing problem it
builds and iterates several times faster than the compressed form, where ``f(x_m)`` nests
``f(x_k)`` and ``f(x_{k+1})``.

The midpoint control is *not* a free variable: classic Hermite-Simpson with free midpoint
controls lets a control alternate between node and midpoint values, which the dynamics
filter but an aircraft cannot fly.  The running cost uses Simpson's rule and path
constraints hold at nodes and midpoints.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ocp.solver.collocation.base import Transcription

__all__ = ["HermiteSimpson"]


class HermiteSimpson(Transcription):
    """Separated Hermite-Simpson collocation with linear controls on each interval."""

    name = "hermite-simpson"
    tau = np.array([0.5])
    quadrature = np.array([1.0, 4.0, 1.0]) / 6.0
    elementwise_defects = True

    def defects(self, xk, xk1, x_inner, fk, fk1, f_inner, h):
        xm, fm = x_inner, f_inner  # the one interior point (a column per interval)
        hermite = xm - 0.5 * (xk + xk1) - (h / 8.0) * (fk - fk1)
        simpson = xk1 - xk - (h / 6.0) * (fk + 4.0 * fm + fk1)
        return ca.vertcat(hermite, simpson)
