"""Robustness of the landing OCP from its own default guess.

Draws random initial conditions ``(alpha(0), Ma(0), theta(0), delta_e(0))`` uniformly in
the design box (seeded), solves the prebuilt OCP for each from the default straight-line
guess (cold, no warm start, no user help) and counts the solves, reporting every failure
with its IPOPT status.  What ``landing-opt benchmark robustness`` runs.
"""

from __future__ import annotations

import statistics
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ocp.landing.design import DEFAULT_DESIGN_BOX, DesignBox
from ocp.landing.recipe import build_landing_ocp, flight_setup
from ocp.scenario import Scenario

__all__ = ["RobustnessReport", "run_robustness"]


@dataclass(frozen=True)
class RobustnessReport:
    """Outcome of :func:`run_robustness`.

    Attributes
    ----------
    attempted, solved
        Number of initial conditions drawn and solved (IPOPT success).
    median_iterations, median_solve_s
        Over the solved cases (IPOPT iterations, solver wall time in s).
    failures
        IPOPT status -> count, for the cases that did not solve.
    designs
        The drawn designs, shape (attempted, 4), rad / - / rad / rad.
    statuses
        Status of each case, in draw order.
    build_s
        Time to build the OCP once, s.
    """

    attempted: int
    solved: int
    median_iterations: float
    median_solve_s: float
    failures: dict[str, int]
    designs: np.ndarray = field(repr=False)
    statuses: tuple[str, ...] = field(repr=False)
    build_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` object of ``landing-opt benchmark robustness``."""
        return {
            "attempted": self.attempted,
            "solved": self.solved,
            "median_iterations": self.median_iterations,
            "median_solve_s": self.median_solve_s,
            "failures": dict(self.failures),
        }


def run_robustness(
    scenario: Scenario,
    n: int = 100,
    seed: int = 0,
    box: DesignBox = DEFAULT_DESIGN_BOX,
    progress: Callable[[int, str], None] | None = None,
) -> RobustnessReport:
    """Solve the scenario's OCP from ``n`` random initial conditions in ``box``.

    The initial throttle is the trim throttle of the scenario's approach, the initial
    state follows from the design variables (``state_from_paper_variables``) at the
    approach's ``h0`` and ``x0``, through the scenario's wind.
    """
    if n < 1:
        raise ValueError(f"n = {n!r}: need at least one initial condition")
    flight = flight_setup(scenario)
    t0 = time.perf_counter()
    setup = build_landing_ocp(scenario, flight=flight)
    build_s = time.perf_counter() - t0
    designs = box.sample(n, seed)
    statuses, iters, times = [], [], []
    for i, design in enumerate(designs):
        res = setup.ocp.solve(setup.params(tuple(design)))
        statuses.append(res.status)
        if res.success:
            iters.append(res.iterations)
            times.append(res.solve_s)
        if progress is not None:
            progress(i + 1, res.status)
    failures = Counter(
        s for s in statuses if s not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    )
    return RobustnessReport(
        attempted=n,
        solved=len(iters),
        median_iterations=float(statistics.median(iters)) if iters else float("nan"),
        median_solve_s=float(statistics.median(times)) if times else float("nan"),
        failures=dict(failures),
        designs=designs,
        statuses=tuple(statuses),
        build_s=build_s,
    )
