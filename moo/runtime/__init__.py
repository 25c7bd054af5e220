"""The work-unit runtime of the studies: what a worker needs (a :class:`Spec`, keyed by
all of its fields), the per-process context built from it, the task and record
protocols with the one failed-record helper, the task-function guard, the store
interface, the stamp that ties a run folder to the version and settings that wrote it,
and the provenance recorded with it.  The multiobjective study's evaluations
(:mod:`moo.evaluations.tasks`), the guidance Monte Carlo's flights
(:mod:`moo.evaluations.guidance`) and the atlas's lines (:mod:`moo.evaluations.atlas`)
are declared on it; the executors (:mod:`moo.runtime.executors`) run any of them."""

from moo.runtime.context import clear_contexts, context
from moo.runtime.provenance import provenance, write_run_file
from moo.runtime.records import (
    Record,
    Task,
    TaskFunction,
    failed_result,
    failure_reason,
    unit_of_work,
)
from moo.runtime.spec import Spec, canonical, digest
from moo.runtime.stamp import (
    StampError,
    check_stamp,
    check_version,
    project_version,
    run_stamp,
)
from moo.runtime.store import RecordLog, Store

__all__ = [
    "Record",
    "RecordLog",
    "Spec",
    "StampError",
    "Store",
    "Task",
    "TaskFunction",
    "canonical",
    "check_stamp",
    "check_version",
    "clear_contexts",
    "context",
    "digest",
    "failed_result",
    "failure_reason",
    "project_version",
    "provenance",
    "run_stamp",
    "unit_of_work",
    "write_run_file",
]
