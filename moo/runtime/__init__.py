"""The work-unit runtime of the studies: what a worker needs (a :class:`Spec`, keyed by
all of its fields), the per-process context built from it, the task and record
protocols with the one failed-record helper, the task-function guard, and the store
interface.  The multiobjective study's evaluations (:mod:`moo.tasks`), the guidance
Monte Carlo's flights (:mod:`moo.guidance_flights`) and the atlas's lines
(:mod:`moo.atlas_tasks`) are declared on it; the executors (:mod:`moo.parallel`) run
any of them."""

from moo.runtime.context import clear_contexts, context
from moo.runtime.records import (
    Record,
    Task,
    TaskFunction,
    failed_result,
    failure_reason,
    unit_of_work,
)
from moo.runtime.spec import Spec, canonical, digest
from moo.runtime.store import RecordLog, Store

__all__ = [
    "Record",
    "RecordLog",
    "Spec",
    "Store",
    "Task",
    "TaskFunction",
    "canonical",
    "clear_contexts",
    "context",
    "digest",
    "failed_result",
    "failure_reason",
    "unit_of_work",
]
