"""The survivability boundary as an NLP: the strongest wind for which a feasible landing
approach exists, with the wind parameter a decision variable.

For a landing OCP whose wind parameters are NLP parameters
(:func:`ocp.landing.recipe.build_landing_ocp` ``wind_params``), the parameter ``name``
(e.g. ``KW``) becomes a constant augmented state ``k`` (``dk/dt = 0``, its value free
within ``bounds``), substituted for the parameter in every function of the problem
(dynamics, path, boundary, gate), and the objective is::

    maximize  k / k_scale  -  1e-3 * (the landing OCP's objective with w = 0)

subject to all the landing OCP's constraints (alpha, airspeed and Mach bounds,
altitude floor, rate limits, the trimmed entry and its gate).  The small second term
(the acceleration epigraph and the rate regularization) keeps the controls determined
where the maximum is flat.  Solved by IPOPT from a feasible grid solution (its states,
controls and static variables, with ``k`` at its grid value), so the answer is a local
maximum near the grid's boundary: ``tests/moo/studies/test_atlas.py`` checks it lies between the
largest feasible and the smallest infeasible grid value.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ocp.landing.problem import LandingOCP, LandingParams
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult
from ocp.solver.problem import Bounds, OptimalControlProblem

__all__ = ["BoundaryNLP", "BoundaryResult"]


@dataclass(frozen=True)
class BoundaryResult:
    """The largest feasible ``value`` of the parameter (``success`` False: the solver's
    ``status`` and ``max_violation`` say why; ``value`` is then NaN)."""

    name: str
    value: float
    success: bool
    status: str
    iterations: int
    solve_s: float
    max_violation: float
    result: NLPResult


class BoundaryNLP:
    """Maximize wind parameter ``name`` of ``ocp`` subject to its constraints."""

    def __init__(self, ocp: LandingOCP, name: str, bounds: tuple[float, float], scale: float):
        if name not in ocp.dyn.wind_params:
            raise ValueError(f"{name!r} is not a wind parameter of this OCP {ocp.dyn.wind_params}")
        lo, hi = bounds
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi and scale > 0):
            raise ValueError(f"bounds {bounds!r} / scale {scale!r}: need lo < hi, scale > 0")
        self.bounds = (float(lo), float(hi))
        self.ocp, self.name = ocp, name
        self.nlp = CollocationNLP(
            self._problem(ocp.problem, bounds, scale), ocp.transcription, ocp.solver
        )

    def _problem(
        self, pr: OptimalControlProblem, bounds: tuple[float, float], scale: float
    ) -> OptimalControlProblem:
        n_x, name, wind = pr.n_x, self.name, self.ocp.dyn.wind_params
        xb, r = ca.SX.sym("xb", n_x + 1), ca.SX.sym("r", pr.n_u)
        v, p = ca.SX.sym("v", pr.n_v), ca.SX.sym("p", pr.n_p)
        x0b, xfb = ca.SX.sym("x0b", n_x + 1), ca.SX.sym("xfb", n_x + 1)
        u0, uf = ca.SX.sym("u0", pr.n_u), ca.SX.sym("uf", pr.n_u)

        def with_k(k: ca.SX) -> ca.SX:  # p with the parameter replaced by the state
            return LandingParams.replace_symbol(p, name, k, wind)

        xa, ps = xb[:n_x], with_k(xb[n_x])
        dyn = ca.Function("f_b", [xb, r, p], [ca.vertcat(pr.dynamics(xa, r, ps), 0)])
        path = ca.Function("path_b", [xb, r, v, p], [pr.path(xa, r, v, ps)])
        lagrange = ca.Function("L_b", [xb, r, v, p], [1e-3 * pr.lagrange(xa, r, v, ps)])
        p0 = with_k(x0b[n_x])
        phi = pr.mayer(x0b[:n_x], xfb[:n_x], v, p0) if pr.mayer is not None else 0.0
        mayer = ca.Function("phi_b", [x0b, xfb, v, p], [-x0b[n_x] / scale + 1e-3 * phi])
        boundary = ca.Function(
            "b_b",
            [x0b, xfb, u0, uf, v, p],
            [pr.boundary(x0b[:n_x], xfb[:n_x], u0, uf, v, p0)],
        )
        interior = None
        if pr.interior is not None:
            interior = ca.Function("g_b", [xb, v, p], [pr.interior(xa, v, ps)])
        xl, xu = pr.x_bounds.lower, pr.x_bounds.upper
        return replace(
            pr,
            dynamics=dyn,
            x_bounds=Bounds(np.append(xl, bounds[0]), np.append(xu, bounds[1])),
            x_scale=np.append(pr.x_scale, scale),
            path=path,
            lagrange=lagrange,
            mayer=mayer,
            boundary=boundary,
            interior=interior,
            state_names=(*pr.state_names, self.name),
        )

    def params(self, landing_params: np.ndarray) -> np.ndarray:
        """The boundary NLP's parameters from a landing solve's (weight w set to 0, so
        that only the acceleration epigraph and the rate regularization remain of the
        landing objective)."""
        lp = self.ocp.unpack(landing_params)
        return self.ocp.pack(replace(lp, objective=replace(lp.objective, w=0.0)))

    def solve(self, start: NLPResult) -> BoundaryResult:
        """Maximize from a feasible landing solution ``start`` of the same OCP."""
        start = self.ocp.epigraph_start(start, self.params(start.params))
        k0 = self.ocp.unpack(start.params).wind[self.name]
        n = start.x_points.shape[0]
        guess = Guess(
            start.t_points,
            np.column_stack([start.x_points, np.full(n, k0)]),
            start.u_points,
            start.v,
        )
        res = self.nlp.solve(self.params(start.params), guess)
        value = float(res.x_nodes[0, -1]) if res.success else float("nan")
        return BoundaryResult(
            self.name,
            value,
            res.success,
            res.status,
            res.iterations,
            res.solve_s,
            res.max_violation,
            res,
        )
