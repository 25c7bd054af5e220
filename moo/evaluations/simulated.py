"""Evaluators of the genetic-algorithm methods: a whole population of time-series
simulations per call (:class:`ocp.population.simulator.BatchSimulator`), scored by the landing
problem's own definitions (:class:`ocp.population.scoring.BatchLanding`).

- ``fixed-control`` (``ga-baseline``, ``ga-kriging``): the paper's design
  ``(alpha0, mach0, theta0, delta_e0)`` is the initial state, the elevator is held at
  ``delta_e0`` and the throttle at the trim throttle; a flight that reaches the ground is
  infeasible (violation: the fraction of the horizon not flown).  Beside J (against the
  scenario's ``[objective] elevator_reference``) each feasible flight keeps the paper's J,
  against its held elevator ``delta_e(0)`` (no elevator term), as ``extra["J_held"]``.
- ``ga-control``: the design variables of the scenario's entry (the entry Mach with the
  default trimmed entry, whose gate ``alpha``, ``theta``, ``delta_e`` at ``entry_s`` must lie
  in the design box; all four with the paper's entry) and ``K`` knots of the elevator and
  of the throttle (:mod:`ocp.population.knots`), with the OCP's rate limits, spool dynamics,
  ranges and path constraints; infeasible designs carry their summed normalized violation.

The GA sees the objectives on the simulation's step ``ga_dt_s``; :func:`remeasure` re-flies
designs on the ruler's 0.05 s (:data:`ocp.landing.ruler.RULER_DT_S`), which is what the
run's front, hypervolume and comparison report.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from moo.evaluations.run_store import EvalRecord, RunStore
from moo.evaluations.tasks import EvalResult, EvalTask, EvaluatorBase, ProblemSpec, failed_result
from moo.metrics.fronts import pareto_mask
from ocp.landing.ruler import RULER_DT_S, RULER_FEASIBILITY_TOL, path_violations
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.trajectory import Trajectory
from ocp.population.knots import KnotControls
from ocp.population.scoring import NO_TRIM_VIOLATION, BatchLanding, FlightScores

__all__ = [
    "BatchEvaluator",
    "FixedControlEvaluator",
    "ControlGAEvaluator",
    "remeasure",
    "as_simulated",
]


class BatchEvaluator(EvaluatorBase):
    """Shared machinery: the batched problem on the GA's step and on the ruler."""

    def __init__(self, spec: ProblemSpec) -> None:
        super().__init__(spec)
        self.problem = BatchLanding(self.flight, spec.ga_dt_s, spec.box)
        self._ruler: BatchLanding | None = None
        self.build_s = 0.0

    def landing(self, ruler: bool) -> BatchLanding:
        """The batched problem on the GA's step, or on the ruler's (built on first use)."""
        if not ruler:
            return self.problem
        if self._ruler is None:
            self._ruler = self.problem.with_dt(min(RULER_DT_S, self.spec.ga_dt_s))
        return self._ruler

    def flights(
        self, prob: BatchLanding, X: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Initial states (N, 7), controls on the grid (N, n + 1, 2), valid entries (N,),
        J's reference elevator (N,) and the designs' alpha0 (N,) of the variables ``X``."""
        raise NotImplementedError

    def result(
        self, task: EvalTask, sc: FlightScores, i: int, valid: bool, time_s: float, tol: float
    ) -> EvalResult:
        """The result of flight ``i``; ``tol``: the summed normalized violation it may have
        and still be feasible (0 on the GA's step; :data:`RULER_FEASIBILITY_TOL` on the
        ruler, the tolerance of every method's flights there)."""
        raise NotImplementedError

    def on_ruler(self, res: EvalResult, prob: BatchLanding, fl: Any, i: int) -> EvalResult:
        """``res`` of flight ``i`` of ``fl`` flown on the ruler, checked against every path
        constraint of the landing OCP (:func:`ocp.landing.ruler.path_violations`): the
        same rule as the OCP plans' (a violation above the tolerance is infeasible)."""
        if not res.success:
            return res
        opt = prob.options
        terms = path_violations(
            fl.state("h")[i],
            fl.outputs["alpha"][i],
            fl.outputs["V"][i],
            fl.outputs["mach"][i],
            fl.state("theta")[i],
            fl.state("q")[i],
            fl.state("power")[i],
            opt.h_floor,
            prob.alpha_range,
            (opt.V_min, opt.V_max),
            (opt.mach_box[0], opt.mach_box[1]),
        )
        v = float(sum(terms.values()))
        extra = {
            **res.extra,
            "ruler_feasible": v <= RULER_FEASIBILITY_TOL,
            "ruler_violation": v,
            "ruler_violations": {k: t for k, t in terms.items() if t > 0},
        }
        if v <= RULER_FEASIBILITY_TOL:
            return replace(res, extra=extra)
        worst = max(terms, key=terms.get)
        return replace(res, success=False, status=f"path: {worst}", extra=extra)

    def evaluate(self, task: EvalTask) -> EvalResult:
        return self.evaluate_batch([task])[0]

    def trajectories(self, X: np.ndarray, labels: Sequence[str]) -> list[Trajectory]:
        """The flights of the variables ``X`` (N, n_var) on the ruler, as trajectories
        (a crashed flight ends at its last sample above the ground)."""
        prob = self.landing(True)
        x0, U, _, _, _ = self.flights(prob, np.atleast_2d(X))
        ws = self.spec.wind_scale
        fl = prob.sim.fly(x0, U, ws)
        out = []
        for i, label in enumerate(labels):
            S = fl.states[i]
            n = int(np.argmax(~(S[:, 1] > 0.0))) if np.any(~(S[:, 1] > 0.0)) else len(S)
            S = S[: max(n, 2)]
            _, y = self.dyn.evaluate(S[:, :7], S[:, 7:9], ws)
            Y = np.column_stack([y[k] for k in OUTPUT_NAMES])
            out.append(
                Trajectory(
                    t=fl.t[: len(S)], states=S[:, :7], controls=S[:, 7:9], outputs=Y, label=label
                )
            )
        return out

    def evaluate_batch(self, tasks: Sequence[EvalTask], ruler: bool = False) -> list[EvalResult]:
        """Results of ``tasks`` in order, all flown in one batched call; an error fails the
        batch's tasks with its text (the run goes on)."""
        if not tasks:
            return []
        t0 = time.perf_counter()
        try:
            prob = self.landing(ruler)
            X = np.array([np.asarray(t.x, float) for t in tasks])
            x0, U, valid, de_ref, alpha0 = self.flights(prob, X)
            with self.lock:
                fl = prob.sim.fly(x0, U, self.spec.wind_scale)
            sc = prob.scores(fl, de_ref, alpha0)
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            dt = time.perf_counter() - t0
            return [failed_result(t, f"error: {exc}", dt / len(tasks)) for t in tasks]
        per = (time.perf_counter() - t0) / len(tasks)
        tol = RULER_FEASIBILITY_TOL if ruler else 0.0
        out = [self.result(t, sc, i, bool(valid[i]), per, tol) for i, t in enumerate(tasks)]
        if ruler:
            out = [self.on_ruler(r, prob, fl, i) for i, r in enumerate(out)]
        return out


def _ok(task: EvalTask, J: float, acc: float, status: str, time_s: float, **extra: Any):
    return EvalResult(
        task.key,
        task.generation,
        task.index,
        np.asarray(task.x, float),
        float(J),
        float(acc),
        status,
        True,
        0,
        time_s,
        None,
        {"pid": os.getpid(), **extra},
    )


class FixedControlEvaluator(BatchEvaluator):
    """The paper's evaluation: simulate the fixed control from the design."""

    def flights(self, prob: BatchLanding, X: np.ndarray):  # noqa: ANN201
        D = X[:, :4]
        x0, U0, valid = prob.paper_entry(D, self.spec.wind_scale)
        U = np.repeat(U0[:, None, :], prob.t.size, axis=1)
        return x0, U, valid, prob.elevator_reference(D[:, 3]), D[:, 0]

    def result(
        self, task: EvalTask, sc: FlightScores, i: int, valid: bool, time_s: float, tol: float
    ) -> EvalResult:
        if not valid:
            return failed_result(task, "error: design outside the model's range", time_s)
        common = {"h_min": float(sc.h_min[i]), "dt_s": self.landing(False).sim.dt}
        if sc.crashed[i]:
            # Infeasible, not a large J: the flown part of a crashed flight is short, so its
            # J says nothing.  The violation grows with how early the aircraft hit the
            # ground, so the GA's constraint domination prefers flights that last longer.
            return failed_result(
                task,
                f"crashed: ground contact at t = {sc.contact_time_s[i]:.2f} s, "
                f"x = {sc.contact_x_m[i]:.0f} m",
                time_s,
                crashed=True,
                contact_time_s=float(sc.contact_time_s[i]),
                contact_x_m=float(sc.contact_x_m[i]),
                J_flown=float(sc.J[i]),
                acc_max_flown=float(sc.acc_max[i]),
                violation=float(sc.terms["ground"][i]),
                **common,
            )
        J, acc = float(sc.J[i]), float(sc.acc_max[i])
        if not (np.isfinite(J) and np.isfinite(acc)):
            return failed_result(task, "simulation_not_finite", time_s, **common)
        return _ok(
            task,
            J,
            acc,
            "simulated",
            time_s,
            t_acc_max_s=float(sc.t_acc_max_s[i]),
            J_held=float(sc.J_held[i]),
            **common,
        )


class ControlGAEvaluator(BatchEvaluator):
    """Design and elevator/throttle knots, simulated with the OCP's constraints."""

    def knots(self, prob: BatchLanding) -> KnotControls:
        s = self.spec
        return KnotControls(
            s.ga_knots,
            s.ga_encoding,  # type: ignore[arg-type]
            prob.delta_e_range,
            prob.throttle_range,
            prob.delta_e_rate_max,
            prob.throttle_rate_max,
        )

    def flights(self, prob: BatchLanding, X: np.ndarray):  # noqa: ANN201
        n_d = len(self.spec.design_names)
        ws = self.spec.wind_scale
        if n_d == 1:
            x0, U0, valid = prob.trimmed_entry(X[:, 0], ws)
            alpha0 = np.full(X.shape[0], np.nan)
            de_ref = prob.elevator_reference(U0[:, 0])
        else:
            x0, U0, valid = prob.paper_entry(X[:, :4], ws)
            alpha0, de_ref = X[:, 0], prob.elevator_reference(X[:, 3])
        U = self.knots(prob).histories(X[:, n_d:], U0, prob.t)
        return x0, U, valid, de_ref, alpha0

    def design(self, task: EvalTask, sc: FlightScores, i: int) -> list[float]:
        """``(alpha0 rad, mach0, theta0 rad, delta_e0 rad)`` of the flight: the gate's
        attitude and elevator with a trimmed entry, the variables with the paper's."""
        x = np.asarray(task.x, float)
        if len(self.spec.design_names) == 1:
            a, th, de = sc.gate[i]
            return [float(a), float(x[0]), float(th), float(de)]
        return [float(v) for v in x[:4]]

    def result(
        self, task: EvalTask, sc: FlightScores, i: int, valid: bool, time_s: float, tol: float
    ) -> EvalResult:
        common = {
            "h_min": float(sc.h_min[i]),
            "dt_s": float(self.landing(False).sim.dt),
            "design": self.design(task, sc, i),
        }
        if not valid:
            return failed_result(
                task, "infeasible: no steady entry", time_s, violation=NO_TRIM_VIOLATION, **common
            )
        v = float(sc.violation[i])
        if v > tol or not (np.isfinite(sc.J[i]) and np.isfinite(sc.acc_max[i])):
            worst = sc.worst(i) or "not finite"
            terms = {k: round(float(t[i]), 6) for k, t in sc.terms.items() if t[i] > 0}
            return failed_result(
                task,
                f"infeasible: {worst}",
                time_s,
                violation=v if v > 0 else 1.0,
                violations=terms,
                crashed=bool(sc.crashed[i]),
                **common,
            )
        return _ok(
            task,
            sc.J[i],
            sc.acc_max[i],
            "simulated",
            time_s,
            t_acc_max_s=float(sc.t_acc_max_s[i]),
            **common,
        )


def as_simulated(rec: EvalRecord) -> EvalRecord:
    """``rec`` as the optimizer saw it (on the GA's step): a record re-measured on the
    ruler keeps its simulated objectives and feasibility in ``extra``, so a resumed run
    regenerates exactly the same populations."""
    e = rec.extra or {}
    if "J_sim" not in e:
        return rec
    return replace(rec, J=e["J_sim"], acc_max=e["acc_max_sim"], success=bool(e["success_sim"]))


def remeasure(store: RunStore, ev: BatchEvaluator) -> int:
    """Re-fly the run's non-dominated designs on the ruler (0.05 s) and store what it
    measures, until every non-dominated design is ruler-measured (a design dominated on
    the GA's step may become non-dominated once others are re-measured).  A design found
    infeasible on the ruler is marked failed.  Returns the number of designs re-flown."""
    n = 0
    # The records are read once and kept in step with what is written: their objectives
    # as an array, which of them are ruler-measured and which still feasible.
    live = [r for r in store.records() if r.success]
    F = np.array([r.objectives for r in live], dtype=float).reshape(-1, 2)
    measured = np.array([bool((r.extra or {}).get("ruler")) for r in live], dtype=bool)
    alive = np.ones(len(live), dtype=bool)
    while alive.any():
        front = np.zeros(len(live), dtype=bool)
        front[alive] = pareto_mask(F[alive])
        idx = np.flatnonzero(front & ~measured)
        if idx.size == 0:
            return n
        todo = [live[i] for i in idx]
        tasks = [EvalTask(r.key, r.generation, r.index, r.x) for r in todo]
        rows = []
        for i, r, q in zip(idx, todo, ev.evaluate_batch(tasks, ruler=True), strict=True):
            extra = {
                **dict(r.extra or {}),
                **{k: v for k, v in q.extra.items() if k != "pid"},
                "ruler": True,
                "J_sim": r.J,
                "acc_max_sim": r.acc_max,
                "success_sim": r.success,
                "dt_s": ev.landing(True).sim.dt,
            }
            status = q.status if q.success else f"infeasible on the ruler ({q.status})"
            rows.append((r.key, q.J, q.acc_max, q.success, status, extra))
            live[i] = replace(r, J=q.J, acc_max=q.acc_max, status=status, extra=extra)
            F[i] = (q.J, q.acc_max)
            measured[i], alive[i] = True, bool(q.success)
        store.update_many(rows)
        n += len(todo)
    return n
