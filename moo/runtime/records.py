"""The task and record protocols of the runtime, the one helper that turns a task into
its failed record, and the guard that makes a task function's errors failed records."""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Mapping
from typing import Any, Protocol, TypeVar, runtime_checkable

from moo.runtime.spec import Spec

__all__ = [
    "Record",
    "Task",
    "TaskFunction",
    "failed_result",
    "failure_reason",
    "unit_of_work",
]


@runtime_checkable
class Record(Protocol):
    """A finished task's result, stored under its task's ``key``; ``ok`` says whether the
    task ran to its end (a failed record carries the reason in its status)."""

    @property
    def key(self) -> str: ...

    @property
    def ok(self) -> bool: ...


@runtime_checkable
class Task(Protocol):
    """One unit of work: its deterministic ``key`` and how it is recorded when it cannot
    be run (an error, a lost worker)."""

    @property
    def key(self) -> str: ...

    def failed(self, reason: str, time_s: float, extra: Mapping[str, Any]) -> Record:
        """The record of this task failed for ``reason`` after ``time_s`` s."""
        ...


T = TypeVar("T", bound=Task)
S = TypeVar("S", bound=Spec)
#: What the executors run for a task: a picklable module-level ``fn(spec, task)``.
TaskFunction = Callable[[Any, Any], Any]


def failure_reason(status: str) -> str:
    """The stored reason of a failed task: the first line of ``status``, at most 200
    characters."""
    return (status.splitlines() or [""])[0][:200]


def failed_result(task: Task, status: str, time_s: float = 0.0, **extra: Any) -> Any:
    """The failed record of ``task`` with the reason ``status`` (first line, at most 200
    characters) after ``time_s`` s; ``extra`` are further facts (``crashes``, ...)."""
    return task.failed(failure_reason(status), float(time_s), extra)


def unit_of_work(fn: Callable[[S, T], Any]) -> Callable[[S, T], Any]:
    """Decorate a task function so that anything it raises becomes the task's failed
    record with the error text and the time spent, s (one bad task never stops a run)."""

    @functools.wraps(fn)
    def run(spec: S, task: T) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(spec, task)
        except Exception as exc:  # noqa: BLE001 - a task that cannot run is a result
            return failed_result(
                task, f"error: {type(exc).__name__}: {exc}", time.perf_counter() - t0
            )

    return run
