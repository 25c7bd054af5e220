"""The units of work of the guidance Monte Carlo (:mod:`moo.studies.guidance`): the
methods, what a worker needs (:class:`GuidanceSpec`), one flight to fly
(:class:`FlightTask`) and how it ended (:class:`FlightRecord`), the worker's task
function :func:`fly_task`, and the per-method statistics of the records.

Workers rebuild the draw from ``(seed, index)`` (:func:`ocp.guidance.draws.microburst_draw`,
its own generator), build the aircraft, the trimmed start and (for ``nmpc``) the NLP
once per process (:func:`moo.runtime.context`), and return a :class:`FlightRecord`; a
flight that raises is recorded as failed with the reason (:meth:`FlightTask.failed`
through :func:`moo.runtime.failed_result`, also what the executors record for a lost
worker).  Results never depend on which worker flew what.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from moo.runtime import Spec, context, unit_of_work
from ocp.config import ConfigError
from ocp.guidance.draws import MicroburstDraw, MicroburstPrior, microburst_draw
from ocp.guidance.flight import (
    ApproachStart,
    Flight,
    approach_start,
    flight_objectives,
    fly_law,
    fly_plan,
)
from ocp.guidance.nmpc import NMPC, NMPCSettings, fly_nmpc
from ocp.guidance.robust import robust_plan_for_draws
from ocp.guidance.sensing import SensingModel, SensorDraw
from ocp.guidance.statistics import paired_comparison, summarize
from ocp.landing.recipe import build_landing_ocp
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.trajectory import Trajectory
from ocp.scenario import Scenario, scenario_from_dict

__all__ = [
    "GUIDANCE_METHODS",
    "GuidanceMethod",
    "METHODS",
    "PLAN_METHODS",
    "REFERENCE_METHOD",
    "guidance_method",
    "make_plans",
    "FLIGHTS_FILE",
    "FlightRecord",
    "FlightTask",
    "GuidanceSpec",
    "PlanArrays",
    "flight_key",
    "fly_task",
    "parse_methods",
    "summarize_records",
]


@dataclass(frozen=True)
class GuidanceMethod:
    """One method of the comparison: its name, how one flight is flown
    (``fly(context, wind, sensors)``) and, for a method that flies a plan made before the
    flights, how that plan is made (``plan(scenario)``: solved once per run, in the study's
    process, and stored in ``plans.npz``)."""

    name: str
    fly: Callable[[FlightContext, Any, SensorDraw | None], Flight]
    description: str
    plan: Callable[[Scenario], PlanArrays] | None = None

    @property
    def needs_plan(self) -> bool:
        return self.plan is not None


def _nominal_optimum(scenario: Scenario) -> PlanArrays:
    sol = build_landing_ocp(scenario).solve()
    if not sol.success:
        raise ValueError(f"open-loop-optimal: the nominal optimum failed ({sol.status})")
    return PlanArrays.of(sol.trajectory)


def _robust_plan(scenario: Scenario) -> PlanArrays:
    rp = robust_plan_for_draws(scenario)
    if not rp.success:
        raise ValueError(f"robust-plan: the multi-scenario OCP failed ({rp.status})")
    return PlanArrays.of(rp.trajectory)


def _classic(name: str) -> Callable[[FlightContext, Any, SensorDraw | None], Flight]:
    def fly(ctx: FlightContext, wind: Any, sensors: SensorDraw | None) -> Flight:
        return fly_law(name, ctx.start, wind, margin_s=ctx.spec.margin_s, sensors=sensors)

    return fly


def _planned(name: str) -> Callable[[FlightContext, Any, SensorDraw | None], Flight]:
    def fly(ctx: FlightContext, wind: Any, sensors: SensorDraw | None) -> Flight:
        if name not in ctx.plans:
            raise ValueError(f"no plan for {name!r} in this run")
        return fly_plan(
            ctx.plans[name], ctx.start, wind, margin_s=ctx.spec.margin_s, sensors=sensors
        )

    return fly


def _fly_nmpc(ctx: FlightContext, wind: Any, sensors: SensorDraw | None) -> Flight:
    return fly_nmpc(
        ctx.nmpc(),
        ctx.start,
        wind,
        margin_s=ctx.spec.margin_s,
        sensors=sensors,
        latency=ctx.spec.nmpc_latency,
    )


#: The classic laws (:data:`ocp.guidance.laws.CLASSIC_LAWS`) in the order of the reports.
_CLASSIC_DESCRIPTIONS = {
    "constant-pitch": "escape at a constant pitch attitude once the windshear is detected",
    "max-alpha": "escape at the stick-shaker angle of attack once detected",
    "altitude-guidance": "glide-path tracking on pitch, airspeed on throttle",
    "ground-speed": "glide-path tracking, throttle on ground speed (energy reserve)",
    "no-reaction": "trimmed controls held",
}
#: The methods of the comparison, in the order of the reports; the first is the one the
#: others are paired against.
GUIDANCE_METHODS: tuple[GuidanceMethod, ...] = (
    GuidanceMethod("nmpc", _fly_nmpc, "receding-horizon NLP on the estimated wind"),
    GuidanceMethod(
        "open-loop-optimal",
        _planned("open-loop-optimal"),
        "the landing optimum of the scenario's nominal wind, tracked with alpha protection",
        plan=_nominal_optimum,
    ),
    GuidanceMethod(
        "robust-plan",
        _planned("robust-plan"),
        "one plan optimized over several microbursts, tracked with alpha protection",
        plan=_robust_plan,
    ),
    *(GuidanceMethod(n, _classic(n), d) for n, d in _CLASSIC_DESCRIPTIONS.items()),
)
METHODS = tuple(m.name for m in GUIDANCE_METHODS)
#: The method every other one is compared with on the same draws.
REFERENCE_METHOD = GUIDANCE_METHODS[0].name
#: The methods that fly a plan made before the flights.
PLAN_METHODS = tuple(m.name for m in GUIDANCE_METHODS if m.needs_plan)
_BY_NAME = {m.name: m for m in GUIDANCE_METHODS}


def guidance_method(name: str) -> GuidanceMethod:
    """The method called ``name``; an unknown name is a ``ValueError`` naming the allowed."""
    if name not in _BY_NAME:
        raise ValueError(f"unknown method {name!r}; allowed {', '.join(METHODS)}")
    return _BY_NAME[name]


def make_plans(scenario: Scenario, methods: Sequence[str]) -> dict[str, PlanArrays]:
    """The plans of the plan methods among ``methods`` (made in this process, once per
    run)."""
    plans: dict[str, PlanArrays] = {}
    for name in methods:
        plan = guidance_method(name).plan
        if plan is not None:
            plans[name] = plan(scenario)
    return plans


#: The flight records of a run folder, one JSON line each.
FLIGHTS_FILE = "flights.jsonl"


def parse_methods(text: str | Sequence[str] | None) -> tuple[str, ...]:
    """``"nmpc,ground-speed"`` (or a sequence) as method names in :data:`METHODS` order;
    ``None`` or ``"all"``: all eight.  Unknown or no names: ``ConfigError`` naming them."""
    if text is None or text == "all":
        return METHODS
    names = [n.strip() for n in (text.split(",") if isinstance(text, str) else text)]
    names = [n for n in names if n]
    if not names:
        raise ConfigError(f"--methods {text!r}: no method given; allowed {', '.join(METHODS)}")
    unknown = [n for n in names if n not in METHODS]
    if unknown:
        raise ConfigError(
            f"--methods: unknown method {', '.join(map(repr, unknown))}; allowed "
            f"{', '.join(METHODS)}"
        )
    return tuple(m for m in METHODS if m in names)


# ---------------------------------------------------------------------------- the tasks
@dataclass(frozen=True)
class PlanArrays:
    """A plan's trajectory as plain arrays (picklable, storable in ``plans.npz``)."""

    t: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    outputs: np.ndarray
    label: str

    @classmethod
    def of(cls, traj: Trajectory) -> PlanArrays:
        return cls(np.asarray(traj.t), traj.states, traj.controls, traj.outputs, str(traj.label))

    def trajectory(self) -> Trajectory:
        return Trajectory(self.t, self.states, self.controls, self.outputs, self.label)


@dataclass(frozen=True)
class GuidanceSpec(Spec):
    """What a worker needs to fly any task of a run (picklable; ``key`` covers every
    field, the plans' arrays included)."""

    scenario_doc: Mapping[str, Any]
    scenario_source: str
    seed: int
    prior: MicroburstPrior = field(default_factory=MicroburstPrior)
    nmpc: NMPCSettings = field(default_factory=NMPCSettings)
    plans: Mapping[str, PlanArrays] = field(default_factory=dict)
    margin_s: float = 15.0
    sensing: SensingModel = field(default_factory=SensingModel)
    nmpc_latency: bool = True

    @property
    def ideal_sensors(self) -> bool:
        """Perfect air data in smooth air, the NMPC's plans applied at once."""
        return self.sensing == SensingModel.ideal_sensors() and not self.nmpc_latency

    def scenario(self) -> Scenario:
        return scenario_from_dict(self.scenario_doc, source=self.scenario_source)


@dataclass(frozen=True)
class FlightTask:
    """One flight: draw ``draw`` (0-based) flown by ``method``."""

    draw: int
    method: str

    @property
    def key(self) -> str:
        return flight_key(self.draw, self.method)

    def failed(self, reason: str, time_s: float, extra: Mapping[str, Any]) -> FlightRecord:
        """A flight that could not be flown, with its reason (``extra`` is not kept)."""
        return FlightRecord(self.key, self.draw, self.method, reason or "failed", time_s=time_s)


def flight_key(draw: int, method: str) -> str:
    return f"{draw:05d}/{method}"


@dataclass(frozen=True)
class FlightRecord:
    """How one flight ended (one line of ``flights.jsonl``).

    ``status`` is ``"ok"`` for a flight flown to its end (crashed or not), else the
    reason it could not be flown (an error, a lost worker).  ``J`` and ``acc_max``
    (m/s^2) are over the whole approach to the threshold (:func:`flight_objectives`);
    heights in m, speeds in m/s; a crashed flight's J and acc_max are those up to the crash (the
    statistics count a crash as infinitely bad).  ``nmpc``: the NMPC law's ``solve_ms``
    (every solve), ``fallbacks``, ``late``, ``iterations_median``; ``triggered_at_s``: a
    classic law's windshear detection time."""

    key: str
    draw: int
    method: str
    status: str
    crashed: bool = False
    crash_reason: str = ""
    stabilized: bool = False
    reached_threshold: bool = False
    h_margin_m: float = math.nan
    h_contact_min_m: float = math.nan
    h_cg_min_m: float = math.nan
    threshold_h_m: float = math.nan
    threshold_V_mps: float = math.nan
    J: float = math.nan
    acc_max: float = math.nan
    time_s: float = 0.0
    triggered_at_s: float | None = None
    nmpc: dict[str, Any] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_json(self) -> dict[str, Any]:
        return {f.name: _finite_or_none(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> FlightRecord:
        names = {f.name for f in fields(cls)}
        kw = {k: v for k, v in d.items() if k in names}
        for k in _FLOAT_FIELDS:
            kw[k] = math.nan if kw.get(k) is None else float(kw[k])
        return cls(**kw)


_FLOAT_FIELDS = (
    "h_margin_m",
    "h_contact_min_m",
    "h_cg_min_m",
    "threshold_h_m",
    "threshold_V_mps",
    "J",
    "acc_max",
)


def _finite_or_none(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


# ---------------------------------------------------------------------------- the worker
class FlightContext:
    """Per process and spec: the scenario's aircraft, the trimmed start, the plans and
    (built on first use) the NMPC."""

    def __init__(self, spec: GuidanceSpec) -> None:
        self.spec = spec
        self.scenario = spec.scenario()
        self.aircraft = self.scenario.aircraft()
        self.start: ApproachStart = approach_start(
            self.scenario.approach, LongitudinalDynamics(self.aircraft)
        )
        self.plans = {k: v.trajectory() for k, v in spec.plans.items()}
        self._nmpc: NMPC | None = None

    def nmpc(self) -> NMPC:
        if self._nmpc is None:
            self._nmpc = NMPC(self.aircraft, self.start.reference, self.spec.nmpc)
        return self._nmpc

    def draw(self, index: int) -> MicroburstDraw:
        ap = self.scenario.approach
        return microburst_draw(
            index, self.spec.seed, ap.x0, self.start.x_threshold_m, self.spec.prior
        )

    def sensors(self, index: int) -> SensorDraw:
        """The sensors and turbulence of draw ``index`` (the same for every method)."""
        return self.spec.sensing.draw(self.spec.seed, index)

    def fly(self, method: str, wind: Any, sensors: SensorDraw | None = None) -> Flight:
        """Fly the method named ``method`` (:data:`GUIDANCE_METHODS`) through ``wind``."""
        return guidance_method(method).fly(self, wind, sensors)


def flight_context(spec: GuidanceSpec) -> FlightContext:
    """The flight context of ``spec`` for this process, built on first use only."""
    return context(spec, FlightContext)


def record_of(task: FlightTask, flight: Flight, ctx: FlightContext, time_s: float) -> FlightRecord:
    """The record of a flown flight."""
    o, sc = flight.outcome, ctx.scenario
    ob = flight_objectives(flight.trajectory, ctx.start, o, sc.objective)
    law = flight.law
    nmpc = None
    if hasattr(law, "solve_ms"):
        nmpc = {
            "solve_ms": [round(float(v), 3) for v in law.solve_ms],
            "fallbacks": int(law.fallbacks),
            "late": int(law.late),
            "iterations_median": float(np.median(law.iterations)) if law.iterations else 0.0,
        }
    trig = getattr(law, "triggered_at_s", None)
    return FlightRecord(
        task.key,
        task.draw,
        task.method,
        "ok",
        crashed=bool(o.crashed),
        crash_reason=o.crash_reason,
        stabilized=bool(o.stabilized),
        reached_threshold=bool(o.reached_threshold),
        h_margin_m=float(o.h_margin_m),
        h_contact_min_m=float(o.h_contact_min_m),
        h_cg_min_m=float(o.h_cg_min_m),
        threshold_h_m=float(o.threshold["h_m"]),
        threshold_V_mps=float(o.threshold["V_mps"]),
        J=float(ob.J),
        acc_max=float(ob.acc_max),
        time_s=time_s,
        triggered_at_s=None if trig is None else float(trig),
        nmpc=nmpc,
    )


@unit_of_work
def fly_task(spec: GuidanceSpec, task: FlightTask) -> FlightRecord:
    """Fly one task (the executors' task function); errors become failed records."""
    t0 = time.perf_counter()
    ctx = flight_context(spec)
    wind = ctx.draw(task.draw).wind()
    flight = ctx.fly(task.method, wind, ctx.sensors(task.draw))
    return record_of(task, flight, ctx, time.perf_counter() - t0)


# ---------------------------------------------------------------------------- statistics
def summarize_records(
    records: Iterable[FlightRecord], methods: Sequence[str], draws: int
) -> dict[str, Any]:
    """Per method, over the draws ``0 .. draws-1`` flown: ``p_crash`` (bootstrap, Wilson
    and exact Clopper-Pearson intervals), ``paired_vs_nmpc`` (every other method against
    the NMPC on the draws both flew: :func:`~ocp.guidance.statistics.paired_comparison`),
    ``p_stabilized``, ``J_median``, ``acc_max_median`` (a crash
    counts as infinitely bad: ``null`` when at least half crashed), ``h_margin_p5_m``,
    ``flights``, ``failed``; NMPC solve times over all its solves; the draws that crashed
    every method flown on them (``lethal_draws``)."""
    by_method: dict[str, list[FlightRecord]] = {m: [] for m in methods}
    failed: dict[str, int] = {m: 0 for m in methods}
    for r in records:
        if r.method in by_method and r.draw < draws:
            if r.ok:
                by_method[r.method].append(r)
            else:
                failed[r.method] += 1
    out: dict[str, Any] = {}
    for m in methods:
        rs = sorted(by_method[m], key=lambda r: r.draw)
        if not rs:
            out[m] = {"flights": 0, "failed": failed[m]}
            continue
        s = summarize(rs, J=[r.J for r in rs], acc_max=[r.acc_max for r in rs])
        s = {k: _finite_or_none(v) for k, v in s.items()}
        s["flights"] = s.pop("draws")
        s["failed"] = failed[m]
        out[m] = s
    ref = {r.draw: r for r in by_method.get(REFERENCE_METHOD, [])}
    for m in methods:
        if m == REFERENCE_METHOD or not ref or not by_method[m]:
            continue
        pairs = [(ref[r.draw], r) for r in by_method[m] if r.draw in ref]
        if pairs:
            out[m]["paired_vs_nmpc"] = paired_comparison(
                [a.crashed for a, _ in pairs],
                [b.crashed for _, b in pairs],
                [a.J for a, _ in pairs],
                [b.J for _, b in pairs],
            )
    solves = [v for r in by_method.get("nmpc", []) for v in (r.nmpc or {}).get("solve_ms", [])]
    ms = np.asarray(solves, float)
    nmpc_ms = (
        {
            "median": float(np.median(ms)),
            "p95": float(np.percentile(ms, 95)),
            "max": float(ms.max()),
            "solves": int(ms.size),
        }
        if ms.size
        else {"median": None, "p95": None, "max": None, "solves": 0}
    )
    fallbacks = sum(int((r.nmpc or {}).get("fallbacks", 0)) for r in by_method.get("nmpc", []))
    late = sum(int((r.nmpc or {}).get("late", 0)) for r in by_method.get("nmpc", []))
    crashed: dict[int, list[bool]] = {}
    for m in methods:
        for r in by_method[m]:
            crashed.setdefault(r.draw, []).append(r.crashed)
    lethal = sorted(d for d, c in crashed.items() if len(c) == len(methods) and all(c))
    return {
        "methods": out,
        "nmpc_solve_ms": nmpc_ms,
        "nmpc_fallbacks": fallbacks,
        "nmpc_late": late,
        "lethal_draws": lethal,
    }
