"""Trapezoidal collocation: second order, states and controls at the mesh nodes only.

Defect on ``[t_k, t_k + h]``: ``x_{k+1} - x_k - h/2 (f_k + f_{k+1}) = 0``; running cost by the
trapezoid rule; path constraints at the nodes.
"""

from __future__ import annotations

import numpy as np

from ocp.solver.collocation.base import Transcription

__all__ = ["Trapezoidal"]


class Trapezoidal(Transcription):
    """Trapezoidal (Crank-Nicolson) collocation on ``n_intervals`` intervals."""

    name = "trapezoidal"
    tau = np.zeros(0)
    quadrature = np.array([0.5, 0.5])
    elementwise_defects = True

    def defects(self, xk, xk1, x_inner, fk, fk1, f_inner, h):
        return xk1 - xk - 0.5 * h * (fk + fk1)
