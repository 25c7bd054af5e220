"""Orchestration of a multiobjective run: start or resume it in its run folder, run its
method (:mod:`moo.methods.registry`) in a session (:mod:`moo.studies.session`), write
its front, solutions, figures and summary (settings: :mod:`moo.studies.settings`).

Determinism: pymoo's NSGA-II is seeded; every generation's population is evaluated as a
whole and told back in index order, so the populations depend only on the seed and the
objective values.  An OCP evaluation of generation ``g`` is warm-started from the nearest
successful design (normalized design space, ties by key) among generations ``< g``, never
from whatever finished first, so results do not depend on the number of workers.  On
``--resume`` the same populations are regenerated and every finished key is read from the
store instead of being evaluated again.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.run_store import EvalRecord, RunStore, StoreError
from moo.evaluations.tasks import ProblemSpec
from moo.figures.runs import plot_run
from moo.methods.anchors import ANCHOR_KEYS, Anchors
from moo.methods.exact_front import front_gap
from moo.methods.registry import METHODS, Method, method_of
from moo.metrics.fronts import hypervolume, pareto_mask
from moo.runtime import run_stamp
from moo.runtime.executors import Executor, SerialExecutor, make_executor
from moo.studies.pareto_solutions import write_ga_solutions, write_pareto_solutions
from moo.studies.session import Session
from moo.studies.settings import (
    RunSettings,
    _parse_settings,
    check_executor,
    check_run_stamp,
    check_tables,
    load_settings,
    make_settings,
    moo_config,
    problem_spec,
    stamped_settings,
    with_method,
)
from moo.studies.study_result import StudyResult, study_result
from ocp.config import ConfigError
from ocp.scenario import Scenario, load_scenario

__all__ = [
    "METHODS",
    "RunSettings",
    "RunSummary",
    "StudyResult",
    "moo_config",
    "make_settings",
    "Session",
    "run_study",
    "resume_study",
    "run_summary",
    "run_status",
    "problem_spec",
    "check_executor",
    "check_tables",
    "load_settings",
    "with_method",
    "AT_START_S",
]

#: A front design whose acc_max occurs before this time (s) is set by its entry.
AT_START_S = 1.0


def _connect(settings: RunSettings, scheduler: str | None) -> Executor | None:
    """The Dask executor of ``scheduler``, connected before the run folder is touched
    (``None`` without a scheduler, or for the sweeps, which run in this process)."""
    if not scheduler or method_of(settings.method).in_process:
        return None
    try:
        return make_executor(None, scheduler)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--scheduler {scheduler}: cannot connect ({exc})") from None


def _execute(
    store: RunStore,
    settings: RunSettings,
    workers: int | None,
    scheduler: str | None,
    progress: bool,
    plots: bool,
    executor: Executor | None = None,
) -> StudyResult:
    """Run the method of ``settings`` in ``store`` (and its exact front in ``RUN/exact``
    when it has one), then write its solutions, figures and summary.

    The exact front's evaluations use the same executor (its workers already started);
    with workers in other processes this process meanwhile writes the run's own solutions
    and figures, all but the front drawn with the exact front (:class:`_Background`)."""
    method = method_of(settings.method)
    if executor is None:
        executor = SerialExecutor() if method.in_process else make_executor(workers, scheduler)
    try:
        spec, new = _evaluate(store, settings, executor, progress)
        exact = None
        if method.exact_front and settings.exact_front:
            # Solutions and figures of this run beside the exact front's evaluations when
            # those run in other processes (CasADi is kept to one thread of this one).
            later = None
            if isinstance(executor, SerialExecutor):
                _solutions(store, method, spec, executor)
            else:
                later = _Background(_solutions_and_figures, store.folder, settings, spec, plots)
            try:
                exact = _exact_front(store, settings, executor, progress, plots)
            finally:
                if later is not None:
                    later.join()
            if plots and later is None:
                plot_run(store, spec.names, settings.normalization, front=False)
            if plots:
                plot_run(store, spec.names, settings.normalization, exact=exact, rest=False)
        else:
            _solutions(store, method, spec, executor)
            if plots:
                plot_run(store, spec.names, settings.normalization)
    finally:
        executor.close()
    # run_summary measures the run against RUN/exact when it is there
    summary = replace(run_summary(store), evaluations_new=new).to_json()
    (store.folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return study_result(store, settings.method, spec.names, summary)


def _evaluate(
    store: RunStore, settings: RunSettings, executor: Executor, progress: bool
) -> tuple[ProblemSpec, int]:
    """Run the method's evaluations in ``store`` (marked finished); its problem (refined
    by the anchors) and the number of new evaluations."""
    method = method_of(settings.method)
    session = Session(store, settings, executor, progress, method.evaluations(settings))
    try:
        method.run(session)
        store.mark_finished()
        store.write_pareto_csv(session.spec.names)
    finally:
        session.close()
    return session.spec, session.new


def _solutions(
    store: RunStore, method: Method, spec: ProblemSpec, executor: Executor | None = None
) -> None:
    """The trajectories of the Pareto designs (for ``landing-opt validate RUN``); an OCP
    run's on ``executor``'s workers (default: this process), which hold its evaluator."""
    if method.simulated:
        write_ga_solutions(store, spec)
    else:
        write_pareto_solutions(store, spec, executor)


def _solutions_and_figures(
    folder: Path, settings: RunSettings, spec: ProblemSpec, plots: bool
) -> None:
    """:func:`_solutions` and the figures but the front, from the finished run's own
    read-only connection (a thread's)."""
    with RunStore.open(folder, read_only=True) as ro:
        _solutions(ro, method_of(settings.method), spec)
        if plots:
            plot_run(ro, spec.names, settings.normalization, front=False)


class _Background:
    """``fn(*args)`` in a thread, started at once; :meth:`join` re-raises its error."""

    def __init__(self, fn: Any, *args: Any) -> None:
        self._error: BaseException | None = None

        def target() -> None:
            try:
                fn(*args)
            except BaseException as exc:  # noqa: BLE001 - re-raised by join
                self._error = exc

        self._thread = threading.Thread(target=target, name="run-solutions", daemon=True)
        self._thread.start()

    def join(self) -> None:
        self._thread.join()
        if self._error is not None:
            raise self._error


def _exact_front(
    store: RunStore,
    settings: RunSettings,
    executor: Executor,
    progress: bool,
    plots: bool,
) -> list[EvalRecord]:
    """Compute (or finish) the exact front of the run's problem in ``RUN/exact`` on
    ``executor``, with its solutions, figures and summary; its evaluations (drawn beside
    the run's front)."""
    folder = store.folder / "exact"
    exact_settings = replace(settings, method="exact")
    if (folder / "settings.json").exists():
        ex_store = _open_to_resume(folder, exact_settings)
    else:
        ex_store = RunStore.create(
            folder, exact_settings.to_dict(), "", run_stamp(stamped_settings(exact_settings))
        )
    try:
        spec, new = _evaluate(ex_store, exact_settings, executor, progress)
        _solutions(ex_store, method_of("exact"), spec, executor)
        if plots:
            plot_run(ex_store, spec.names, exact_settings.normalization)
        summary = replace(run_summary(ex_store), evaluations_new=new).to_json()
        (folder / "summary.json").write_text(json.dumps(summary, indent=2))
        return ex_store.records()
    finally:
        ex_store.close()


def run_study(
    scenario: Scenario | str | Path,
    method: str,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    plots: bool = True,
    **overrides: Any,
) -> StudyResult:
    """Start a run of ``method`` on ``scenario`` in the new folder ``out``.

    Parameters
    ----------
    scenario
        The scenario, or the path of its TOML file.
    method
        A method of :data:`moo.methods.registry.METHODS` (``"ocp-nsga2"``, ``"exact"``,
        ``"eps-sweep"``, ``"weighted-sweep"``, ``"ga-baseline"``, ``"ga-kriging"``,
        ``"ga-control"``): the names ``landing-opt pareto/baseline/sweep --method``
        takes.  An unknown name is a :class:`~ocp.config.ConfigError` listing them.
    out
        The run folder, made here (an existing run is refused; continue it with
        :func:`resume_study`).
    workers, scheduler
        Local worker processes, or the address of a Dask scheduler.
    progress, plots
        Draw a progress bar on stderr; write the run's figures.
    overrides
        Run settings overriding the scenario's ``[moo]`` table (``pop``,
        ``generations``, ``evaluations``, ``seed``, ``points``, ``wind_scale``, ...).

    Returns the run's :class:`~moo.studies.study_result.StudyResult` (designs ``X``,
    objectives ``F``, the front, the records; a mapping of ``summary.json`` as well).

    Everything is checked before the folder is made: the settings, ``workers`` and
    ``scheduler``, the scenario's files (:meth:`~ocp.scenario.Scenario.check_inputs`).
    """
    method_of(method)
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    settings = make_settings(scenario, method, **overrides)
    check_executor(workers, scheduler)
    scenario.check_inputs()
    text = Path(scenario.source).read_text() if scenario.source else ""
    RunStore.check_new(out)
    executor = _connect(settings, scheduler)
    try:
        store = RunStore.create(
            out, settings.to_dict(), text, run_stamp(stamped_settings(settings))
        )
    except BaseException:
        if executor is not None:
            executor.close()
        raise
    try:
        return _execute(store, settings, workers, scheduler, progress, plots, executor)
    finally:
        store.close()


def resume_study(
    run_dir: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    plots: bool = True,
) -> StudyResult:
    """Continue the run in ``run_dir`` without redoing finished evaluations; the run's
    :class:`~moo.studies.study_result.StudyResult`."""
    check_executor(workers, scheduler)
    settings = load_settings(run_dir)
    try:  # the saved scenario, as the evaluations will read it
        problem_spec(settings).scenario().check_inputs()
    except ConfigError as exc:
        raise StoreError(f"{Path(run_dir) / 'settings.json'}: saved scenario: {exc}") from None
    with RunStore.open(run_dir, read_only=True) as ro:
        check_run_stamp(ro, settings)  # before any connection or write
    executor = _connect(settings, scheduler)
    try:
        store = _open_to_resume(run_dir, settings)
    except BaseException:
        if executor is not None:
            executor.close()
        raise
    try:
        return _execute(store, settings, workers, scheduler, progress, plots, executor)
    finally:
        store.close()


def _open_to_resume(folder: str | Path, settings: RunSettings) -> RunStore:
    """The run of ``folder`` opened to continue it, after checking that this version
    wrote it with ``settings`` (:func:`~moo.studies.settings.check_run_stamp`)."""
    store = RunStore.open(folder)
    try:
        check_run_stamp(store, settings)
    except BaseException:
        store.close()
        raise
    return store


@dataclass(frozen=True)
class RunSummary:
    """The machine-readable summary of a run folder (``summary.json``, ``--json``).

    Attributes
    ----------
    run_dir
        The run folder.
    method
        One of :data:`METHODS`.
    evaluations_total
        Evaluations in the store (successful or failed).
    evaluations_new
        Evaluations done by this call (0 when the run was only read).
    failed
        Failed evaluations.
    n_pareto
        Non-dominated successful evaluations.
    hypervolume
        Normalized hypervolume of the successful evaluations, -.
    wall_s
        Wall time of the run, s.
    front_acc_max_at_start
        Non-dominated designs whose acc_max (on the ruler) occurs in the first second.
    anchors
        Utopia and nadir of the anchors (:class:`moo.methods.anchors.Anchors`), when the run has
        them.
    exact_run_dir, igd_to_exact, dominating_exact
        With the exact front (``ocp-nsga2`` with ``exact_front``): its run folder, the
        IGD of this run's evaluations to it (:func:`moo.methods.exact_front.front_gap`) and
        the keys of the evaluations dominating it.
    """

    run_dir: str
    method: str
    evaluations_total: int
    evaluations_new: int
    failed: int
    n_pareto: int
    hypervolume: float
    wall_s: float
    front_acc_max_at_start: int = 0
    anchors: dict[str, float] | None = None
    exact_run_dir: str | None = None
    igd_to_exact: float | None = None
    dominating_exact: list[str] | None = None

    def to_json(self) -> dict[str, Any]:
        """The summary as a JSON object (keys in field order)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def run_summary(store: RunStore) -> RunSummary:
    """The machine-readable summary of a run folder."""
    s = _parse_settings(store.settings, store.folder / "settings.json")
    recs = store.records()
    ok = [r for r in recs if r.success]
    F = np.array([r.objectives for r in ok]).reshape(-1, 2)
    done, failed = store.count()
    front = [r for r, m in zip(ok, pareto_mask(F), strict=True) if m] if F.size else []
    at_start = sum(
        1 for r in front if float((r.extra or {}).get("t_acc_max_s", np.inf)) < AT_START_S
    )
    by_key = {r.key: r for r in ok}
    anchors = None
    if all(k in by_key for k in ANCHOR_KEYS):
        aJ, aA, aN = (by_key[k] for k in ANCHOR_KEYS)
        anchors = Anchors(aJ.J, aJ.acc_max, aA.acc_max, aN.J).to_json()
    gap, exact_dir = None, store.folder / "exact"
    if method_of(s.method).exact_front and (exact_dir / "settings.json").exists():
        ex = RunStore.open(exact_dir, read_only=True)
        try:
            if ex.finished:
                gap = front_gap(ok, ex.records())
        finally:
            ex.close()
    return RunSummary(
        run_dir=str(store.folder),
        method=s.method,
        evaluations_total=done,
        evaluations_new=0,
        failed=failed,
        n_pareto=int(pareto_mask(F).sum()) if F.size else 0,
        hypervolume=hypervolume(F, s.normalization) if F.size else 0.0,
        wall_s=store.wall_s() if not store.finished else float(store.get_meta("wall_s")),
        front_acc_max_at_start=at_start,
        anchors=anchors,
        exact_run_dir=str(exact_dir) if gap is not None else None,
        igd_to_exact=gap.igd if gap is not None else None,
        dominating_exact=list(gap.dominating) if gap is not None else None,
    )


def run_status(run_dir: str | Path) -> dict[str, Any]:
    """``{"run_dir", "method", "evaluations_done", "failed", "finished"}`` of a run."""
    method = load_settings(run_dir).method
    store = RunStore.open(run_dir, read_only=True)
    try:
        done, failed = store.count()
        return {
            "run_dir": str(store.folder),
            "method": method,
            "evaluations_done": done,
            "failed": failed,
            "finished": store.finished,
        }
    finally:
        store.close()
