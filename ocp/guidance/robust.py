"""``robust-plan``: the multi-scenario plan for K microbursts of the Monte Carlo's prior.

:func:`robust_plan_for_draws` draws ``settings.scenarios`` microbursts with
``draw_microbursts(K, settings.seed, x0, x_threshold)`` (the prior of the Monte Carlo,
another seed: see :class:`~ocp.guidance.robust_plan.RobustPlanSettings`), takes the
start of every guided flight (the first row of :func:`~ocp.guidance.flight.approach_start`'s
plan: state and trim controls) and solves
:func:`~ocp.guidance.robust_plan.robust_plan`.  Fly the result with
``fly_plan(plan.trajectory, start, wind)``: the tracking loop holds the scenarios' mean
path, its feed-forward is the robust control history.
"""

from __future__ import annotations

import numpy as np

from ocp.guidance.draws import MicroburstDraw, draw_microbursts
from ocp.guidance.flight import ApproachStart, approach_start
from ocp.guidance.outcome import threshold_x_m
from ocp.guidance.robust_plan import RobustPlan, RobustPlanSettings, robust_plan
from ocp.model.aircraft import Aircraft
from ocp.model.dynamics import LongitudinalDynamics
from ocp.scenario import Scenario

__all__ = ["plan_draws", "robust_plan_for_draws", "start_state"]


def start_state(start: ApproachStart) -> np.ndarray:
    """The guided flights' start as ``[7 states, delta_e rad, throttle]`` (9,): the first
    row of ``start.plan`` (state and trim controls)."""
    p = start.plan
    return np.concatenate([np.asarray(p.states[0], float), np.asarray(p.controls[0], float)])


def plan_draws(scenario: Scenario, settings: RobustPlanSettings) -> list[MicroburstDraw]:
    """The K microbursts the plan is made for (the Monte Carlo's prior, the settings'
    seed), over the scenario's approach from ``x0`` to the threshold."""
    ap = scenario.approach
    x_thr = threshold_x_m(ap.x0, ap.h0, ap.glide_slope)
    return draw_microbursts(settings.scenarios, settings.seed, ap.x0, x_thr)


def robust_plan_for_draws(
    scenario: Scenario,
    settings: RobustPlanSettings | None = None,
    start: ApproachStart | None = None,
    aircraft: Aircraft | None = None,
) -> RobustPlan:
    """The robust plan for ``settings.scenarios`` drawn microbursts.

    Parameters
    ----------
    scenario
        The scenario (aircraft, approach, objective, ``[ocp]``, ``[solver]``).
    settings
        K, seed, mesh, horizon, iteration limit.
    start
        The guided flights' start; default ``approach_start(scenario.approach,
        LongitudinalDynamics(aircraft))``.  The plan starts at its first row, where
        ``fly_plan`` starts JSBSim.
    aircraft
        The scenario's aircraft, if already built.
    """
    settings = settings or RobustPlanSettings()
    aircraft = scenario.aircraft() if aircraft is None else aircraft
    if start is None:
        start = approach_start(scenario.approach, LongitudinalDynamics(aircraft))
    winds = [d.wind() for d in plan_draws(scenario, settings)]
    return robust_plan(scenario, winds, settings, start_state(start), aircraft=aircraft)
