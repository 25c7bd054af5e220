"""Legendre-Gauss-Radau (Radau IIA) orthogonal collocation of selectable degree.

On each interval the state is the Lagrange polynomial through the start node
``tau_0 = 0`` and the ``d`` Radau points ``0 < tau_1 < ... < tau_d = 1`` (the interval
end is a point and the next node).  Collocation conditions at the ``d`` points::

    sum_j D[i, j] x_j = h f(x_i, u_i)        i = 1..d

with ``D`` the differentiation matrix of the Lagrange basis.  Order ``2d - 1``; degree 3
is fifth order.  Controls are linear in time across each interval (values at the nodes),
the running cost uses the Radau quadrature weights, and path constraints hold at the
nodes and the interior points.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ocp.solver.collocation.base import Transcription

__all__ = ["Radau", "radau_points"]


def radau_points(degree: int) -> np.ndarray:
    """Radau IIA points on (0, 1], shape (degree,), last equals 1."""
    return np.array(ca.collocation_points(degree, "radau"), dtype=float)


class Radau(Transcription):
    """LGR collocation with ``degree`` points per interval (default 3).

    Parameters
    ----------
    n_intervals
        Number of mesh intervals.
    mesh
        Optional interval fractions.
    degree
        Collocation points per interval, 1..9 (degree 1 is implicit Euler).
    """

    name = "radau"

    def __init__(self, n_intervals: int, mesh: np.ndarray | None = None, degree: int = 3):
        super().__init__(n_intervals, mesh)
        if int(degree) != degree or not 1 <= degree <= 9:
            raise ValueError(f"Radau degree = {degree!r}; allowed integers 1..9")
        self.degree = int(degree)
        nodes = np.concatenate([[0.0], radau_points(self.degree)])
        n = nodes.size
        D = np.zeros((n, n))
        w = np.zeros(n)
        for j in range(n):
            others = np.delete(nodes, j)
            coeffs = np.poly(others) / np.prod(nodes[j] - others)
            D[:, j] = np.polyval(np.polyder(coeffs), nodes)
            icoeffs = np.polyint(coeffs)
            w[j] = np.polyval(icoeffs, 1.0) - np.polyval(icoeffs, 0.0)
        w[0] = 0.0  # exactly zero for Radau IIA; removes roundoff
        self.D = D
        self.tau = nodes[1:-1]
        self.quadrature = w

    def describe(self) -> str:
        return f"radau{self.degree}(N={self.n_intervals})"

    def with_mesh(self, n_intervals: int, mesh: np.ndarray | None) -> Radau:
        return Radau(n_intervals, mesh, self.degree)

    def defects(self, xk, xk1, x_inner, fk, fk1, f_inner, h):
        X = ca.horzcat(xk, x_inner, xk1)
        F = ca.horzcat(f_inner, fk1)  # f at tau_1..tau_d
        return ca.vec(ca.mtimes(X, ca.DM(self.D[1:, :].T)) - h * F)
