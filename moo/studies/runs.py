"""Orchestration of a multiobjective run: settings, the resumable evaluation session, the
ask-and-tell NSGA-II loop, and the dispatch of the five methods.

Methods (the ``method`` of a run)::

    ocp-nsga2       NSGA-II over (alpha0, Ma0, theta0, delta_e0, w), OCP in the loop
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

import importlib.util
import json
import math
import numbers
import sys
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.baseline import run_kriging
from moo.metrics import Normalization, hypervolume, hypervolume_2d, pareto_mask
from moo.parallel import Executor, SerialExecutor, make_executor
from moo.plots import plot_run
from moo.problems import FAILED_F, EvalTask, ProblemSpec, constraint_violation, pymoo_problem
from moo.store import EvalRecord, RunStore, StoreError
from moo.studies.pareto_solutions import OCP_METHODS, write_pareto_solutions
from moo.sweep import run_sweep
from ocp.config import ConfigError, Key, key_of, parse_table, schema_of, tunable, tunable_tuple
from ocp.landing.config import ocp_config
from ocp.landing.design import DesignBox, design_box_from_config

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
]

METHODS = ("ocp-nsga2", "eps-sweep", "weighted-sweep", "ga-baseline", "ga-kriging")


@dataclass(frozen=True)
class RunSettings:
    """Settings of one run (saved as ``settings.json``; CLI options override ``[moo]``).

    Budgets: the GA methods run ``generations`` generations of ``pop`` (``evaluations``,
    when non-zero, sets ``generations = ceil(evaluations / pop)``); ``ga-kriging`` spends
    ``kriging_initial`` LHS samples and then ``kriging_infill`` per round up to
    ``evaluations`` (or ``generations`` rounds); the sweeps evaluate ``evaluations`` (or
    ``sweep_points``) points.

    The tunables are the keys of the scenario's ``[moo]`` table (``w_bounds`` is
    ``w_min``/``w_max``, ``hv`` is ``hv_J_min``/``hv_J_max``/``hv_acc_max``); the field
    names and order are those of ``settings.json``.
    """

    method: str
    seed: int = tunable(0, "-", 0, 2**31 - 1, doc="seed of NSGA-II and of the samplings")
    pop: int = tunable(16, "-", 4, 10000, doc="population size")
    generations: int = tunable(6, "-", 1, 10000, doc="generations (rounds for ga-kriging)")
    evaluations: int = tunable(0, "-", 0, 10**7, doc="budget; 0 = from pop x generations")
    wind_scale: float = 1.0
    w_bounds: tuple[float, float] = tunable_tuple(
        w_min=Key(0.0, "-", 0.0, 1.0, doc="lower bound of the weight w of J"),
        w_max=Key(1.0, "-", 0.0, 1.0, doc="upper bound of the weight w of J"),
    )
    box_lower: tuple[float, ...] = ()
    box_upper: tuple[float, ...] = ()
    kriging_initial: int = tunable(0, "-", 0, 100000, doc="LHS samples; 0 = pop")
    kriging_infill: int = tunable(0, "-", 0, 100000, doc="samples per round; 0 = pop/2")
    kriging_generations: int = tunable(30, "-", 1, 10000, doc="inner NSGA-II on EI")
    kriging_log_J: bool = tunable(True, doc="Kriging model of log10 J instead of J")
    sweep_points: int = tunable(12, "-", 3, 10000, doc="points of the sweeps")
    hv: tuple[float, float, float] = tunable_tuple(
        hv_J_min=Key(1e-4, "-", 1e-12, 1e15, doc="J mapped to 0 (log scale)"),
        hv_J_max=Key(1e8, "-", 1e-12, 1e15, doc="J of the reference point"),
        hv_acc_max=Key(10.0, "m/s^2", 1e-6, 1e4, doc="acc_max of the reference point"),
    )
    scenario_source: str = ""
    scenario_doc: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method {self.method!r} unknown; allowed {', '.join(METHODS)}")
        if self.pop < 4:
            raise ValueError(f"pop = {self.pop} must be at least 4")

    @property
    def normalization(self) -> Normalization:
        return Normalization(*self.hv)

    @property
    def box(self) -> DesignBox:
        return DesignBox(tuple(self.box_lower), tuple(self.box_upper))  # type: ignore[arg-type]

    @property
    def n_generations(self) -> int:
        if self.evaluations:
            return max(1, math.ceil(self.evaluations / self.pop))
        return self.generations

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RunSettings:
        d = dict(d)
        for k in ("w_bounds", "box_lower", "box_upper", "hv"):
            d[k] = tuple(d[k])
        return cls(**d)


def moo_config(scenario) -> dict[str, Any]:  # noqa: ANN001
    """Parse the scenario's ``[moo]`` table (defaults when absent)."""
    m = parse_table(scenario.raw.get("moo"), schema_of(RunSettings), "moo")
    if m["w_min"] > m["w_max"]:
        raise ConfigError(
            f"moo.w_min: must not exceed moo.w_max (w_min = {m['w_min']:g}, w_max = {m['w_max']:g})"
        )
    if m["hv_J_min"] >= m["hv_J_max"]:
        raise ConfigError(
            f"moo.hv_J_min: must be below moo.hv_J_max (hv_J_min = {m['hv_J_min']:g}, "
            f"hv_J_max = {m['hv_J_max']:g})"
        )
    return m


def check_tables(scenario) -> None:  # noqa: ANN001
    """Parse the ``[ocp]``, ``[solver]``, ``[design]`` and ``[moo]`` tables (left by
    :func:`ocp.scenario.scenario_from_dict` to their users): a bad key is reported by every
    command, at once (:class:`ConfigError`, one line)."""
    ocp_config(scenario)
    design_box_from_config(scenario.raw.get("design"))
    moo_config(scenario)


#: The run settings a command-line option may override, checked against their ``[moo]`` keys.
_OVERRIDDEN = ("pop", "generations", "evaluations", "seed")


def check_executor(workers: int | None, scheduler: str | None) -> None:
    """Refuse ``--workers`` below 1 and ``--scheduler`` without ``dask.distributed``, before
    a run folder is made.

    Raises
    ------
    ConfigError
        One line naming the option, the value and the allowed range.
    """
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1
    ):
        raise ConfigError(f"--workers: value {workers!r} out of range; allowed an integer >= 1")
    if scheduler and importlib.util.find_spec("distributed") is None:
        raise ConfigError("--scheduler: needs dask.distributed: pip install 'landing-opt[dask]'")


def load_settings(run_dir: str | Path) -> RunSettings:
    """The settings of the run folder ``run_dir``, checked without writing anything: a
    foreign folder or a hand-edited or corrupted ``settings.json`` is refused in one line
    (:class:`~moo.store.StoreError`) before any work."""
    folder = Path(run_dir)
    return _parse_settings(RunStore.check(folder), folder / "settings.json")


def _parse_settings(raw: Mapping[str, Any], where: Path) -> RunSettings:
    """:meth:`RunSettings.from_dict` of a saved ``settings.json`` (``where``), checked."""
    missing = [f.name for f in fields(RunSettings) if f.name not in raw]
    if missing:
        raise StoreError(f"{where}: corrupted run settings (no {missing[0]!r})")
    try:
        for f in fields(RunSettings):
            spec = key_of(f)
            if spec is not None:
                spec.parse(raw[f.name], f.name)
        settings = RunSettings.from_dict(raw)
        for name, n in (("w_bounds", 2), ("hv", 3), ("box_lower", 4), ("box_upper", 4)):
            v = getattr(settings, name)
            if len(v) != n or not all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in v
            ):
                raise ValueError(f"{name} = {list(v)!r}: expected {n} finite numbers")
        settings.box  # noqa: B018 - checks lower < upper
        ws = settings.wind_scale
        if isinstance(ws, bool) or not isinstance(ws, int | float) or not 0 <= ws < math.inf:
            raise ValueError(f"wind_scale = {ws!r}: expected a finite number >= 0")
        if not (
            isinstance(settings.scenario_doc, Mapping | None)
            and isinstance(settings.scenario_source, str)
        ):
            raise ValueError("scenario_doc / scenario_source: expected a table and a path")
    except KeyError as exc:
        raise StoreError(f"{where}: corrupted run settings (no {exc})") from None
    except (TypeError, ValueError) as exc:
        raise StoreError(f"{where}: corrupted run settings ({exc})") from None
    return settings


def make_settings(scenario, method: str, **overrides: Any) -> RunSettings:  # noqa: ANN001
    """Run settings from the scenario's ``[moo]``/``[design]`` tables and CLI overrides
    (``None`` values are ignored)."""
    m = moo_config(scenario)
    box = design_box_from_config(scenario.raw.get("design"))
    o = {k: v for k, v in overrides.items() if v is not None}
    schema = schema_of(RunSettings)
    for k in _OVERRIDDEN:
        if k in o:
            o[k] = schema[k].parse(o[k], f"--{k}")
    pop = int(o.get("pop", m["pop"]))
    return RunSettings(
        method=method,
        seed=int(o.get("seed", m["seed"])),
        pop=pop,
        generations=int(o.get("generations", m["generations"])),
        evaluations=int(o.get("evaluations", m["evaluations"])),
        wind_scale=float(o.get("wind_scale", 1.0)),
        w_bounds=(m["w_min"], m["w_max"]),
        box_lower=tuple(box.lower),
        box_upper=tuple(box.upper),
        kriging_initial=m["kriging_initial"] or pop,
        kriging_infill=m["kriging_infill"] or max(2, pop // 2),
        kriging_generations=m["kriging_generations"],
        kriging_log_J=m["kriging_log_J"],
        sweep_points=m["sweep_points"],
        hv=(m["hv_J_min"], m["hv_J_max"], m["hv_acc_max"]),
        scenario_source=scenario.source,
        scenario_doc=dict(scenario.raw),
    )


def problem_spec(settings: RunSettings) -> ProblemSpec:
    """The evaluation problem of a run."""
    kind = "fixed-control" if settings.method.startswith("ga-") else "ocp"
    return ProblemSpec(
        kind,
        settings.scenario_doc or {},
        settings.scenario_source,
        settings.box,
        settings.w_bounds,
        settings.wind_scale,
    )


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
        self._F = [r.objectives for r in store.records() if r.success]
        self._bar = None
        if progress:
            from tqdm import tqdm

            done, _ = store.count()
            self._bar = tqdm(
                total=total,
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
        for t in tasks:
            rec = self.store.check_design(t.key, t.x)
            if rec is None:
                todo.append(t)
            else:
                out[t.key] = rec
        for res in (executor or self.executor).run(self.spec, todo):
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
                )
            )
            out[rec.key] = rec
            self.new += 1
            if rec.success:
                self._F.append(rec.objectives)
            if self._bar is not None:
                self._bar.update(1)
                self._postfix()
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
    """NSGA-II by ask-and-tell over the session's problem (ocp-nsga2, ga-baseline)."""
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
        recs = session.evaluate(tasks)
        F = np.array([r.objectives if r.success else FAILED_F for r in recs], dtype=float)
        G = np.array([[constraint_violation(r.success, r.extra)] for r in recs])
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
        algo.tell(infills=pop)


def _run_method(session: Session) -> None:
    m = session.settings.method
    if m in ("ocp-nsga2", "ga-baseline"):
        run_ga(session)
    elif m == "ga-kriging":
        run_kriging(session)
    else:
        run_sweep(session, "epsilon" if m == "eps-sweep" else "weighted")


def _expected_total(s: RunSettings) -> int:
    if s.method in ("eps-sweep", "weighted-sweep"):
        return s.evaluations or s.sweep_points
    if s.method == "ga-kriging":
        return s.evaluations or s.kriging_initial + s.generations * s.kriging_infill
    return s.n_generations * s.pop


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
        if plots:
            plot_run(store, session.spec.names, settings.normalization)
    finally:
        session.close()
        executor.close()
    summary = replace(run_summary(store), evaluations_new=session.new).to_json()
    (store.folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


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
    """

    run_dir: str
    method: str
    evaluations_total: int
    evaluations_new: int
    failed: int
    n_pareto: int
    hypervolume: float
    wall_s: float

    def to_json(self) -> dict[str, Any]:
        """The summary as a JSON object (keys in field order)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def run_summary(store: RunStore) -> RunSummary:
    """The machine-readable summary of a run folder."""
    s = _parse_settings(store.settings, store.folder / "settings.json")
    recs = store.records()
    F = np.array([r.objectives for r in recs if r.success]).reshape(-1, 2)
    done, failed = store.count()
    return RunSummary(
        run_dir=str(store.folder),
        method=s.method,
        evaluations_total=done,
        evaluations_new=0,
        failed=failed,
        n_pareto=int(pareto_mask(F).sum()) if F.size else 0,
        hypervolume=hypervolume(F, s.normalization) if F.size else 0.0,
        wall_s=store.wall_s() if not store.finished else float(store.get_meta("wall_s")),
    )


def run_status(run_dir: str | Path) -> dict[str, Any]:
    """``{"run_dir", "method", "evaluations_done", "failed", "finished"}`` of a run."""
    method = load_settings(run_dir).method
    store = RunStore.open(run_dir)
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
        store._con.close()  # read-only: do not add this session's time


def with_method(settings: RunSettings, method: str) -> RunSettings:
    """The same settings for another method (used by ``compare``)."""
    return replace(settings, method=method)
