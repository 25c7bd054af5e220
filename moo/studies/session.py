"""The resumable evaluation session of a multiobjective run: what every method driver
(:mod:`moo.methods.registry`) is given — the run's store, settings, method, problem,
executor and anchors — and how it evaluates tasks (stored ones read back, the rest run and
stored as each completes)."""

from __future__ import annotations

import os
import sys
from collections import deque
from collections.abc import Callable, Iterable, Sequence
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

    def _with_refs(self, t: EvalTask) -> EvalTask:
        """``t`` normalized by the run's anchors (when set and ``t`` has no refs)."""
        a = self.anchors
        if a is None or t.J_ref is not None:
            return t
        return replace(t, J_ref=a.J_range, acc_ref=a.acc_range)

    def _stored(self, t: EvalTask) -> EvalRecord | None:
        """The stored record of ``t`` (the exact front: by key, the stored design is the
        optimum, not the task's guess; else by key and design)."""
        if self.method.optimizes_design:
            return self.store.get(t.key)
        return self.store.check_design(t.key, t.x)

    def _put(self, res: EvalResult, commit: bool) -> EvalRecord:
        """Store the result ``res`` (a worker's CPU time counted) and draw it."""
        extra = dict(res.extra)
        if extra.get("pid", os.getpid()) != os.getpid():  # a worker's (in-process: counted)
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
            commit=commit,
        )
        self.new += 1
        if rec.success:
            self._F.append(rec.objectives)
        if self._bar is not None:
            self._bar.update(1)
            if commit:
                self._postfix()
        return rec

    def evaluate(
        self, tasks: Sequence[EvalTask], executor: Executor | None = None
    ) -> list[EvalRecord]:
        """Records of ``tasks`` in task order: stored ones read back, the rest evaluated
        (each stored as soon as it completes)."""
        out: dict[str, EvalRecord] = {}
        todo = []
        tasks = [self._with_refs(t) for t in tasks]
        for t in tasks:
            rec = self._stored(t)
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
        for res in results:
            rec = self._put(res, commit=not batch)
            out[rec.key] = rec
        if batch:
            self.store.commit()
        if self._bar is not None and batch:
            self._postfix()  # once per batch: the hypervolume of thousands is not free
        return [out[t.key] for t in tasks]

    def evaluate_chained(
        self,
        tasks: Sequence[EvalTask],
        then: Callable[[EvalRecord], Sequence[EvalTask]],
    ) -> list[EvalRecord]:
        """Evaluate ``tasks`` and, as each record comes (stored ones read back, the rest as
        each completes, stored at once), the tasks ``then(record)`` returns: chains of warm
        starts run side by side, each task queued as soon as the one it starts from is
        done, so no worker waits for a batch.  The records, in the order they came.

        The executor reads the queue live (:mod:`moo.runtime.executors`); results do not
        depend on the order (each task carries its own warm start)."""
        if self.method.simulated:
            raise ValueError("evaluate_chained runs OCP evaluations, not simulations")
        queue: deque[EvalTask] = deque()
        out: list[EvalRecord] = []

        def admit(new: Sequence[EvalTask]) -> None:
            pending = deque(self._with_refs(t) for t in new)
            while pending:  # stored records read back, and what they lead to
                t = pending.popleft()
                rec = self._stored(t)
                if rec is None:
                    queue.append(t)
                else:
                    out.append(rec)
                    pending.extend(self._with_refs(n) for n in then(rec))

        admit(tasks)
        for res in self.executor.run(self.spec, queue, run_task):
            rec = self._put(res, commit=True)
            out.append(rec)
            admit(then(rec))
        return out

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
