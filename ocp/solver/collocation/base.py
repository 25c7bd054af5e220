"""Shared machinery of the direct-collocation transcriptions.

A transcription turns the continuous problem on one mesh interval ``[t_k, t_k + h_k]``
into algebraic constraints.  It is a small immutable object holding only its
discretization data (number of intervals, mesh, interior point placement, collocation
and quadrature coefficients).  The physics never reaches it: the NLP builder evaluates
one per-point function (dynamics, path constraints and running cost together) once at
*every* point of the mesh — the nodes and the interior points — and hands the
transcription only the resulting state derivatives.  The defects are then linear
combinations of point values, which keeps the Hessian of the Lagrangian a sum of small
per-point blocks.

Every transcription declares:

* ``tau``: interior points as fractions of the interval, shape (n_interior,); their
  states are decision variables;
* ``quadrature``: weights of the running cost over (start node, interior points, end
  node), as fractions of the interval length;
* ``defects(xk, xk1, x_inner, fk, fk1, f_inner, h)``: the collocation conditions.

Path constraints hold at every point (nodes and interior points).  Controls are
continuous and piecewise linear between mesh nodes in all transcriptions (interior
controls interpolate), which makes the optimal controls flyable: no free midpoint controls
that can alternate between node and midpoint.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import casadi as ca
import numpy as np

__all__ = ["Transcription", "mesh_from_fractions"]


class Transcription(ABC):
    """A direct-collocation method with ``n_intervals`` mesh intervals.

    Parameters
    ----------
    n_intervals
        Number of mesh intervals N (>= 1).
    mesh
        Optional interval fractions, shape (N,), positive, summing to 1 (uniform mesh
        when ``None``).  Used by mesh refinement.
    """

    name: str = "base"
    tau: np.ndarray = np.zeros(0)
    quadrature: np.ndarray = np.array([0.5, 0.5])

    def __init__(self, n_intervals: int, mesh: np.ndarray | None = None) -> None:
        if int(n_intervals) != n_intervals or n_intervals < 1:
            raise ValueError(f"n_intervals = {n_intervals!r}; must be an integer >= 1")
        self.n_intervals = int(n_intervals)
        self.mesh = mesh_from_fractions(self.n_intervals, mesh)

    @property
    def n_interior_states(self) -> int:
        """Interior state columns per interval that are decision variables."""
        return int(np.size(self.tau))

    @abstractmethod
    def defects(self, xk, xk1, x_inner, fk, fk1, f_inner, h):
        """Collocation defects of one interval (a column; must vanish).

        Parameters
        ----------
        xk, xk1
            States at the start and end nodes, (n_x, 1).
        x_inner
            Interior states, (n_x, n_interior).
        fk, fk1, f_inner
            State derivatives at those points.
        h
            Interval length, s (may be symbolic for a free final time).
        """

    #: ``defects`` is written with element-wise operations only, so that one call on the
    #: columns of all intervals side by side (``h`` a matrix of interval lengths) gives
    #: every interval's defects at once (:meth:`all_defects`).
    elementwise_defects: bool = False

    def all_defects(self, X, XI, FN, FI, h_row, ends=None):
        """Defects of every interval, column k that of interval k, (rows of ``defects``, N).

        ``X``, ``FN``: node states and derivatives (n_x, N + 1); ``XI``, ``FI``: interior
        ones, interval-major (n_x, N * n_interior); ``h_row``: interval lengths (1, N), s;
        ``ends``: ``(XE, FE)``, the states and derivatives at the intervals' ends (n_x, N)
        when they are not the next nodes' (the stage layout's copies,
        ``ocp.solver.stage_layout``).  With ``elementwise_defects`` one vectorized call (a
        few large operations in an MX graph instead of a few small ones per interval: its
        constraint Jacobian has about N times fewer graph instructions); else one
        ``defects`` call per interval.  The values are the same either way.
        """
        N, ni = self.n_intervals, self.n_interior_states
        nx = X.shape[0]
        XE, FE = (X[:, 1:], FN[:, 1:]) if ends is None else ends
        if self.elementwise_defects:
            H = ca.repmat(h_row, nx, 1)
            return self.defects(X[:, :N], XE, XI, FN[:, :N], FE, FI, H)
        cols = [
            self.defects(
                X[:, k],
                XE[:, k],
                XI[:, k * ni : (k + 1) * ni],
                FN[:, k],
                FE[:, k],
                FI[:, k * ni : (k + 1) * ni],
                h_row[0, k],
            )
            for k in range(N)
        ]
        return ca.horzcat(*cols)

    def point_fractions(self) -> np.ndarray:
        """Start node and interior points as fractions of an interval, (1 + n_interior,)."""
        return np.concatenate([[0.0], np.asarray(self.tau, dtype=float)])

    def describe(self) -> str:
        """Short label such as ``hermite-simpson(N=50)``."""
        return f"{self.name}(N={self.n_intervals})"

    def with_mesh(self, n_intervals: int, mesh: np.ndarray | None) -> Transcription:
        """The same method on another mesh (used by mesh refinement)."""
        return type(self)(n_intervals, mesh)

    def __repr__(self) -> str:
        return self.describe()


def mesh_from_fractions(n: int, mesh: np.ndarray | None) -> np.ndarray:
    """Validate interval fractions (uniform when ``None``); shape (n,), summing to 1."""
    if mesh is None:
        return np.full(n, 1.0 / n)
    m = np.asarray(mesh, dtype=float).ravel()
    if m.size != n or np.any(m <= 0) or not np.isclose(m.sum(), 1.0, rtol=1e-10):
        raise ValueError(f"mesh fractions must be {n} positive numbers summing to 1")
    return m / m.sum()
