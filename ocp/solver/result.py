"""What a collocation NLP takes as a start and gives back: the guess, the result with
its named arrays and violations, and the solver's own per-function timers.

:class:`~ocp.solver.nlp.CollocationNLP` builds these; they are plain data (picklable),
so results travel between processes and into run folders.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Guess", "NLPResult", "SolveProfile", "SolveTimes", "Violation"]


@dataclass(frozen=True)
class Guess:
    """An initial guess as time series, interpolated linearly onto the mesh.

    Attributes
    ----------
    t
        Times, s, shape (n,), increasing (``n = 1`` means constant).
    x
        States, shape (n, n_x).
    u
        Controls, shape (n, n_u).
    v
        Static variables, shape (n_v,).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    v: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """States (m, n_x) and controls (m, n_u) at times ``t`` (m,)."""
        t = np.asarray(t, dtype=float)
        tg = np.asarray(self.t, dtype=float).ravel()
        xg, ug = np.atleast_2d(self.x), np.atleast_2d(self.u)
        if tg.size == 1:
            return np.repeat(xg, t.size, axis=0), np.repeat(ug, t.size, axis=0)
        xi = np.column_stack([np.interp(t, tg, xg[:, j]) for j in range(xg.shape[1])])
        ui = np.column_stack([np.interp(t, tg, ug[:, j]) for j in range(ug.shape[1])])
        return xi, ui


@dataclass(frozen=True)
class Violation:
    """One constraint violation of a result (absolute, in problem units)."""

    name: str
    value: float
    t: float | None


#: CasADi's timer names of the NLP evaluations, by :class:`SolveTimes` field.
_EVALUATIONS = {
    "objective": "nlp_f",
    "constraints": "nlp_g",
    "gradient": "nlp_grad_f",
    "jacobian": "nlp_jac_g",
    "hessian": "nlp_hess_l",
}


@dataclass(frozen=True)
class SolveTimes:
    """Time of one solve spent in each NLP evaluation, s, and the solver's total, s.

    Attributes
    ----------
    objective, constraints
        Objective ``f`` and constraint ``g`` evaluations (every trial point).
    gradient, jacobian, hessian
        Objective gradient, constraint Jacobian and Lagrangian Hessian evaluations.
    total
        The whole solver call.
    """

    objective: float
    constraints: float
    gradient: float
    jacobian: float
    hessian: float
    total: float

    @property
    def evaluations(self) -> float:
        """Sum of the five NLP evaluations, s."""
        return self.objective + self.constraints + self.gradient + self.jacobian + self.hessian

    @property
    def rest(self) -> float:
        """``total`` minus the evaluations, s: the solver's own work (for IPOPT the
        factorizations and solves of its linear solver, the line search and the
        bookkeeping), never negative."""
        return max(self.total - self.evaluations, 0.0)

    def items(self) -> dict[str, float]:
        """Seconds by item: the five evaluations and ``rest`` (they add up to ``total``)."""
        out = {name: float(getattr(self, name)) for name in _EVALUATIONS}
        out["rest"] = self.rest
        return out


@dataclass(frozen=True)
class SolveProfile:
    """Where one solve's time went, from the NLP solver's own timers (``stats()``).

    Attributes
    ----------
    iterations
        Solver iterations of the solve.
    wall, proc
        Wall-clock and process (CPU, all threads) seconds by item (:class:`SolveTimes`).
    calls
        Number of calls of each evaluation, by the :class:`SolveTimes` field name.
    """

    iterations: int
    wall: SolveTimes
    proc: SolveTimes
    calls: dict[str, int]

    @classmethod
    def from_stats(cls, stats: dict[str, Any]) -> SolveProfile | None:
        """The profile in a CasADi ``nlpsol`` ``stats()`` dict; ``None`` without the
        solver's total timer (a solver built without ``record_time``)."""
        if "t_wall_total" not in stats:
            return None

        def times(kind: str) -> SolveTimes:
            ev = {k: float(stats.get(f"t_{kind}_{v}", 0.0)) for k, v in _EVALUATIONS.items()}
            return SolveTimes(**ev, total=float(stats.get(f"t_{kind}_total", 0.0)))

        return cls(
            iterations=int(stats.get("iter_count", 0)),
            wall=times("wall"),
            proc=times("proc"),
            calls={k: int(stats.get(f"n_call_{v}", 0)) for k, v in _EVALUATIONS.items()},
        )

    def per_iteration(self, wall: bool = True) -> dict[str, float]:
        """Seconds per iteration by item (:meth:`SolveTimes.items`), wall or process
        time; per solve when there was no iteration."""
        t = self.wall if wall else self.proc
        n = max(self.iterations, 1)
        return {k: v / n for k, v in t.items().items()}


@dataclass(frozen=True)
class NLPResult:
    """The NLP solver's answer, unpacked into named arrays (problem units, not scaled).

    Attributes
    ----------
    status
        IPOPT return status (e.g. ``"Solve_Succeeded"``, ``"Infeasible_Problem_Detected"``;
        FATROP's return flag as the IPOPT status of the same meaning,
        ``ocp.solver.stage_nlp.FATROP_STATUS``).
    success
        Whether the solver reports success (including ``Solved_To_Acceptable_Level``).
    iterations
        Solver iterations.
    solve_s
        Wall time of the solver call, s.
    objective
        Objective value (unscaled).
    t_nodes
        Mesh node times, s, (N+1,).
    x_nodes, u_nodes
        States (N+1, n_x) and controls (N+1, n_u) at the nodes.
    v
        Static variables (n_v,).
    t_points, x_points, u_points
        Times, states and controls at all constraint points (nodes and interior points).
    max_violation
        Largest absolute constraint violation (problem units; defects scaled).
    violations
        The largest violations, named, largest first (at most 10).
    z, lam_x, lam_g
        Scaled primal solution (the NLP decision vector z) and multipliers, for warm starts.
    params
        The parameter vector of the solve.
    integrals
        The reported integrals (``CollocationNLP(integrals=...)``), by name.
    profile
        Where the solve's time went (:class:`SolveProfile`, the solver's own timers);
        ``None`` for a result that was not solved (:meth:`CollocationNLP.result_of`, an
        evaluation error).
    """

    status: str
    success: bool
    iterations: int
    solve_s: float
    objective: float
    t_nodes: np.ndarray
    x_nodes: np.ndarray
    u_nodes: np.ndarray
    v: np.ndarray
    t_points: np.ndarray
    x_points: np.ndarray
    u_points: np.ndarray
    max_violation: float
    violations: tuple[Violation, ...]
    z: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    params: np.ndarray
    integrals: dict[str, float] = field(default_factory=dict)
    profile: SolveProfile | None = None
