"""The units of work of a multiobjective run: what a worker needs to build an evaluator
(:class:`ProblemSpec`), one evaluation to run (:class:`EvalTask`) and its result
(:class:`EvalResult`), and how a failure becomes an infeasible design for pymoo."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from moo.runtime import Spec, failed_result, failure_reason
from ocp.landing.design import DESIGN_NAMES, DesignBox
from ocp.landing.objective import FIFTH_VARIABLES, Objective
from ocp.landing.recipe import flight_setup
from ocp.population.knots import KnotControls
from ocp.scenario import Scenario, scenario_from_dict

__all__ = [
    "ProblemSpec",
    "EvalTask",
    "EvalResult",
    "failed_result",
    "failure_reason",
    "chained_task",
    "constraint_violation",
    "FAILED_F",
    "Kind",
    "BATCH_KINDS",
    "EvaluatorBase",
]

FAILED_F = (1e12, 1e3)  # objectives given to pymoo for a failed evaluation (G > 0)
Kind = Literal["ocp", "fixed-control", "exact", "ga-control"]
#: Kinds whose evaluations are time-series simulations, evaluated a population at a time.
BATCH_KINDS = ("fixed-control", "ga-control")


@dataclass(frozen=True)
class ProblemSpec(Spec):
    """Everything a worker needs to build an evaluator (picklable; ``key`` covers every
    field).

    Attributes
    ----------
    kind
        ``"ocp"`` (optimal control in the loop) or ``"fixed-control"`` (the paper's).
    scenario_doc
        The parsed scenario TOML (shipped to workers, which need no file).
    scenario_source
        Path the scenario came from (resolves relative aircraft/aero file paths).
    box
        Bounds of ``(alpha0, mach0, theta0, delta_e0)``, SI units.
    w_bounds
        Bounds of the weight ``w`` (OCP only).
    wind_scale
        Wind multiplier (0 = still air).
    fifth
        The fifth OCP design variable: ``"w"`` (weight of J) or ``"eps"`` (acceleration
        bound, m/s^2, with ``w = 1``).
    eps_bounds
        Bounds of ``eps`` when it is the fifth variable, m/s^2 (from the anchors).
    ga_knots, ga_encoding
        ``ga-control``: knots per control and their encoding (:mod:`ocp.population.knots`).
    ga_dt_s
        Step of the batched simulation of the GA methods, s (:mod:`ocp.population.simulator`).
    """

    kind: Kind
    scenario_doc: Mapping[str, Any]
    scenario_source: str
    box: DesignBox
    w_bounds: tuple[float, float] = (0.0, 1.0)
    wind_scale: float = 1.0
    fifth: Literal["w", "eps"] = "w"
    eps_bounds: tuple[float, float] = (0.0, 0.0)
    ga_knots: int = 8
    ga_encoding: str = "values"
    ga_dt_s: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in ("ocp", "fixed-control", "exact", "ga-control"):
            raise ValueError(
                f"kind {self.kind!r} not allowed; allowed 'ocp', 'fixed-control', 'exact', "
                "'ga-control'"
            )
        lo, hi = self.w_bounds
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"w bounds {self.w_bounds!r} must satisfy 0 <= lo <= hi <= 1")
        if not 0.0 <= self.wind_scale <= 10.0:
            raise ValueError(f"wind_scale = {self.wind_scale!r} outside [0, 10]")
        if self.fifth not in FIFTH_VARIABLES:
            raise ValueError(f"fifth = {self.fifth!r} not allowed; allowed 'w', 'eps'")

    @property
    def fifth_bounds(self) -> tuple[float, float]:
        """Bounds of the fifth OCP design variable."""
        return self.w_bounds if self.fifth == "w" else self.eps_bounds

    def objective_of(self, x: np.ndarray) -> Objective:
        """The objective an OCP design ``x`` (5 entries) asks for: its fifth variable as
        the weight w or the acceleration bound eps (m/s^2), as ``fifth`` says."""
        return Objective.from_fifth(self.fifth, float(x[4]))

    @property
    def entry(self) -> str:
        """The scenario's ``[ocp] entry`` ("trimmed" or "paper")."""
        return str(dict(self.scenario_doc.get("ocp") or {}).get("entry", "trimmed"))

    @property
    def design_names(self) -> tuple[str, ...]:
        """``ga-control``: the design variables among the variables (the entry Mach with a
        trimmed entry, whose attitude and elevator are gate constraints; all four with the
        paper's entry)."""
        return ("mach0",) if self.entry == "trimmed" else DESIGN_NAMES

    def _knots(self) -> KnotControls:
        return KnotControls(self.ga_knots, self.ga_encoding, (-1.0, 1.0), (0.0, 1.0), 1.0, 1.0)  # type: ignore[arg-type]

    @property
    def names(self) -> tuple[str, ...]:
        if self.kind == "fixed-control":
            return DESIGN_NAMES
        if self.kind == "ga-control":
            return (*self.design_names, *self._knots().names())
        return (*DESIGN_NAMES, self.fifth)

    def _box_part(self, arr: np.ndarray) -> np.ndarray:
        return arr[[DESIGN_NAMES.index(n) for n in self.design_names]]

    @property
    def lower(self) -> np.ndarray:
        lo = self.box.lower_array
        if self.kind == "fixed-control":
            return lo
        if self.kind == "ga-control":
            return np.concatenate([self._box_part(lo), self._knots().lower])
        return np.append(lo, self.fifth_bounds[0])

    @property
    def upper(self) -> np.ndarray:
        hi = self.box.upper_array
        if self.kind == "fixed-control":
            return hi
        if self.kind == "ga-control":
            return np.concatenate([self._box_part(hi), self._knots().upper])
        return np.append(hi, self.fifth_bounds[1])

    def scenario(self) -> Scenario:
        return scenario_from_dict(self.scenario_doc, source=self.scenario_source)


@dataclass(frozen=True)
class EvalTask:
    """One evaluation to run: its key, position, design and optional warm start.

    ``objective`` overrides the design's fifth variable (``None``: the design's,
    :meth:`ProblemSpec.objective_of`); ``J_ref`` and ``acc_ref`` are the normalizations
    of the weighted objective (the anchors' ranges; ``None``: the scenario's ``[ocp]``
    values).  ``eps_path``: acceleration bounds (m/s^2) solved in turn before the task's
    own objective, each warm from the one before (a continuation along eps from the warm
    start towards a bound far from it; their solves are not stored).  ``acc_floor``: the
    least acceleration (m/s^2) the OCP reaches, below which the ruler backs no bound off
    (:func:`ocp.landing.ruler.solve_on_ruler`)."""

    key: str
    generation: int
    index: int
    x: np.ndarray
    warm_key: str | None = None
    warm: bytes | None = None
    objective: Objective | None = None
    J_ref: float | None = None
    acc_ref: float | None = None
    eps_path: tuple[float, ...] = ()
    acc_floor: float | None = None

    def failed(self, reason: str, time_s: float, extra: Mapping[str, Any]) -> EvalResult:
        """The failed evaluation of this task (:func:`moo.runtime.failed_result`): no
        objectives, the worker's pid among the facts; pymoo sees an infeasible design."""
        return EvalResult(
            self.key,
            self.generation,
            self.index,
            np.asarray(self.x, float),
            np.nan,
            np.nan,
            reason,
            False,
            0,
            time_s,
            self.warm_key,
            {"pid": os.getpid(), **extra},
        )


@dataclass(frozen=True)
class EvalResult:
    """What a worker returns (converted to a :class:`moo.evaluations.run_store.EvalRecord`
    by the study)."""

    key: str
    generation: int
    index: int
    x: np.ndarray
    J: float
    acc_max: float
    status: str
    success: bool
    iterations: int
    time_s: float
    warm_key: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    warm: bytes | None = None

    @property
    def ok(self) -> bool:
        """Whether the evaluation counts as feasible (the runtime's record protocol)."""
        return self.success


def chained_task(
    key: str,
    generation: int,
    index: int,
    x: np.ndarray,
    prev: Any,
    store: Any,
    **overrides: Any,
) -> EvalTask:
    """The next task of a chain of warm starts: warm-started from the record ``prev`` when
    it succeeded (its stored solution read from ``store``, a
    :class:`moo.evaluations.run_store.RunStore`), cold otherwise; ``overrides`` are the
    task's ``objective``, ... ."""
    warm_key = prev.key if prev is not None and prev.success else None
    warm = store.warm_data(warm_key) if warm_key else None
    return EvalTask(key, generation, index, np.asarray(x, float), warm_key, warm, **overrides)


def constraint_violation(success: bool, extra: Mapping[str, Any] | None) -> float:
    """The constraint value ``G`` given to pymoo (``G <= 0`` feasible): -1 for a successful
    evaluation; for a crashed fixed-control flight the fraction of the horizon it did not
    fly, in (0, 1]; 1 for any other failure (solver failure, error, lost worker)."""
    if success:
        return -1.0
    return float((extra or {}).get("violation", 1.0))


class EvaluatorBase:
    """Shared set-up: the scenario's flight model (aircraft, wind, dynamics, trim), built once."""

    def __init__(self, spec: ProblemSpec) -> None:
        self.spec = spec
        self.scenario = spec.scenario()
        self.flight = flight_setup(self.scenario)
        self.aircraft = self.flight.aircraft
        self.wind = self.flight.wind
        self.dyn = self.flight.dyn
        self.trim = self.flight.trim
        self.lock = threading.Lock()  # CasADi solvers are not re-entrant

    def _fail(self, task: EvalTask, status: str, t0: float, **extra: Any) -> EvalResult:
        return failed_result(task, status, time.perf_counter() - t0, **extra)
