"""How a scenario becomes a landing OCP: the one recipe every caller uses.

::

    scenario --flight_setup--> FlightSetup (aircraft with its aero model, wind, dynamics, trim)
             --build_landing_ocp--> LandingSetup (+ [ocp]/[solver] config, built LandingOCP)
             --.params(...)--> NLP parameter vector --LandingOCP.solve--> NLPResult

The solve study, the robustness benchmark, the multiobjective evaluators and the
benchmarks all build their OCP here, so "which aircraft, which wind, which trim, which
bounds" is answered in one place.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ocp.landing.config import OCPConfig, ocp_config, with_aero_box
from ocp.landing.objective import Objective
from ocp.landing.problem import LandingOCP
from ocp.landing.saved import WarmSource, warm_result
from ocp.landing.solution import LandingSolution, make_solution
from ocp.landing.warm_start import WARM_MAX_ITER, solve_warm_or_cold
from ocp.model import atmosphere
from ocp.model.aircraft import Aircraft
from ocp.model.dynamics import LongitudinalDynamics, state_from_paper_variables
from ocp.model.trim import TrimResult, approach_trim
from ocp.model.wind import WindField
from ocp.scenario import Scenario
from ocp.solver.collocation import Transcription, make_transcription

__all__ = ["FlightSetup", "LandingSetup", "flight_setup", "build_landing_ocp", "trim_scenario"]


def trim_scenario(scenario: Scenario, dyn: LongitudinalDynamics) -> TrimResult:
    """Trim the scenario's approach (still air, glide slope descending):
    :func:`ocp.model.trim.approach_trim` of ``scenario.approach``.

    An airspeed inside its key's range can still be one at which the aircraft has no
    steady approach (too slow for its lift or its elevator); that is a scenario error,
    reported as a :class:`ConfigError` naming ``approach.airspeed`` and its value in kt.
    """
    return approach_trim(scenario.approach, dyn)


@dataclass(frozen=True)
class FlightSetup:
    """The scenario's flight model: aircraft (with its aerodynamic model), wind, equations
    of motion and the trim of its approach (still air).

    Attributes
    ----------
    scenario
        The scenario it was built from.
    aircraft
        The aircraft flying it (Kriging database aerodynamics unless ``[aero] model =
        "analytic"``).
    wind
        The scenario's wind field.
    dyn
        Equations of motion of ``aircraft`` in ``wind``.
    trim
        Trimmed glide of the approach (airspeed, glide slope, ``h0``), still air.
    """

    scenario: Scenario
    aircraft: Aircraft
    wind: WindField
    dyn: LongitudinalDynamics
    trim: TrimResult

    def initial_state(
        self, alpha0: float, mach0: float, theta0: float, wind_scale: float = 1.0
    ) -> np.ndarray:
        """Flight state (7,) from the paper's design variables at the approach's ``h0`` and
        ``x0``, engine at the trim throttle, through the scenario's wind (scaled)."""
        ap = self.scenario.approach
        return state_from_paper_variables(
            alpha0,
            mach0,
            theta0,
            ap.h0,
            x0=ap.x0,
            power0=self.trim.throttle,
            wind=self.wind,
            wind_scale=wind_scale,
        )

    def entry_state(
        self, design: tuple[float, float, float, float], wind_scale: float = 1.0
    ) -> np.ndarray:
        """State (7,) of the still-air trim at the design's entry flight condition (Mach
        ``mach0`` on the approach's glide slope at ``h0``, ``x0``): the initial guess of a
        trimmed entry.  Where no trim exists, the paper's initial state."""
        alpha0, mach0, theta0, _ = design
        ap = self.scenario.approach
        V = mach0 * float(atmosphere.speed_of_sound(ap.h0))
        try:
            return approach_trim(ap, self.dyn, airspeed=V).state
        except ValueError:
            return self.initial_state(alpha0, mach0, theta0, wind_scale)


def flight_setup(scenario: Scenario, progress: Any = None) -> FlightSetup:
    """Build the scenario's aircraft, wind, dynamics and trim (the database from the cache,
    or built once with ``progress`` as its progress callback)."""
    aircraft = scenario.aircraft(progress=progress)
    wind = scenario.wind()
    dyn = LongitudinalDynamics(aircraft, wind=wind)
    return FlightSetup(scenario, aircraft, wind, dyn, trim_scenario(scenario, dyn))


@dataclass(frozen=True)
class LandingSetup:
    """A built landing OCP with everything it was built from.

    Attributes
    ----------
    flight
        Aircraft, wind, dynamics, trim.
    config
        The parsed ``[ocp]`` and ``[solver]`` tables.
    ocp
        The landing OCP, built once, re-solved for many parameters.
    """

    flight: FlightSetup
    config: OCPConfig
    ocp: LandingOCP

    def params(
        self,
        design: tuple[float, float, float, float] | None = None,
        *,
        objective: Objective | None = None,
        wind_scale: float = 1.0,
        acc_scale: float = 1.0,
        J_ref: float | None = None,
        acc_ref: float | None = None,
        wind_values: Mapping[str, float] | None = None,
    ) -> np.ndarray:
        """NLP parameters for one solve.

        Parameters
        ----------
        design
            ``(alpha0 rad, mach0 -, theta0 rad, delta_e0 rad)``; ``None``: the trimmed
            approach itself (state and elevator of the trim).  With the ``"paper"`` entry
            it is the initial state; with ``"trimmed"`` (default) the entry flight
            condition and the gate (:mod:`ocp.landing.problem`).
        objective
            What to minimize (weight of J against acc_max, acceleration bound); ``None``:
            the configured objective (``[ocp] mode``).
        wind_scale
            Wind multiplier (0 = still air).
        acc_scale
            Back-off of the acceleration bounds, in (0, 1] (1 = none).
        J_ref, acc_ref
            Normalizations of J (-) and acc_max (m/s^2) in the weighted objective;
            ``None``: the scenario's ``[ocp]`` values.
        wind_values
            Values of the OCP's wind parameters (``build_landing_ocp(wind_params=...)``;
            default the scenario's).
        """
        trim = self.flight.trim
        objective = self.config.objective if objective is None else objective
        opts = self.ocp.options
        if design is None:
            x0, de0 = trim.state, trim.delta_e
            design = (trim.alpha, trim.mach, trim.theta, trim.delta_e)
        elif opts.entry == "paper":
            alpha0, mach0, theta0, de0 = design
            x0 = self.flight.initial_state(alpha0, mach0, theta0, wind_scale=wind_scale)
        else:
            # Trimmed entry: the guess starts from the still-air trim of the entry flight
            # condition; J's elevator reference is the trimmed approach's elevator.
            x0, de0 = self.flight.entry_state(design, wind_scale), trim.delta_e
        return self.ocp.params(
            x0,
            float(de0),
            trim.throttle,
            wind_scale=wind_scale,
            objective=objective,
            J_ref=opts.J_ref if J_ref is None else J_ref,
            acc_ref=opts.acc_ref if acc_ref is None else acc_ref,
            design=tuple(float(d) for d in design),  # type: ignore[arg-type]
            acc_scale=acc_scale,
            entry_gamma=-self.flight.scenario.approach.glide_slope,
            wind_values=wind_values,
        )

    def solve(
        self,
        params: np.ndarray | None = None,
        *,
        warm: WarmSource | None = None,
        warm_max_iter: int | None = WARM_MAX_ITER,
    ) -> LandingSolution:
        """Solve for ``params`` (default: :meth:`params` ``()``, the trimmed approach in the
        configured objective mode) and name the result.  A solver failure is a solution
        with its status and violations, not an exception.

        Parameters
        ----------
        params
            The NLP parameter vector (:meth:`params`).
        warm
            Start from a previous solve of the same NLP instead of the default guess: a
            :class:`~ocp.landing.solution.LandingSolution`, an
            :class:`~ocp.solver.nlp.NLPResult`, or a ``landing-opt solve`` run folder or
            its ``solution.npz`` (:mod:`ocp.landing.saved`; another mesh, transcription
            or problem size is a :class:`~ocp.landing.saved.WarmStartError`).  The start
            follows the one warm policy (:func:`ocp.landing.warm_start.solve_warm_or_cold`):
            not converged within ``warm_max_iter`` IPOPT iterations, or failed, it is
            abandoned for a solve from the default guess; ``solution.warm`` says which.
        warm_max_iter
            IPOPT iterations after which a warm start is abandoned (``None``: IPOPT's
            own limit).
        """
        p = self.params() if params is None else params
        if warm is None:
            solution = make_solution(self.ocp, self.ocp.solve(p))
        else:
            start = warm_result(self.ocp, warm)
            outcome = solve_warm_or_cold(self.ocp, p, start, warm_max_iter)
            source = str(warm) if isinstance(warm, str | Path) else type(warm).__name__
            solution = make_solution(self.ocp, outcome.result, outcome.report(source))
        object.__setattr__(solution, "_setup", self)  # for solution.resimulate() and .plot()
        return solution


def build_landing_ocp(
    scenario: Scenario,
    *,
    flight: FlightSetup | None = None,
    config: OCPConfig | None = None,
    transcription: Transcription | None = None,
    wind_params: tuple[str, ...] = (),
) -> LandingSetup:
    """The scenario's landing OCP, built once.

    Parameters
    ----------
    scenario
        The scenario (aircraft, aero, wind, objective, ``[ocp]``, ``[solver]``).
    flight
        A flight setup already built from ``scenario`` (built here when ``None``).
    config
        Overrides the scenario's ``[ocp]``/``[solver]`` tables.
    transcription
        Overrides the configured transcription and mesh.
    wind_params
        Parameters of the scenario's wind model that become NLP parameters (one NLP for
        the family of winds, e.g. ``("KW", "X1", "XL")``; values per solve through
        :meth:`LandingSetup.params` ``wind_values``).  The trim stays the scenario's.
    """
    flight = flight_setup(scenario) if flight is None else flight
    cfg = ocp_config(scenario) if config is None else config
    tr = transcription or make_transcription(cfg.transcription, cfg.intervals, cfg.degree)
    options = with_aero_box(cfg.options, flight.aircraft)
    dyn = flight.dyn
    if wind_params:
        dyn = LongitudinalDynamics(flight.aircraft, flight.wind, wind_params=tuple(wind_params))
    ocp = LandingOCP(dyn, scenario.objective, options, tr, cfg.solver)
    return LandingSetup(flight, cfg, ocp)
