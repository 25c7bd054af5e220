"""Orchestration of a multiobjective run: the resumable evaluation session, the
ask-and-tell NSGA-II loop, and the dispatch of the six methods (settings:
:mod:`moo.studies.settings`).

Methods (the ``method`` of a run)::

    ocp-nsga2       NSGA-II over (alpha0, Ma0, theta0, delta_e0, w or eps), OCP in the
                    loop, weights normalized by the anchors (moo.anchors); with
                    ``exact_front`` the exact front in RUN/exact and the gap to it
    exact           the exact front: design variables in the NLP, eps continuation
                    (moo.exact)
    eps-sweep       epsilon-constraint sweep of the OCP at the trim (moo.sweep)
    weighted-sweep  weighted-sum sweep of the OCP at the trim (moo.sweep)
    ga-baseline     the paper's GA: NSGA-II over fixed-control simulations
    ga-kriging      the paper's Kriging-assisted exploration (moo.baseline)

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
import sys
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.anchors import ANCHOR_KEYS, Anchors, run_anchors
from moo.baseline import run_kriging
from moo.batch_eval import as_simulated, remeasure
from moo.evaluators import get_evaluator, run_task
from moo.exact import front_gap, run_exact
from moo.metrics import hypervolume, hypervolume_2d, pareto_mask
from moo.parallel import Executor, SerialExecutor, make_executor
from moo.plots import plot_run
from moo.problems import FAILED_F, EvalTask, constraint_violation, pymoo_problem
from moo.store import EvalRecord, RunStore, StoreError
from moo.studies.pareto_solutions import (
    GA_METHODS,
    OCP_METHODS,
    write_ga_solutions,
    write_pareto_solutions,
)
from moo.studies.settings import (
    METHODS,
    RunSettings,
    _parse_settings,
    check_executor,
    check_tables,
    load_settings,
    make_settings,
    moo_config,
    problem_spec,
    with_method,
)
from moo.sweep import run_sweep
from moo.tasks import BATCH_KINDS
from ocp.config import ConfigError
from ocp.landing.recipe import flight_setup

__all__ = [
    "METHODS",
    "RunSettings",
    "RunSummary",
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


class Session:
    """A run in progress: store, executor, progress bar and the warm-start index."""

    def __init__(
        self,
        store: RunStore,
        settings: RunSettings,
        executor: Executor,
        progress: bool = False,
        total: int = 0,
    ) -> None:
        self.store, self.settings, self.executor = store, settings, executor
        self.spec = problem_spec(settings)
        self.norm = settings.normalization
        self.new = 0
        self.anchors: Anchors | None = None  # set by use_anchors
        self._F = [r.objectives for r in store.records() if r.success]
        self._bar = None
        if progress:
            from tqdm import tqdm

            done, _ = store.count()
            self._bar = tqdm(
                # a wall-time budget ends the run before any count: no total, no ETA
                total=None if settings.max_wall_s else total,
                initial=done,
                file=sys.stderr,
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
        # exact: the stored design is the optimum, not the task's guess
        exact = self.spec.kind == "exact"
        for t in tasks:
            rec = self.store.get(t.key) if exact else self.store.check_design(t.key, t.x)
            if rec is None:
                todo.append(t)
            else:
                out[t.key] = rec
        if self.spec.kind in BATCH_KINDS:
            # Simulations: the whole batch in one call, in this process (threads).
            results = iter(get_evaluator(self.spec).evaluate_batch(todo)) if todo else iter(())
        else:
            results = (executor or self.executor).run(self.spec, todo, run_task)
        batch = self.spec.kind in BATCH_KINDS  # one commit per batch of simulations
        for res in results:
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
                    res.extra,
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
                if self.spec.kind not in BATCH_KINDS:
                    self._postfix()
        if batch:
            self.store.commit()
        if self._bar is not None and batch:
            self._postfix()  # once per batch: the hypervolume of thousands is not free
        return [out[t.key] for t in tasks]

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _warm_index(records: list[EvalRecord], before: int, lower, upper):  # noqa: ANN001
    ok = sorted((r for r in records if r.success and r.generation < before), key=lambda r: r.key)
    if not ok:
        return None
    U = np.array([(r.x - lower) / (upper - lower) for r in ok])
    return [r.key for r in ok], U


def run_ga(session: Session) -> None:
    """NSGA-II by ask-and-tell over the session's problem (ocp-nsga2, ga-baseline,
    ga-control).  With ``max_wall_s`` the loop stops after the first generation that ends
    beyond it (the budget of equal-wall-time comparisons; the generations done then depend
    on the machine)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.termination import NoTermination
    from pymoo.problems.static import StaticProblem

    s, spec = session.settings, session.spec
    problem = pymoo_problem(spec)
    algo = NSGA2(pop_size=s.pop, eliminate_duplicates=True)
    algo.setup(problem, termination=NoTermination(), seed=s.seed, verbose=False)
    lo, hi = spec.lower, spec.upper
    for g in range(s.n_generations):
        pop = algo.ask()
        X = pop.get("X")
        index = _warm_index(session.store.records(), g, lo, hi) if spec.kind == "ocp" else None
        tasks = []
        for i, x in enumerate(X):
            key, warm_key, warm = f"g{g:04d}-i{i:04d}", None, None
            if index is not None:
                keys, U = index
                d = np.sum(((x - lo) / (hi - lo) - U) ** 2, axis=1)
                warm_key = keys[int(np.argmin(d))]
                warm = session.store.warm_data(warm_key)
            tasks.append(EvalTask(key, g, i, np.asarray(x, float), warm_key, warm))
        recs = [as_simulated(r) for r in session.evaluate(tasks)]
        F = np.array([r.objectives if r.success else FAILED_F for r in recs], dtype=float)
        G = np.array([[constraint_violation(r.success, r.extra)] for r in recs])
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
        algo.tell(infills=pop)
        if s.max_wall_s and session.store.wall_s() > s.max_wall_s:
            break


def trim_design(session: Session) -> np.ndarray:
    """``(alpha0, mach0, theta0, delta_e0)`` of the scenario's trimmed approach."""
    tr = flight_setup(session.spec.scenario()).trim
    return np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e])


def _run_method(session: Session) -> None:
    m = session.settings.method
    if m == "ocp-nsga2":
        session.use_anchors(run_anchors(session, trim_design(session)))
        run_ga(session)
    elif m == "exact":
        run_exact(session)
    elif m in ("ga-baseline", "ga-control"):
        run_ga(session)
        remeasure(session.store, get_evaluator(session.spec))
    elif m == "ga-kriging":
        run_kriging(session)
        remeasure(session.store, get_evaluator(session.spec))
    else:
        if m == "weighted-sweep":
            session.use_anchors(run_anchors(session, trim_design(session)))
        run_sweep(session, "epsilon" if m == "eps-sweep" else "weighted")


def _expected_total(s: RunSettings) -> int:
    if s.method == "eps-sweep":
        return s.evaluations or s.sweep_points
    if s.method == "weighted-sweep":
        return (s.evaluations or s.sweep_points) + len(ANCHOR_KEYS)
    if s.method == "ga-kriging":
        return s.evaluations or s.kriging_initial + s.generations * s.kriging_infill
    if s.method == "exact":
        return 2 * s.exact_starts + s.exact_points - 2
    anchors = len(ANCHOR_KEYS) if s.method == "ocp-nsga2" else 0
    return s.n_generations * s.pop + anchors


def _connect(settings: RunSettings, scheduler: str | None) -> Executor | None:
    """The Dask executor of ``scheduler``, connected before the run folder is touched
    (``None`` without a scheduler, or for the sweeps, which run in this process)."""
    if not scheduler or settings.method.endswith("sweep"):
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
) -> dict[str, Any]:
    sweep = settings.method.endswith("sweep")
    if executor is None:
        executor = SerialExecutor() if sweep else make_executor(workers, scheduler)
    session = Session(store, settings, executor, progress, _expected_total(settings))
    try:
        _run_method(session)
        store.mark_finished()
        store.write_pareto_csv(session.spec.names)
        if settings.method in OCP_METHODS:
            # Optimal trajectories of the Pareto designs, for `landing-opt validate RUN`.
            write_pareto_solutions(store, session.spec)
        elif settings.method in GA_METHODS:
            write_ga_solutions(store, session.spec)
    finally:
        session.close()
        executor.close()
    exact = None
    if settings.method == "ocp-nsga2" and settings.exact_front:
        exact = _exact_front(store, settings, workers, scheduler, progress, plots)
    if plots:
        plot_run(store, session.spec.names, settings.normalization, exact=exact)
    # run_summary measures the run against RUN/exact when it is there
    summary = replace(run_summary(store), evaluations_new=session.new).to_json()
    (store.folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _exact_front(
    store: RunStore,
    settings: RunSettings,
    workers: int | None,
    scheduler: str | None,
    progress: bool,
    plots: bool,
) -> list[EvalRecord]:
    """Compute (or finish) the exact front of the run's problem in ``RUN/exact``; its
    evaluations (drawn beside the run's front)."""
    folder = store.folder / "exact"
    exact_settings = replace(settings, method="exact")
    if (folder / "settings.json").exists():
        ex_store = RunStore.open(folder)
    else:
        ex_store = RunStore.create(folder, exact_settings.to_dict(), "")
    try:
        _execute(ex_store, exact_settings, workers, scheduler, progress, plots)
        return ex_store.records()
    finally:
        ex_store.close()


def run_study(
    scenario,
    method: str,
    out: str | Path,
    workers: int | None = None,  # noqa: ANN001
    scheduler: str | None = None,
    progress: bool = False,
    plots: bool = True,
    **overrides: Any,
) -> dict[str, Any]:
    """Start a run of ``method`` on ``scenario`` in the new folder ``out``; its summary.

    Everything is checked before the folder is made: the settings, ``workers`` and
    ``scheduler``, the scenario's files (:meth:`~ocp.scenario.Scenario.check_inputs`).
    """
    settings = make_settings(scenario, method, **overrides)
    check_executor(workers, scheduler)
    scenario.check_inputs()
    text = Path(scenario.source).read_text() if scenario.source else ""
    RunStore.check_new(out)
    executor = _connect(settings, scheduler)
    try:
        store = RunStore.create(out, settings.to_dict(), text)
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
) -> dict[str, Any]:
    """Continue the run in ``run_dir`` without redoing finished evaluations."""
    check_executor(workers, scheduler)
    settings = load_settings(run_dir)
    try:  # the saved scenario, as the evaluations will read it
        problem_spec(settings).scenario().check_inputs()
    except ConfigError as exc:
        raise StoreError(f"{Path(run_dir) / 'settings.json'}: saved scenario: {exc}") from None
    executor = _connect(settings, scheduler)
    try:
        store = RunStore.open(run_dir)
    except BaseException:
        if executor is not None:
            executor.close()
        raise
    try:
        return _execute(store, settings, workers, scheduler, progress, plots, executor)
    finally:
        store.close()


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
        Evaluations done by this session (0 when only read).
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
        Utopia and nadir of the anchors (:class:`moo.anchors.Anchors`), when the run has
        them.
    exact_run_dir, igd_to_exact, dominating_exact
        With the exact front (``ocp-nsga2`` with ``exact_front``): its run folder, the
        IGD of this run's evaluations to it (:func:`moo.exact.front_gap`) and the keys of
        the evaluations dominating it.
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
    if s.method == "ocp-nsga2" and (exact_dir / "settings.json").exists():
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
