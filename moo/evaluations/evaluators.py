"""Which evaluator a problem kind uses, one per process and spec (built on first use,
:func:`moo.runtime.context`), and the task function the executors ship to workers."""

from __future__ import annotations

import os
import time
from dataclasses import replace

from moo.evaluations.problems import ExactEvaluator, OCPEvaluator
from moo.evaluations.simulated import BatchEvaluator, ControlGAEvaluator, FixedControlEvaluator
from moo.evaluations.tasks import EvalResult, EvalTask, ProblemSpec
from moo.runtime import context, unit_of_work

__all__ = ["get_evaluator", "evaluator_class", "run_task", "Evaluator"]

Evaluator = OCPEvaluator | BatchEvaluator

_EVALUATORS: dict[str, type[OCPEvaluator] | type[BatchEvaluator]] = {
    "ocp": OCPEvaluator,
    "exact": ExactEvaluator,
    "fixed-control": FixedControlEvaluator,
    "ga-control": ControlGAEvaluator,
}


def evaluator_class(spec: ProblemSpec) -> type[OCPEvaluator] | type[BatchEvaluator]:
    """The evaluator class of ``spec.kind``."""
    return _EVALUATORS[spec.kind]


def _build(spec: ProblemSpec) -> Evaluator:
    return _EVALUATORS[spec.kind](spec)


def get_evaluator(spec: ProblemSpec) -> Evaluator:
    """The evaluator of ``spec`` for this process, built on first use only."""
    return context(spec, _build)


@unit_of_work
def run_task(spec: ProblemSpec, task: EvalTask) -> EvalResult:
    """Evaluate one task in this process (the function shipped to pool and Dask workers);
    anything unexpected becomes a failed evaluation carrying the error text, so one bad
    design never stops a run.  ``extra`` gains ``cpu_s`` (the CPU time of the evaluation
    in this process, s) and ``pid`` (this process): the run counts a worker's CPU time in
    its budget (:meth:`moo.evaluations.run_store.RunStore.cpu_s`)."""
    t0 = time.process_time()
    res = get_evaluator(spec).evaluate(task)
    cpu = time.process_time() - t0
    return replace(res, extra={**res.extra, "cpu_s": cpu, "pid": res.extra.get("pid", os.getpid())})
