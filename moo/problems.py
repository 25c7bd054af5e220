"""What one evaluation of the multiobjective study is: the OCP-in-the-loop problem and the
paper's fixed-control problem, their evaluators (built once per process) and the pymoo
problem definitions.

OCP in the loop (``kind="ocp"``): the design is ``(alpha0, mach0, theta0, delta_e0, w)``
(or ``eps`` instead of ``w``: ``ProblemSpec.fifth``).  How the four design variables start
the approach is the scenario's ``[ocp] entry`` (:mod:`ocp.landing.problem`: a trimmed
entry with a gate by default, the paper's initial state with ``"paper"``).  The prebuilt
:class:`ocp.landing.LandingOCP` is re-solved with weight ``w`` of ``J / J_ref`` against
``acc_max / acc_ref``, the references being the scenario's anchors carried by the task
(``EvalTask.J_ref``/``acc_ref``, from :mod:`moo.anchors`), or with ``w = 1`` and the bound
``eps``.  The objectives ``(J, acc_max)`` are measured on the ruler
(:mod:`ocp.landing.ruler`: the plan re-flown on a 0.05 s grid, the acceleration bound
backed off where it is exceeded between the collocation points).  An IPOPT failure is
infeasible and recorded with its status.

Fixed control (``kind="fixed-control"``): the design is ``(alpha0, mach0, theta0,
delta_e0)``, the aircraft flies with the elevator held at ``delta_e0`` and the trim
throttle (:func:`ocp.fixed_control.fixed_control_run`), the paper's evaluation, on an
output grid of at most the ruler's 0.05 s.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from pymoo.core.problem import Problem

from ocp.landing.config import ocp_config
from ocp.landing.design import DESIGN_NAMES, DesignBox
from ocp.landing.fixed_control import PaperDesign, fixed_control_run
from ocp.landing.problem import EPS_OFF, PARAM_NAMES
from ocp.landing.recipe import build_landing_ocp, flight_setup
from ocp.landing.ruler import RULER_DT_S, FineGrid, solve_on_ruler
from ocp.landing.weights import nlp_refs
from ocp.model.simulate import Simulator
from ocp.scenario import Scenario, scenario_from_dict
from ocp.solver.nlp import NLPResult

__all__ = [
    "ProblemSpec",
    "EvalTask",
    "EvalResult",
    "OCPEvaluator",
    "FixedControlEvaluator",
    "get_evaluator",
    "evaluator_class",
    "ExactEvaluator",
    "run_task",
    "pymoo_problem",
    "encode_warm",
    "decode_warm",
    "failed_result",
    "chained_task",
    "constraint_violation",
    "FAILED_F",
]

FAILED_F = (1e12, 1e3)  # objectives given to pymoo for a failed evaluation (G > 0)
Kind = Literal["ocp", "fixed-control", "exact"]


@dataclass(frozen=True)
class ProblemSpec:
    """Everything a worker needs to build an evaluator (picklable, hashable by ``key``).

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
    """

    kind: Kind
    scenario_doc: Mapping[str, Any]
    scenario_source: str
    box: DesignBox
    w_bounds: tuple[float, float] = (0.0, 1.0)
    wind_scale: float = 1.0
    fifth: Literal["w", "eps"] = "w"
    eps_bounds: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in ("ocp", "fixed-control", "exact"):
            raise ValueError(
                f"kind {self.kind!r} not allowed; allowed 'ocp', 'fixed-control', 'exact'"
            )
        lo, hi = self.w_bounds
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"w bounds {self.w_bounds!r} must satisfy 0 <= lo <= hi <= 1")
        if not 0.0 <= self.wind_scale <= 10.0:
            raise ValueError(f"wind_scale = {self.wind_scale!r} outside [0, 10]")
        if self.fifth not in ("w", "eps"):
            raise ValueError(f"fifth = {self.fifth!r} not allowed; allowed 'w', 'eps'")

    @property
    def fifth_bounds(self) -> tuple[float, float]:
        """Bounds of the fifth OCP design variable."""
        return self.w_bounds if self.fifth == "w" else self.eps_bounds

    @property
    def names(self) -> tuple[str, ...]:
        return DESIGN_NAMES if self.kind == "fixed-control" else (*DESIGN_NAMES, self.fifth)

    @property
    def lower(self) -> np.ndarray:
        lo = self.box.lower_array
        return lo if self.kind == "fixed-control" else np.append(lo, self.fifth_bounds[0])

    @property
    def upper(self) -> np.ndarray:
        hi = self.box.upper_array
        return hi if self.kind == "fixed-control" else np.append(hi, self.fifth_bounds[1])

    @property
    def key(self) -> str:
        """Digest identifying the evaluator (the per-process cache key)."""
        blob = json.dumps(
            [
                self.kind,
                self.scenario_doc,
                self.scenario_source,
                list(self.box.lower),
                list(self.box.upper),
                list(self.w_bounds),
                self.wind_scale,
                self.fifth,
            ],
            sort_keys=True,
            default=str,
        )
        return hashlib.sha1(blob.encode()).hexdigest()[:16]

    def scenario(self) -> Scenario:
        return scenario_from_dict(self.scenario_doc, source=self.scenario_source)


@dataclass(frozen=True)
class EvalTask:
    """One evaluation to run: its key, position, design and optional warm start.

    ``w`` and ``eps`` override the design's fifth variable; ``J_ref`` and ``acc_ref`` are
    the normalizations of the weighted objective (the anchors' ranges; ``None``: the
    scenario's ``[ocp]`` values)."""

    key: str
    generation: int
    index: int
    x: np.ndarray
    warm_key: str | None = None
    warm: bytes | None = None
    w: float | None = None
    eps: float | None = None
    J_ref: float | None = None
    acc_ref: float | None = None


@dataclass(frozen=True)
class EvalResult:
    """What a worker returns (converted to a :class:`moo.store.EvalRecord` by the study)."""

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
    it succeeded (its stored solution read from ``store``, a :class:`moo.store.RunStore`),
    cold otherwise; ``overrides`` are the task's ``w``, ``eps``, ... ."""
    warm_key = prev.key if prev is not None and prev.success else None
    warm = store.warm_data(warm_key) if warm_key else None
    return EvalTask(key, generation, index, np.asarray(x, float), warm_key, warm, **overrides)


def failed_result(task: EvalTask, status: str, time_s: float = 0.0, **extra: Any) -> EvalResult:
    """A failed evaluation of ``task`` with its reason ``status`` (at most 200 characters,
    first line); the study stores it and the optimizer sees an infeasible design."""
    reason = (status.splitlines() or [""])[0][:200]
    return EvalResult(
        task.key,
        task.generation,
        task.index,
        np.asarray(task.x, float),
        np.nan,
        np.nan,
        reason,
        False,
        0,
        float(time_s),
        task.warm_key,
        {"pid": os.getpid(), **extra},
    )


def encode_warm(result: NLPResult) -> bytes:
    """Primal and dual solution of an :class:`ocp.solver.nlp.NLPResult` as bytes."""
    z, lx, lg = (
        np.asarray(a, dtype=np.float64).ravel() for a in (result.z, result.lam_x, result.lam_g)
    )
    return np.concatenate([[z.size, lg.size], z, lx, lg]).astype(np.float64).tobytes()


def decode_warm(blob: bytes, params: np.ndarray) -> NLPResult:
    """An :class:`ocp.solver.nlp.NLPResult` carrying only what a warm start needs."""
    a = np.frombuffer(blob, dtype=np.float64)
    n_z, n_g = int(a[0]), int(a[1])
    z, lx, lg = a[2 : 2 + n_z], a[2 + n_z : 2 + 2 * n_z], a[2 + 2 * n_z : 2 + 2 * n_z + n_g]
    e = np.zeros(0)
    return NLPResult(
        status="warm",
        success=True,
        iterations=0,
        solve_s=0.0,
        objective=np.nan,
        t_nodes=e,
        x_nodes=e,
        u_nodes=e,
        v=e,
        t_points=e,
        x_points=e,
        u_points=e,
        max_violation=0.0,
        violations=(),
        z=z.copy(),
        lam_x=lx.copy(),
        lam_g=lg.copy(),
        params=np.asarray(params, dtype=float),
    )


class _Base:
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


class OCPEvaluator(_Base):
    """The landing OCP built once, re-solved per design (warm-started when given) and
    measured on the ruler."""

    def __init__(self, spec: ProblemSpec) -> None:
        super().__init__(spec)
        self.setup = build_landing_ocp(self.scenario, flight=self.flight)
        self.cfg = self.setup.config
        self.ocp = self.setup.ocp
        self.ruler = FineGrid(self.ocp)
        self.build_s = self.ocp.nlp.build_s

    def params(
        self,
        x: np.ndarray,
        w: float | None = None,
        eps: float | None = None,
        J_ref: float | None = None,
        acc_ref: float | None = None,
    ) -> np.ndarray:
        """NLP parameters for design ``x`` (4 or 5 entries; ``w``/``eps`` override
        ``x[4]``)."""
        if w is None and eps is None:
            if self.spec.fifth == "eps" and len(x) > 4:
                w, eps = 1.0, float(x[4])
            else:
                w = float(x[4])
        weight = 1.0 if w is None else float(w)
        if J_ref is not None and acc_ref is not None:  # the anchors' ranges
            opts = self.cfg.options
            J_ref, acc_ref = nlp_refs(weight, J_ref, acc_ref, opts.J_ref, opts.acc_ref)
        return self.setup.params(
            (x[0], x[1], x[2], x[3]),
            weight=weight,
            eps=eps,
            wind_scale=self.spec.wind_scale,
            J_ref=J_ref,
            acc_ref=acc_ref,
        )

    def solve(self, task: EvalTask, w: float | None = None, eps: float | None = None) -> EvalResult:
        """Solve the OCP for ``task`` (optionally with a given ``w`` and ``eps``)."""
        t0 = time.perf_counter()
        try:
            p = self.params(np.asarray(task.x, float), w, eps, task.J_ref, task.acc_ref)
            warm = decode_warm(task.warm, p) if task.warm is not None else None
            if warm is not None and warm.z.size != self.ocp.nlp.n_z:
                warm = None
            with self.lock:
                rs = solve_on_ruler(self.ocp, p, self.ruler, warm=warm)
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            return self._fail(task, f"error: {exc}".splitlines()[0][:200], t0)
        sol, m = rs.solution, rs.measurement
        ok = bool(sol.success and np.isfinite(m.J) and np.isfinite(m.acc_max))
        return EvalResult(
            task.key,
            task.generation,
            task.index,
            np.asarray(task.x, float),
            float(m.J),
            float(m.acc_max),
            sol.status,
            ok,
            int(rs.iterations),
            time.perf_counter() - t0,
            task.warm_key if warm is not None else None,
            {
                "pid": os.getpid(),
                "w": float(p[PARAM_NAMES.index("w")]),
                "eps": (
                    None
                    if p[PARAM_NAMES.index("eps")] >= EPS_OFF
                    else float(p[PARAM_NAMES.index("eps")])
                ),
                "solve_s": sol.solve_s,
                "max_violation": sol.max_violation,
                "h_min": float(np.min(m.trajectory["h"])),
                "J_ocp": m.J_ocp,
                "acc_max_ocp": m.acc_max_ocp,
                "t_acc_max_s": m.t_acc_max_s,
                "acc_excess": m.excess,
                "bound_excess_first": rs.first_excess,
                "bound_excess": m.bound_excess,
                "backoff_rounds": rs.rounds,
                "design": list(rs.design),
                "params": [float(v) for v in rs.solution.result.params],
            },
            encode_warm(sol.result) if ok else None,
        )

    def evaluate(self, task: EvalTask) -> EvalResult:
        return self.solve(task, w=task.w, eps=task.eps)


class ExactEvaluator(OCPEvaluator):
    """The landing OCP with the four design variables as bounded decision variables (the
    design box): one solve optimizes design and controls together.  The task's design is
    the initial guess; the result's ``x`` is the optimal design and ``eps``."""

    def __init__(self, spec: ProblemSpec) -> None:
        _Base.__init__(self, spec)
        cfg = ocp_config(self.scenario)
        opts = replace(
            cfg.options,
            free_design=True,
            design_lower=tuple(spec.box.lower),
            design_upper=tuple(spec.box.upper),
        )
        self.setup = build_landing_ocp(
            self.scenario, flight=self.flight, config=replace(cfg, options=opts)
        )
        self.cfg = self.setup.config
        self.ocp = self.setup.ocp
        self.ruler = FineGrid(self.ocp)
        self.build_s = self.ocp.nlp.build_s

    def evaluate(self, task: EvalTask) -> EvalResult:
        res = self.solve(task, w=task.w, eps=task.eps)
        if not res.success:
            return res
        eps = res.extra.get("eps")
        x = np.append(np.asarray(res.extra["design"], float), np.nan if eps is None else eps)
        return replace(res, x=x)


class FixedControlEvaluator(_Base):
    """The paper's evaluation: simulate the fixed control from the design."""

    def __init__(self, spec: ProblemSpec) -> None:
        super().__init__(spec)
        self.sim = Simulator(self.dyn)
        self.build_s = 0.0
        # The ruler's grid: the approach's output grid, refined to at most 0.05 s.
        ap = self.scenario.approach
        n = int(np.ceil((ap.duration - 1e-9) / min(ap.dt, RULER_DT_S)))
        self.time_grid = np.linspace(0.0, ap.duration, n + 1)

    def evaluate(self, task: EvalTask) -> EvalResult:
        t0 = time.perf_counter()
        ap = self.scenario.approach
        x = np.asarray(task.x, float)
        try:
            with self.lock:
                run = fixed_control_run(
                    self.dyn,
                    self.sim,
                    PaperDesign(*x[:4]),
                    self.trim.throttle,
                    ap.h0,
                    self.time_grid,
                    self.scenario.objective,
                    x0=ap.x0,
                    wind_scale=self.spec.wind_scale,
                )
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            return self._fail(task, f"error: {exc}".splitlines()[0][:200], t0)
        J, acc = run.objectives.J, run.objectives.acc_max
        elapsed = time.perf_counter() - t0
        h_min = float(np.min(run.trajectory["h"]))
        if run.crashed:
            # Infeasible, not a large J: the flown part of a crashed flight is short, so its
            # J says nothing.  The violation grows with how early the aircraft hit the
            # ground, so the GA's constraint domination prefers flights that last longer.
            horizon = float(ap.time_grid[-1] - ap.time_grid[0])
            return self._fail(
                task,
                run.describe_crash(),
                t0,
                h_min=h_min,
                crashed=True,
                contact_time_s=run.contact_time_s,
                contact_x_m=run.contact_x_m,
                J_flown=float(J),
                acc_max_flown=float(acc),
                violation=float(1.0 - (run.contact_time_s - ap.time_grid[0]) / horizon),
            )
        ok = bool(np.isfinite(J) and np.isfinite(acc))
        return EvalResult(
            task.key,
            task.generation,
            task.index,
            x,
            float(J),
            float(acc),
            "simulated" if ok else "simulation_not_finite",
            ok,
            0,
            elapsed,
            None,
            {
                "pid": os.getpid(),
                "h_min": h_min,
                "t_acc_max_s": float(run.trajectory.t[int(np.argmax(run.trajectory["acc"]))]),
            },
        )


def constraint_violation(success: bool, extra: Mapping[str, Any] | None) -> float:
    """The constraint value ``G`` given to pymoo (``G <= 0`` feasible): -1 for a successful
    evaluation; for a crashed fixed-control flight the fraction of the horizon it did not
    fly, in (0, 1]; 1 for any other failure (solver failure, error, lost worker)."""
    if success:
        return -1.0
    return float((extra or {}).get("violation", 1.0))


_EVALUATORS = {"ocp": OCPEvaluator, "exact": ExactEvaluator, "fixed-control": FixedControlEvaluator}
_CACHE: dict[str, OCPEvaluator | FixedControlEvaluator] = {}
_CACHE_LOCK = threading.Lock()


def evaluator_class(spec: ProblemSpec) -> type[OCPEvaluator] | type[FixedControlEvaluator]:
    """The evaluator class of ``spec.kind``."""
    return _EVALUATORS[spec.kind]


def get_evaluator(spec: ProblemSpec) -> OCPEvaluator | FixedControlEvaluator:
    """The evaluator of ``spec`` for this process, built on first use only."""
    with _CACHE_LOCK:
        ev = _CACHE.get(spec.key)
        if ev is None:
            ev = _EVALUATORS[spec.kind](spec)
            _CACHE[spec.key] = ev
        return ev


def run_task(spec: ProblemSpec, task: EvalTask) -> EvalResult:
    """Evaluate one task in this process (the function shipped to pool and Dask workers).

    Anything unexpected becomes a failed evaluation carrying the error text, so one bad
    design never stops a run.
    """
    t0 = time.perf_counter()
    try:
        return get_evaluator(spec).evaluate(task)
    except Exception as exc:  # noqa: BLE001 - recorded, not fatal
        return failed_result(task, f"error: {type(exc).__name__}: {exc}", time.perf_counter() - t0)


def pymoo_problem(spec: ProblemSpec):
    """The pymoo problem (2 objectives, 1 constraint ``G <= 0`` = evaluation succeeded).

    Evaluation happens outside pymoo (ask-and-tell), so ``_evaluate`` is never called.
    """
    return Problem(n_var=len(spec.names), n_obj=2, n_ieq_constr=1, xl=spec.lower, xu=spec.upper)
