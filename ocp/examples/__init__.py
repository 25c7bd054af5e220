"""Worked examples that pose classic problems with the generic OCP machinery.

Each example builds an :class:`ocp.solver.problem.OptimalControlProblem` from plain CasADi
functions and solves it with :class:`ocp.solver.nlp.CollocationNLP`; none of them uses the
landing-specific layers (aircraft, aero database, scenario).

* :mod:`ocp.examples.abort_landing` -- the windshear abort-landing benchmark
  (Miele et al. 1987; Bulirsch, Montrone, Pesch 1991; Betts 2010), a maximin problem.
"""

from __future__ import annotations

from ocp.examples.abort_landing import (
    AbortLandingConstants,
    AbortLandingSolution,
    abort_landing_dynamics,
    abort_landing_problem,
    mesh_convergence,
    solve_abort_landing,
    wind_rates,
)

__all__ = [
    "AbortLandingConstants",
    "AbortLandingSolution",
    "abort_landing_dynamics",
    "abort_landing_problem",
    "mesh_convergence",
    "solve_abort_landing",
    "wind_rates",
]
