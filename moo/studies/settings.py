"""The settings of a multiobjective run: the ``[moo]`` table, command-line overrides, and
the ``settings.json`` of a run folder (checked before anything writes)."""

from __future__ import annotations

import importlib.util
import math
import numbers
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from moo.evaluations.problems import ProblemSpec
from moo.evaluations.run_store import RunStore, StoreError
from moo.methods.registry import METHOD_REGISTRY, METHODS, method_of
from moo.metrics.fronts import Normalization
from moo.runtime import StampError, check_stamp
from ocp.config import ConfigError, Key, key_of, parse_table, schema_of, tunable, tunable_tuple
from ocp.landing.config import ocp_config
from ocp.landing.design import DesignBox, design_box_from_config
from ocp.landing.objective import FIFTH_VARIABLES

__all__ = [
    "METHODS",
    "RunSettings",
    "moo_config",
    "make_settings",
    "problem_spec",
    "check_executor",
    "check_tables",
    "load_settings",
    "with_method",
    "stamped_settings",
    "check_run_stamp",
]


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
    fifth: str = tunable(
        "w",
        choices=FIFTH_VARIABLES,
        doc="fifth NSGA-II variable: the weight w of J or the acceleration bound eps",
    )
    exact_points: int = tunable(50, "-", 3, 10000, doc="points of the exact front")
    exact_starts: int = tunable(1, "-", 1, 100, doc="starts of each end of the exact front")
    exact_front: bool = tunable(True, doc="pareto: also compute the exact front in RUN/exact")
    ga_pop: int = tunable(100, "-", 4, 100000, doc="ga-control: population size")
    ga_generations: int = tunable(100, "-", 1, 100000, doc="ga-control: generations")
    ga_knots: int = tunable(
        8, "-", 1, 200, doc="ga-control: knots per control (elevator, throttle)"
    )
    ga_encoding: str = tunable(
        "values",
        choices=("values", "increments"),
        doc="ga-control: knots as positions in the control range or as rate-limited changes",
    )
    ga_dt_s: float = tunable(0.5, "s", 0.01, 2.0, doc="step of the GA methods' batched simulation")
    max_wall_s: float = tunable(
        0.0, "s", 0.0, 1e7, doc="GA methods: stop after the generation that passes it; 0 = off"
    )
    max_cpu_s: float = tunable(
        0.0,
        "s",
        0.0,
        1e7,
        doc="GA methods and ga-kriging: stop after the generation (round) that passes this "
        "CPU time of the run's own processes; 0 = off",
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
_OVERRIDDEN = ("pop", "generations", "evaluations", "seed", "exact_starts")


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
    (:class:`~moo.evaluations.run_store.StoreError`) before any work."""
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
                if f.name in raw:
                    spec.parse(raw[f.name], f.name)
        settings = RunSettings.from_dict(raw)
        if settings.fifth not in FIFTH_VARIABLES:
            raise ValueError(f"fifth = {settings.fifth!r}: expected 'w' or 'eps'")
        if settings.ga_encoding not in ("values", "increments"):
            raise ValueError(
                f"ga_encoding = {settings.ga_encoding!r}: expected 'values' or 'increments'"
            )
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
    known = METHOD_REGISTRY.get(method)  # an unknown method: refused by RunSettings
    ga = known is not None and known.own_budget  # its own population and generations
    pop = int(o.get("pop", m["ga_pop"] if ga else m["pop"]))
    if "points" in o:  # --points: the points of a sweep or of the exact front
        o["points"] = schema["exact_points"].parse(o["points"], "--points")
    return RunSettings(
        method=method,
        seed=int(o.get("seed", m["seed"])),
        pop=pop,
        generations=int(o.get("generations", m["ga_generations"] if ga else m["generations"])),
        evaluations=int(o.get("evaluations", m["evaluations"])),
        wind_scale=float(o.get("wind_scale", 1.0)),
        w_bounds=(m["w_min"], m["w_max"]),
        box_lower=tuple(box.lower),
        box_upper=tuple(box.upper),
        kriging_initial=m["kriging_initial"] or pop,
        kriging_infill=m["kriging_infill"] or max(2, pop // 2),
        kriging_generations=m["kriging_generations"],
        kriging_log_J=m["kriging_log_J"],
        sweep_points=int(o.get("points", m["sweep_points"])),
        fifth=str(o.get("fifth", m["fifth"])),
        exact_points=int(o.get("points", m["exact_points"])),
        exact_starts=int(o.get("exact_starts", m["exact_starts"])),
        exact_front=bool(o.get("exact_front", m["exact_front"])),
        ga_pop=m["ga_pop"],
        ga_generations=m["ga_generations"],
        ga_knots=m["ga_knots"],
        ga_encoding=str(o.get("ga_encoding", m["ga_encoding"])),
        ga_dt_s=float(o.get("ga_dt_s", m["ga_dt_s"])),
        max_wall_s=float(o.get("max_wall_s", m["max_wall_s"])),
        max_cpu_s=float(o.get("max_cpu_s", m["max_cpu_s"])),
        hv=(m["hv_J_min"], m["hv_J_max"], m["hv_acc_max"]),
        scenario_source=scenario.source,
        scenario_doc=dict(scenario.raw),
    )


def problem_spec(settings: RunSettings) -> ProblemSpec:
    """The evaluation problem of a run."""
    method = method_of(settings.method)
    kind = method.kind
    return ProblemSpec(
        kind,
        settings.scenario_doc or {},
        settings.scenario_source,
        settings.box,
        settings.w_bounds,
        settings.wind_scale,
        # the exact front bounds the acceleration, its weight is 1
        fifth="eps" if method.optimizes_design else settings.fifth,  # type: ignore[arg-type]
        ga_knots=settings.ga_knots,
        ga_encoding=settings.ga_encoding,
        ga_dt_s=settings.ga_dt_s,
    )


def stamped_settings(settings: RunSettings) -> dict[str, Any]:
    """What shapes a run's evaluations, for its stamp (:func:`moo.runtime.run_stamp`):
    the run settings and the evaluation problem they give."""
    return {"run": settings, "problem": problem_spec(settings)}


def check_run_stamp(store: RunStore, settings: RunSettings) -> None:
    """Refuse (:class:`~moo.evaluations.run_store.StoreError`, one line naming the
    difference) to resume the run of ``store`` unless this version wrote it with ``settings``."""
    try:
        check_stamp(store.folder, store.stamp, stamped_settings(settings))
    except StampError as exc:
        raise StoreError(str(exc)) from None


def with_method(settings: RunSettings, method: str) -> RunSettings:
    """The same settings for another method (used by ``compare``)."""
    return replace(settings, method=method)
