"""What a method driver is given: the run in progress as the drivers see it.

A driver (:func:`moo.methods.nsga2.run_ga`, :func:`moo.methods.sweep.run_sweep`, ...)
reads the run's settings, store and problem and hands tasks to the session to evaluate.
These protocols name exactly that much, so the methods know nothing of the study that
runs them: :class:`moo.studies.session.Session` and :class:`moo.studies.settings.RunSettings`
satisfy them, and the methods room imports no study (not even for annotations).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from moo.evaluations.run_store import EvalRecord, RunStore
from moo.evaluations.tasks import EvalTask, ProblemSpec
from ocp.landing.design import DesignBox

__all__ = ["DriverSettings", "MethodFacts", "Session"]


class DriverSettings(Protocol):
    """The run settings a driver and a method's budget read (the ``[moo]`` table)."""

    @property
    def seed(self) -> int: ...
    @property
    def pop(self) -> int: ...
    @property
    def generations(self) -> int: ...
    @property
    def n_generations(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def box(self) -> DesignBox: ...
    @property
    def kriging_initial(self) -> int: ...
    @property
    def kriging_infill(self) -> int: ...
    @property
    def kriging_generations(self) -> int: ...
    @property
    def kriging_log_J(self) -> bool: ...
    @property
    def sweep_points(self) -> int: ...
    @property
    def exact_points(self) -> int: ...
    @property
    def exact_starts(self) -> int: ...
    @property
    def max_wall_s(self) -> float: ...
    @property
    def max_cpu_s(self) -> float: ...


class MethodFacts(Protocol):
    """What a driver asks of the method it runs."""

    @property
    def warm_started(self) -> bool: ...


class Session(Protocol):
    """A run in progress: its store, settings, method and problem, and the evaluation of
    tasks (stored ones read back, the rest evaluated and stored as each completes)."""

    @property
    def store(self) -> RunStore: ...
    @property
    def settings(self) -> DriverSettings: ...
    @property
    def method(self) -> MethodFacts: ...
    @property
    def spec(self) -> ProblemSpec: ...

    def evaluate(self, tasks: Sequence[EvalTask]) -> list[EvalRecord]:
        """Records of ``tasks`` in task order."""
        ...
