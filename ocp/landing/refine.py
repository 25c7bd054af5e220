"""Verification by re-simulation, and mesh refinement where the local error is largest.

The optimal control history is re-simulated with CVODES (``ocp.landing.solution.resimulate``)
and compared with the collocated trajectory.  When the altitude or airspeed deviation
exceeds its tolerance, each mesh interval's *local* error is estimated by integrating
that interval alone from its collocated start node under the optimal controls and
comparing with its end node; the intervals with the largest local errors are split in two
and the problem is rebuilt on the new mesh and re-solved from the previous solution,
up to ``max_rounds`` times.  When a round did not reduce the altitude error (a finer mesh
can move the optimum, e.g. a throttle switch), the next round refines every interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ocp.landing.problem import LandingOCP
from ocp.landing.solution import (
    LandingSolution,
    Resimulation,
    control_history,
    make_solution,
    resimulate,
)
from ocp.landing.warm_start import WARM_MAX_ITER, WarmSolve, solve_warm_or_cold
from ocp.model.simulate import Simulator
from ocp.solver.nlp import Guess, NLPResult

__all__ = [
    "RefinementRound",
    "RefinedSolution",
    "local_errors",
    "replace_transcription",
    "solve_with_refinement",
]


@dataclass(frozen=True)
class RefinementRound:
    """One solve of the refinement loop."""

    n_intervals: int
    status: str
    iterations: int
    solve_s: float
    max_dh_m: float
    max_dV_mps: float


@dataclass(frozen=True)
class RefinedSolution:
    """The final solution, its OCP (on the final mesh) and the history of the loop;
    ``resimulation``: the final solution's re-simulation (the loop's last check, for a
    caller that reports it); ``warm``: the outcome of the first round's warm start, when
    one was given."""

    solution: LandingSolution
    ocp: LandingOCP
    rounds: tuple[RefinementRound, ...]
    converged: bool
    resimulation: Resimulation
    warm: WarmSolve | None = None


def local_errors(ocp: LandingOCP, sol: LandingSolution, sim: Simulator) -> np.ndarray:
    """Per-interval one-step error: max(|dh| / 1 m, |dV| / 0.1 m/s) at the interval end."""
    res = sol.result
    ws = ocp.unpack(res.params).wind_scale
    hist = control_history(res)
    t, X = res.t_nodes, res.x_nodes
    err = np.zeros(t.size - 1)
    for k in range(t.size - 1):
        # Sub-steps at the history's knots inside the interval, as the full replay does.
        knots = hist.t[(hist.t > t[k]) & (hist.t < t[k + 1])]
        grid = np.concatenate([[t[k]], knots, [t[k + 1]]])
        x = X[k, :7].copy()
        for a, b in zip(grid[:-1], grid[1:], strict=True):
            x = sim.step(x, hist(a), hist(b), b - a, ws)
        xe = X[k + 1, :7]
        V_sim = np.hypot(x[2], x[3])
        V_col = np.hypot(xe[2], xe[3])
        err[k] = max(abs(x[1] - xe[1]) / 1.0, abs(V_sim - V_col) / 0.1)
    return err


def solve_with_refinement(
    ocp: LandingOCP,
    params: np.ndarray,
    tol_h_m: float = 0.5,
    tol_V_mps: float = 0.05,
    max_rounds: int = 3,
    split_fraction: float = 0.25,
    warm: NLPResult | None = None,
) -> RefinedSolution:
    """Solve, verify by re-simulation, and refine the mesh until within tolerance.

    Parameters
    ----------
    ocp
        The landing OCP on its initial mesh.
    params
        NLP parameters (``ocp.params(...)``).
    tol_h_m, tol_V_mps
        Tolerances on the re-simulated altitude (m) and airspeed (m/s) deviations.
    max_rounds
        Largest number of refinements (rebuilds).
    split_fraction
        Fraction of intervals (those with the largest local errors) split per round.
    warm
        A start of the first round from a previous solve of ``ocp``'s NLP, through the
        one warm policy (:func:`ocp.landing.warm_start.solve_warm_or_cold`); the later
        rounds start from the previous round's solution on their finer mesh.
    """
    if not 0 < split_fraction <= 1:
        raise ValueError(f"split_fraction = {split_fraction!r} outside (0, 1]")
    sim = Simulator(ocp.dyn)
    rounds: list[RefinementRound] = []
    first = None if warm is None else solve_warm_or_cold(ocp, params, warm, WARM_MAX_ITER)
    sol = make_solution(ocp, ocp.solve(params) if first is None else first.result)
    for r in range(max_rounds + 1):
        rs = resimulate(ocp, sol, sim)
        tr = ocp.transcription
        rounds.append(
            RefinementRound(
                tr.n_intervals, sol.status, sol.iterations, sol.solve_s, rs.max_dh_m, rs.max_dV_mps
            )
        )
        ok = rs.max_dh_m <= tol_h_m and rs.max_dV_mps <= tol_V_mps
        if ok or not sol.success or r == max_rounds:
            return RefinedSolution(sol, ocp, tuple(rounds), ok and sol.success, rs, first)
        err = local_errors(ocp, sol, sim)
        worse = len(rounds) > 1 and rs.max_dh_m >= rounds[-2].max_dh_m
        if worse:
            # Local refinement moved the optimum without helping: refine everywhere.
            split = set(range(err.size))
        else:
            n_split = max(1, int(np.ceil(split_fraction * err.size)))
            big = np.nonzero(err > 0.2 * err.max())[0].tolist()
            split = set(np.argsort(-err)[:n_split].tolist()) | set(big)
        mesh = []
        for k, m in enumerate(tr.mesh):
            mesh.extend([m / 2, m / 2] if k in split else [m])
        new_tr = tr.with_mesh(len(mesh), np.asarray(mesh))
        prev = sol.result
        ocp = replace_transcription(ocp, new_tr)
        guess = Guess(t=prev.t_points, x=prev.x_points, u=_rates_at(prev), v=prev.v)
        sol = make_solution(ocp, ocp.nlp.solve(params, guess))
    raise AssertionError("unreachable")  # pragma: no cover


def _rates_at(res) -> np.ndarray:
    """Control rates interpolated at the result's points (for the next mesh's guess)."""
    return np.column_stack(
        [np.interp(res.t_points, res.t_nodes, res.u_nodes[:, j]) for j in range(2)]
    )


def replace_transcription(ocp: LandingOCP, transcription) -> LandingOCP:
    """The same landing problem on another mesh (rebuilds the NLP)."""
    return LandingOCP(ocp.dyn, ocp.objective, ocp.options, transcription, ocp.solver)
