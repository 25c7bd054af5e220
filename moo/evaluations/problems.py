"""What one evaluation of the multiobjective study is: the OCP-in-the-loop problem and the
paper's fixed-control problem, their evaluators (built once per process) and the pymoo
problem definitions.

OCP in the loop (``kind="ocp"``): the design is ``(alpha0, mach0, theta0, delta_e0, w)``
(or ``eps`` instead of ``w``: ``ProblemSpec.fifth``).  How the four design variables start
the approach is the scenario's ``[ocp] entry`` (:mod:`ocp.landing.problem`: a trimmed
entry with a gate by default, the paper's initial state with ``"paper"``).  The prebuilt
:class:`ocp.landing.problem.LandingOCP` is re-solved with weight ``w`` of ``J / J_ref`` against
``acc_max / acc_ref``, the references being the scenario's anchors carried by the task
(``EvalTask.J_ref``/``acc_ref``, from :mod:`moo.methods.anchors`), or with ``w = 1`` and the bound
``eps``.  The objectives ``(J, acc_max)`` are measured on the ruler
(:mod:`ocp.landing.ruler`: the plan re-flown on a 0.05 s grid, the acceleration bound
backed off where it is exceeded between the collocation points).  An IPOPT failure is
infeasible and recorded with its status.

Fixed control (``kind="fixed-control"``): the design is ``(alpha0, mach0, theta0,
delta_e0)``, the aircraft flies with the elevator held at ``delta_e0`` and the trim
throttle (:func:`ocp.population.fixed_control.fixed_control_run`), the paper's evaluation, on an
output grid of at most the ruler's 0.05 s.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np
from pymoo.core.problem import Problem

from moo.evaluations.tasks import (
    FAILED_F,
    EvalResult,
    EvalTask,
    EvaluatorBase,
    ProblemSpec,
    chained_task,
    constraint_violation,
    failed_result,
)
from ocp.landing.config import ocp_config
from ocp.landing.objective import Objective
from ocp.landing.recipe import build_landing_ocp
from ocp.landing.ruler import FineGrid, solve_on_ruler
from ocp.landing.weights import nlp_refs
from ocp.solver.nlp import NLPResult

__all__ = [
    "ProblemSpec",
    "EvalTask",
    "EvalResult",
    "OCPEvaluator",
    "ExactEvaluator",
    "pymoo_problem",
    "encode_warm",
    "decode_warm",
    "failed_result",
    "chained_task",
    "constraint_violation",
    "FAILED_F",
]


def encode_warm(result: NLPResult) -> bytes:
    """Primal and dual solution of an :class:`ocp.solver.nlp.NLPResult` and the NLP
    parameters it was solved with, as bytes."""
    z, lx, lg, p = (
        np.asarray(a, dtype=np.float64).ravel()
        for a in (result.z, result.lam_x, result.lam_g, result.params)
    )
    return np.concatenate([[z.size, lg.size], z, lx, lg, p]).astype(np.float64).tobytes()


def decode_warm(blob: bytes, params: np.ndarray) -> NLPResult:
    """An :class:`ocp.solver.nlp.NLPResult` carrying only what a warm start needs: the
    stored solution and the parameters it was solved with (``params`` for a blob stored
    without them)."""
    a = np.frombuffer(blob, dtype=np.float64)
    n_z, n_g = int(a[0]), int(a[1])
    end = 2 + 2 * n_z + n_g
    z, lx, lg = a[2 : 2 + n_z], a[2 + n_z : 2 + 2 * n_z], a[2 + 2 * n_z : end]
    stored = a[end:]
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
        params=stored.copy() if stored.size else np.asarray(params, dtype=float),
    )


class OCPEvaluator(EvaluatorBase):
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
        objective: Objective | None = None,
        J_ref: float | None = None,
        acc_ref: float | None = None,
    ) -> np.ndarray:
        """NLP parameters for design ``x`` (4 design variables, then the fifth;
        ``objective`` overrides the fifth's, :meth:`ProblemSpec.objective_of`)."""
        if objective is None:
            objective = self.spec.objective_of(x)
        if J_ref is not None and acc_ref is not None:  # the anchors' ranges
            opts = self.cfg.options
            J_ref, acc_ref = nlp_refs(objective.w, J_ref, acc_ref, opts.J_ref, opts.acc_ref)
        return self.setup.params(
            (x[0], x[1], x[2], x[3]),
            objective=objective,
            wind_scale=self.spec.wind_scale,
            J_ref=J_ref,
            acc_ref=acc_ref,
        )

    def _warm_start(self, blob: bytes, params: np.ndarray) -> NLPResult | None:
        """The stored solution ``blob`` as the start of a solve with ``params``: the whole
        result at the parameters it was solved with, so that the OCP's warm-start rules
        (:meth:`ocp.landing.problem.LandingOCP.solve`: another weight keeps only the primal
        point) see the step from the source to this solve (``None``: a solution of
        another NLP size)."""
        w = decode_warm(blob, params)
        if w.z.size != self.ocp.nlp.n_z or w.params.size != params.size:
            return None
        return self.ocp.nlp.result_of(w.z, w.params, w.lam_x, w.lam_g, w.status)

    def solve(self, task: EvalTask) -> EvalResult:
        """Solve the OCP for ``task`` (its objective, or its design's fifth variable's)."""
        t0 = time.perf_counter()
        try:
            x = np.asarray(task.x, float)
            p = self.params(x, task.objective, task.J_ref, task.acc_ref)
            warm = self._warm_start(task.warm, p) if task.warm is not None else None
            with self.lock:
                path_its = 0
                for eps in task.eps_path:  # the continuation towards the task's bound
                    pe = self.params(x, Objective.bound(eps), task.J_ref, task.acc_ref)
                    step = self.ocp.solve(pe, warm=warm)
                    path_its += step.iterations
                    if step.success:
                        warm = step
                rs = solve_on_ruler(self.ocp, p, self.ruler, warm=warm, acc_floor=task.acc_floor)
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            return self._fail(task, f"error: {exc}".splitlines()[0][:200], t0)
        sol, m = rs.solution, rs.measurement
        objective = self.ocp.unpack(p).objective
        ok = bool(sol.success and np.isfinite(m.J) and np.isfinite(m.acc_max))
        # The ruler's feasibility (the path constraints on the 0.05 s grid, not only at
        # the collocation points) is recorded beside the solver's: continuations and warm
        # starts follow the solver, a comparison counts a plan feasible only when both hold
        # (moo.studies.compare), the rule of the GA designs re-flown on the ruler.
        status = sol.status
        return EvalResult(
            task.key,
            task.generation,
            task.index,
            np.asarray(task.x, float),
            float(m.J),
            float(m.acc_max),
            status,
            ok,
            int(rs.iterations) + path_its,
            time.perf_counter() - t0,
            task.warm_key if warm is not None else None,
            {
                "pid": os.getpid(),
                "w": objective.w,
                "eps": objective.eps,
                "solve_s": sol.solve_s,
                "max_violation": sol.max_violation,
                "h_min": float(np.min(m.trajectory["h"])),
                "J_ocp": m.J_ocp,
                "acc_max_ocp": m.acc_max_ocp,
                "t_acc_max_s": m.t_acc_max_s,
                "acc_excess": m.excess,
                "bound_excess_first": rs.first_excess,
                "bound_excess": m.bound_excess,
                "ruler_feasible": bool(m.feasible),
                "ruler_violation": m.violation,
                "ruler_violations": {k: v for k, v in m.violations.items() if v > 0},
                "backoff_rounds": rs.rounds,
                "warm_retried": rs.warm_retried,
                "warm_abandoned": rs.warm_abandoned,
                "eps_path": list(task.eps_path),
                "eps_path_iterations": path_its,
                "design": list(rs.design),
                "params": [float(v) for v in rs.solution.result.params],
            },
            encode_warm(sol.result) if ok else None,
        )

    def evaluate(self, task: EvalTask) -> EvalResult:
        return self.solve(task)


class ExactEvaluator(OCPEvaluator):
    """The landing OCP with the four design variables as bounded decision variables (the
    design box): one solve optimizes design and controls together.  The task's design is
    the initial guess; the result's ``x`` is the optimal design and ``eps``."""

    def __init__(self, spec: ProblemSpec) -> None:
        EvaluatorBase.__init__(self, spec)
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
        res = self.solve(task)
        if not res.success:
            return res
        eps = res.extra.get("eps")
        x = np.append(np.asarray(res.extra["design"], float), np.nan if eps is None else eps)
        return replace(res, x=x)


def pymoo_problem(spec: ProblemSpec):
    """The pymoo problem (2 objectives, 1 constraint ``G <= 0`` = evaluation succeeded).

    Evaluation happens outside pymoo (ask-and-tell), so ``_evaluate`` is never called.
    """
    return Problem(n_var=len(spec.names), n_obj=2, n_ieq_constr=1, xl=spec.lower, xu=spec.upper)
