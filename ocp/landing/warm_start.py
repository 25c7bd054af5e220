"""The warm-start policy of the landing OCP's re-solves: try warm, else redo cold.

A solve started from a neighbour's result (the atlas's continuation along a line of
winds, the Pareto evaluations' nearest earlier design) is cheap when it works and
expensive when it loses its way.  The policy is declared here once: a warm start that
fails, or has not converged within :data:`WARM_MAX_ITER` IPOPT iterations, is abandoned
and the point is solved again from the default guess; the outcome says whether and why the
warm start was abandoned and what it cost.

The NMPC of the guided flights has another policy (real time: on a failed solve it keeps
flying the previous plan, ``ocp.guidance.nmpc``); the ruler's back-off rounds keep the
previous solve on a failure (``ocp.landing.ruler``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ocp.solver.nlp import NLPResult

__all__ = ["WARM_MAX_ITER", "WARM_WEIGHT_STEP", "WarmReport", "WarmSolve", "solve_warm_or_cold"]


class LandingSolver(Protocol):
    """What the policy asks of the OCP (:class:`ocp.landing.problem.LandingOCP`, which
    reads :data:`WARM_WEIGHT_STEP` from here)."""

    def solve(
        self, params: np.ndarray, warm: NLPResult | None = None, *, warm_max_iter: int | None = None
    ) -> NLPResult: ...


# IPOPT iterations after which a warm start is abandoned for a solve from the default
# guess (the atlas's continuation, the Pareto evaluations' neighbour starts): on the atlas
# grid the converged warm steps stayed below it, the ones that lost their way ran to
# IPOPT's limit, far beyond what a solve from the guess takes.
WARM_MAX_ITER = 200

#: The largest step of the weight ``w`` at which a warm start keeps the previous
#: multipliers (``ocp.landing.problem.LandingOCP.solve``; beyond it only the primal point,
#: with IPOPT's cold barrier).  On NSGA-II evaluations of the default scenario
#: warm-started from their nearest earlier design it needed fewer IPOPT iterations in all
#: than dropping the multipliers at any step of ``w`` or always keeping them (with which
#: some starts ran to the iteration limit).
WARM_WEIGHT_STEP = 0.02

# IPOPT's status of a solve stopped by its iteration limit.
_ITERATION_LIMIT = "Maximum_Iterations_Exceeded"


@dataclass(frozen=True)
class WarmReport:
    """How a solve asked to start warm went (``LandingSolution.warm``).

    Attributes
    ----------
    source
        Where the start came from: the run folder or file given, or ``"LandingSolution"``
        / ``"NLPResult"`` for an object in memory.
    abandoned
        ``None``: the warm solve was kept; else why it was abandoned for a solve from the
        default guess (``"iteration limit"``, ``"failed: <status>"``).
    iterations, solve_s
        IPOPT iterations and seconds of the warm solve (kept or abandoned).
    """

    source: str
    abandoned: str | None
    iterations: int
    solve_s: float

    def to_json(self) -> dict[str, object]:
        """``{"from", "abandoned", "iterations"}`` (the ``warm`` of ``solve --json``)."""
        return {"from": self.source, "abandoned": self.abandoned, "iterations": self.iterations}


@dataclass(frozen=True)
class WarmSolve:
    """The outcome of :func:`solve_warm_or_cold`.

    Attributes
    ----------
    result
        The kept solve: the warm one, or the one from the default guess that replaced it.
    warm
        ``result`` is the warm start's (``False``: no warm start given, or abandoned).
    abandoned
        Why the warm start was abandoned (``None``: it was kept or there was none):
        ``"iteration limit"`` (not converged within the limit) or ``"failed: <status>"``.
    lost_iterations, lost_s
        IPOPT iterations and seconds of the abandoned warm start (0 when none).
    """

    result: NLPResult
    warm: bool
    abandoned: str | None = None
    lost_iterations: int = 0
    lost_s: float = 0.0

    @property
    def retried(self) -> bool:
        """The warm start was abandoned and the point solved again from the guess."""
        return self.abandoned is not None

    def report(self, source: str) -> WarmReport:
        """The outcome of a warm start from ``source`` (when one was given)."""
        if self.abandoned is None:
            return WarmReport(source, None, int(self.result.iterations), float(self.result.solve_s))
        return WarmReport(source, self.abandoned, self.lost_iterations, self.lost_s)


def solve_warm_or_cold(
    ocp: LandingSolver,
    params: np.ndarray,
    warm: NLPResult | None,
    max_iter: int | None = WARM_MAX_ITER,
) -> WarmSolve:
    """Solve ``params`` warm from ``warm``; a warm start that fails or has not converged in
    ``max_iter`` IPOPT iterations (``None``: IPOPT's own limit) is abandoned and the point
    solved from the default guess.  Without ``warm``: the solve from the default guess.
    """
    if warm is None:
        return WarmSolve(ocp.solve(params), warm=False)
    res = ocp.solve(params, warm=warm, warm_max_iter=max_iter)
    if res.success:
        return WarmSolve(res, warm=True)
    why = "iteration limit" if res.status == _ITERATION_LIMIT else f"failed: {res.status}"
    return WarmSolve(ocp.solve(params), False, why, int(res.iterations), float(res.solve_s))
