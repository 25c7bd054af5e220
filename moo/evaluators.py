"""Which evaluator a problem kind uses, one per process (built on first use), and the
function the executors ship to workers."""

from __future__ import annotations

import threading
import time

from moo.batch_eval import BatchEvaluator, ControlGAEvaluator, FixedControlEvaluator
from moo.problems import ExactEvaluator, OCPEvaluator
from moo.tasks import EvalResult, EvalTask, ProblemSpec, failed_result

__all__ = ["get_evaluator", "evaluator_class", "run_task", "Evaluator"]

Evaluator = OCPEvaluator | BatchEvaluator

_EVALUATORS: dict[str, type[OCPEvaluator] | type[BatchEvaluator]] = {
    "ocp": OCPEvaluator,
    "exact": ExactEvaluator,
    "fixed-control": FixedControlEvaluator,
    "ga-control": ControlGAEvaluator,
}
_CACHE: dict[str, Evaluator] = {}
_CACHE_LOCK = threading.Lock()


def evaluator_class(spec: ProblemSpec) -> type[OCPEvaluator] | type[BatchEvaluator]:
    """The evaluator class of ``spec.kind``."""
    return _EVALUATORS[spec.kind]


def get_evaluator(spec: ProblemSpec) -> Evaluator:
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
