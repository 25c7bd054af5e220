"""The resumable evaluation session of a multiobjective run: what every method driver
(:mod:`moo.methods.registry`) is given — the run's store, settings, method, problem,
executor and anchors — and how it evaluates tasks (stored ones read back, the rest run and
stored as each completes)."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np

from moo.evaluations.evaluators import get_evaluator, run_task
from moo.evaluations.run_store import EvalRecord, RunStore
from moo.evaluations.tasks import EvalResult, EvalTask, ProblemSpec
from moo.methods.anchors import Anchors
from moo.methods.registry import Method, method_of
from moo.metrics.fronts import Normalization, hypervolume_2d
from moo.runtime.executors import Executor
from moo.studies.settings import RunSettings, problem_spec

__all__ = ["Session"]


class Session:
    """A run in progress: store, settings, method, problem, executor, progress bar and the
    anchors that normalize its weighted objective.

    Attributes
    ----------
    store
        The run folder's store, written as each evaluation completes.
    settings, method
        The run settings and their method (:func:`moo.methods.registry.method_of`).
    spec
        The evaluation problem (refined by :meth:`use_anchors`).
    executor
        Where the evaluations run (:mod:`moo.runtime.executors`).
    norm
        The normalization of the objectives for the hypervolume.
    new
        Evaluations done since the run was opened or resumed.
    anchors
        The anchors of the run, once :meth:`use_anchors` set them.
    """

    def __init__(
        self,
        store: RunStore,
        settings: RunSettings,
        executor: Executor,
        progress: bool = False,
        total: int = 0,
    ) -> None:
        self.store, self.settings, self.executor = store, settings, executor
        self.method: Method = method_of(settings.method)
        self.spec: ProblemSpec = problem_spec(settings)
        self.norm: Normalization = settings.normalization
        self.new = 0
        self.anchors: Anchors | None = None  # set by use_anchors
        self._F = [r.objectives for r in store.records() if r.success]
        self._bar = None
        if progress:
            from tqdm import tqdm

            done, _ = store.count()
            self._bar = tqdm(
                # a wall-time budget ends the run before any count: no total, no ETA
                total=None if settings.max_wall_s or settings.max_cpu_s else total,
                initial=done,
                file=sys.stderr,
                disable=None,  # drawn only on a terminal: logs stay clean
                unit="eval",
                desc=settings.method,
                dynamic_ncols=True,
            )
            self._postfix()

    def _postfix(self) -> None:
        if self._bar is not None:
            _, failed = self.store.count()
            self._bar.set_postfix(failed=failed, hv=f"{self.hypervolume():.4f}")

    def use_anchors(self, anchors: Anchors | None) -> None:
        """Normalize the weighted objective of every later task by ``anchors`` (and bound
        the fifth variable ``eps`` by them)."""
        self.anchors = anchors
        if anchors is not None and self.spec.fifth == "eps":
            self.spec = replace(self.spec, eps_bounds=anchors.eps_bounds)

    def hypervolume(self) -> float:
        """Normalized hypervolume of the successful evaluations so far, -."""
        Z = self.norm(np.array(self._F).reshape(-1, 2))
        return hypervolume_2d(Z, (1.0, 1.0))

    def evaluate(
        self, tasks: Sequence[EvalTask], executor: Executor | None = None
    ) -> list[EvalRecord]:
        """Records of ``tasks`` in task order: stored ones read back, the rest evaluated
        (each stored as soon as it completes)."""
        out: dict[str, EvalRecord] = {}
        todo = []
        a = self.anchors
        if a is not None:
            tasks = [
                t if t.J_ref is not None else replace(t, J_ref=a.J_range, acc_ref=a.acc_range)
                for t in tasks
            ]
        # the exact front: the stored design is the optimum, not the task's guess
        optimum = self.method.optimizes_design
        for t in tasks:
            rec = self.store.get(t.key) if optimum else self.store.check_design(t.key, t.x)
            if rec is None:
                todo.append(t)
            else:
                out[t.key] = rec
        batch = self.method.simulated  # one commit per batch of simulations
        results: Iterable[EvalResult]
        if batch:
            # Simulations: the whole batch in one call, in this process (threads).
            results = get_evaluator(self.spec).evaluate_batch(todo) if todo else []
        else:
            results = (executor or self.executor).run(self.spec, todo, run_task)
        me = os.getpid()
        for res in results:
            extra = dict(res.extra)
            if extra.get("pid", me) != me:  # a worker's CPU time (in-process: counted)
                self.store.add_worker_cpu(float(extra.get("cpu_s", 0.0)))
            extra["cpu_at"] = self.store.cpu_s()
            rec = self.store.put(
                EvalRecord(
                    res.key,
                    res.generation,
                    res.index,
                    res.x,
                    res.J,
                    res.acc_max,
                    res.status,
                    res.success,
                    res.iterations,
                    res.time_s,
                    0.0,
                    res.warm_key,
                    extra,
                    res.warm,
                ),
                commit=not batch,
            )
            out[rec.key] = rec
            self.new += 1
            if rec.success:
                self._F.append(rec.objectives)
            if self._bar is not None:
                self._bar.update(1)
                if not batch:
                    self._postfix()
        if batch:
            self.store.commit()
        if self._bar is not None and batch:
            self._postfix()  # once per batch: the hypervolume of thousands is not free
        return [out[t.key] for t in tasks]

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
