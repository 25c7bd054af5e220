"""The units of work of the survivability atlas (:mod:`moo.studies.atlas`): what a worker
needs (:class:`AtlasSpec`), one continuation line of the grid (:class:`AtlasTask`), each
point's result (:class:`AtlasPoint`) and the worker function :func:`solve_line`.

A task is a whole line of the grid along its first parameter (e.g. KW from weak to
strong at one (X1, XL)): the worker solves its points in order, each warm-started from
the last one solved (a warm solve that fails, or has not converged in ``WARM_MAX_ITER``
iterations, is retried once from the default guess), so a
task's results never depend on which worker ran it or on what ran before.  Workers build
the landing OCP with the gridded wind parameters as NLP parameters once per process
(:func:`ocp.landing.recipe.build_landing_ocp` ``wind_params``, :func:`moo.runtime.context`)
and keep it; tasks stream
through the executors of :mod:`moo.runtime.executors` (no barrier between lines).  With
``AtlasSpec.boundary`` a line ends with the boundary NLP (:mod:`ocp.landing.boundary`):
the largest feasible value of the first parameter at the line's other values, started
from the line's last (strongest) feasible grid point.  With ``AtlasSpec.stop_at_infeasible``
a line stops at its first point without an approach (after both attempts); the stronger
points are recorded unsolved with the status ``SKIPPED`` (an inference: feasibility is
taken as monotone along the first parameter, which holds for a burst's strength).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from moo.runtime import Spec, context, unit_of_work
from ocp.config import schema_of
from ocp.landing.boundary import BoundaryNLP
from ocp.landing.objective import Objective
from ocp.landing.recipe import LandingSetup, build_landing_ocp
from ocp.landing.solution import make_solution
from ocp.landing.warm_start import WARM_MAX_ITER, solve_warm_or_cold
from ocp.model.landing_model import landing_envelope
from ocp.scenario import Scenario, scenario_from_dict

__all__ = [
    "AtlasLine",
    "AtlasPoint",
    "AtlasSpec",
    "AtlasTask",
    "PROVEN_INFEASIBLE",
    "VERDICTS",
    "parse_objective",
    "solve_line",
]


#: The atlas's ``--objective`` (``J``, ``acc_max`` or ``eps=VALUE``) as an objective.
parse_objective = Objective.parse


@dataclass(frozen=True)
class AtlasSpec(Spec):
    """Everything a worker needs (picklable; ``key`` covers every field)."""

    scenario_doc: Mapping[str, Any]
    scenario_source: str
    grid: Mapping[str, tuple[float, ...]]
    objective: str = "J"
    boundary: bool = True
    stop_at_infeasible: bool = False

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.grid)

    def scenario(self) -> Scenario:
        return scenario_from_dict(self.scenario_doc, source=self.scenario_source)

    def values(self, index: tuple[int, ...]) -> dict[str, float]:
        return {n: float(self.grid[n][i]) for n, i in zip(self.names, index, strict=True)}


@dataclass(frozen=True)
class AtlasTask:
    """One continuation line: grid indices in solving order."""

    line: int
    indices: tuple[tuple[int, ...], ...]

    @property
    def key(self) -> str:
        return f"line{self.line:05d}"

    def failed(self, reason: str, time_s: float, extra: Mapping[str, Any]) -> AtlasLine:
        """A line that could not be solved (an error, a lost worker), with its reason."""
        return AtlasLine(self.key, self.line, reason or "failed", (), time_s, dict(extra))


@dataclass(frozen=True)
class AtlasPoint:
    """One grid point's optimum (SI units: J -, acc_max m/s^2, heights m, speeds m/s).

    ``feasible``: the solver found an approach meeting every constraint;
    ``h_min_m`` the lowest height, ``V_margin_mps`` the least airspeed above the OCP's
    lower bound, ``alpha_margin_deg`` the least angle of attack below its limit;
    ``attempts``: the starts it took (continued, from the default guess, from the
    still-air optimum).  :attr:`verdict` tells a proven infeasible point apart from a
    solver failure."""

    index: tuple[int, ...]
    values: dict[str, float]
    feasible: bool
    status: str
    iterations: int = 0
    solve_s: float = 0.0
    warm: bool = False
    J: float = math.nan
    acc_max: float = math.nan
    h_min_m: float = math.nan
    V_margin_mps: float = math.nan
    alpha_margin_deg: float = math.nan
    attempts: int = 1

    @property
    def skipped(self) -> bool:
        """Left unsolved by ``AtlasSpec.stop_at_infeasible``."""
        return self.status.startswith(SKIPPED)

    @property
    def verdict(self) -> str:
        """``"feasible"``; ``"infeasible"``: IPOPT's infeasibility detection stopped the
        last start (it converged to a point of locally minimal constraint violation);
        ``"failed"``: every start ended otherwise (iteration limit, restoration failure,
        an evaluation error), which says nothing about the point; ``"skipped"``."""
        if self.feasible:
            return "feasible"
        if self.skipped:
            return "skipped"
        return "infeasible" if self.status in PROVEN_INFEASIBLE else "failed"

    def to_json(self) -> dict[str, Any]:
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = None if isinstance(v, float) and not math.isfinite(v) else v
        out["index"] = list(self.index)
        out["verdict"] = self.verdict
        return out

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> AtlasPoint:
        kw = {k: v for k, v in d.items() if k != "verdict"}
        kw["index"] = tuple(kw["index"])
        for k in ("J", "acc_max", "h_min_m", "V_margin_mps", "alpha_margin_deg"):
            kw[k] = math.nan if kw.get(k) is None else float(kw[k])
        return cls(**kw)


@dataclass(frozen=True)
class AtlasLine:
    """A task's result: its points, or the reason it could not run (``status``)."""

    key: str
    line: int
    status: str
    points: tuple[AtlasPoint, ...] = ()
    time_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)
    boundary: dict[str, Any] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_json(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "line": self.line,
            "status": self.status,
            "time_s": self.time_s,
            "points": [p.to_json() for p in self.points],
            "boundary": self.boundary,
        }

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> AtlasLine:
        pts = tuple(AtlasPoint.from_json(p) for p in d.get("points", ()))
        return cls(
            d["key"],
            int(d["line"]),
            d["status"],
            pts,
            float(d.get("time_s", 0.0)),
            boundary=d.get("boundary"),
        )


# Status of a point left unsolved by ``AtlasSpec.stop_at_infeasible``.
SKIPPED = "Skipped_Beyond_Infeasible"
# IPOPT statuses that say the constraints cannot be met (locally), not that it gave up.
PROVEN_INFEASIBLE = frozenset({"Infeasible_Problem_Detected"})
# What a point's result says (:attr:`AtlasPoint.verdict`).
VERDICTS = ("feasible", "infeasible", "failed", "skipped")


class AtlasContext:
    """Per process and spec: the landing OCP with the gridded wind parameters, and (built
    on first use) the boundary NLP of the first gridded parameter."""

    def __init__(self, spec: AtlasSpec) -> None:
        self.spec = spec
        self.setup = build_landing_ocp(spec.scenario(), wind_params=spec.names)
        self._boundary: BoundaryNLP | None = None

    def boundary(self) -> BoundaryNLP:
        """The boundary NLP; bounds the wind model's range of the key, scale the largest
        grid value (at least 1)."""
        if self._boundary is None:
            spec, setup = self.spec, self.setup
            name = spec.names[0]
            key = schema_of(type(setup.flight.wind))[name]
            lo, hi = key.si_bounds()
            axis = np.asarray(spec.grid[name], float)
            lo = float(axis.min() - 10.0 * max(1.0, np.ptp(axis))) if lo is None else lo
            hi = float(axis.max() + 10.0 * max(1.0, np.ptp(axis))) if hi is None else hi
            scale = max(1.0, float(np.max(np.abs(axis))))
            self._boundary = BoundaryNLP(setup.ocp, name, (lo, hi), scale)
        return self._boundary


def atlas_setup(spec: AtlasSpec) -> LandingSetup:
    """The landing OCP with the gridded wind parameters, built once per process."""
    return context(spec, AtlasContext).setup


def atlas_boundary(spec: AtlasSpec) -> BoundaryNLP:
    """The boundary NLP of the first gridded parameter, built once per process."""
    return context(spec, AtlasContext).boundary()


def _line_boundary(spec: AtlasSpec, setup: LandingSetup, strongest: Any) -> dict[str, Any]:
    """The boundary NLP from the line's strongest feasible point, started from its
    continued solution and from its solution from the default guess (the landing OCP
    has local optima; each start ends at a local maximum): the larger maximum."""
    nlp = atlas_boundary(spec)
    starts = [strongest]
    cold = setup.ocp.solve(strongest.params)
    if cold.success:
        starts.append(cold)
    results = [nlp.solve(s) for s in starts]
    ok = [b for b in results if b.success]
    best = max(ok, key=lambda b: b.value) if ok else results[0]
    lo, hi = nlp.bounds
    at_bound = best.success and min(abs(best.value - lo), abs(best.value - hi)) <= 1e-6 * max(
        1.0, hi - lo
    )
    return {
        "value": best.value if best.success else None,
        "at_bound": bool(at_bound),
        "search_range": [lo, hi],
        "status": best.status,
        "iterations": sum(b.iterations for b in results),
        "solve_s": sum(b.solve_s for b in results),
        "start": setup.ocp.unpack(strongest.params).wind[spec.names[0]],
        "maxima": [b.value if b.success else None for b in results],
    }


def _point(setup: LandingSetup, index, values, res, warm: bool) -> AtlasPoint:  # noqa: ANN001
    if not res.success:
        return AtlasPoint(index, values, False, res.status, res.iterations, res.solve_s, warm)
    sol = make_solution(setup.ocp, res)
    tr, opt = sol.trajectory, setup.ocp.options
    alpha_hi = landing_envelope(setup.ocp.dyn.aircraft.limits, opt).path["alpha"][1]
    return AtlasPoint(
        index,
        values,
        True,
        res.status,
        res.iterations,
        res.solve_s,
        warm,
        float(sol.J),
        float(sol.acc_max),
        float(np.min(tr["h"])),
        float(np.min(tr["V"]) - opt.V_min),
        float(np.degrees(alpha_hi - np.max(tr["alpha"]))),
    )


def _from_still_air(
    setup: LandingSetup, objective: Objective, values: Mapping[str, float], p: np.ndarray
) -> tuple[Any, bool, tuple[int, float]]:
    """Solve ``p`` (the point ``values``) from the still-air optimum of the same problem: the
    result, whether it was a warm start, and the iterations and seconds of the still-air
    solve."""
    calm = setup.ocp.solve(setup.params(objective=objective, wind_scale=0.0, wind_values=values))
    if not calm.success:
        return setup.ocp.solve(p), False, (calm.iterations, calm.solve_s)
    return setup.ocp.solve(p, calm), True, (calm.iterations, calm.solve_s)


@unit_of_work
def solve_line(spec: AtlasSpec, task: AtlasTask) -> AtlasLine:
    """Solve a line's points in order with warm continuation (the task function); errors
    become a failed line."""
    t0 = time.perf_counter()
    setup = atlas_setup(spec)
    objective = Objective.parse(spec.objective)
    points, prev, stop = [], None, None
    for index in task.indices:
        values = spec.values(index)
        if stop is not None:  # beyond the line's first point without an approach
            points.append(AtlasPoint(index, values, False, stop))
            continue
        p = setup.params(objective=objective, wind_values=values)
        # The continuation step; lost (failed or over the warm limit): once more from the guess.
        ws = solve_warm_or_cold(setup.ocp, p, prev, WARM_MAX_ITER)
        res, warm = ws.result, ws.warm
        spent, attempts = (ws.lost_iterations, ws.lost_s), 1 + int(ws.retried)
        if not res.success and res.status not in PROVEN_INFEASIBLE:
            # another start before the point counts as without an approach: the still-air
            # optimum of the same problem, continued into the wind
            spent = (spent[0] + res.iterations, spent[1] + res.solve_s)
            res, warm, more = _from_still_air(setup, objective, values, p)
            spent, attempts = (spent[0] + more[0], spent[1] + more[1]), attempts + 1
        point = _point(setup, index, values, res, warm)  # its cost: every attempt
        it, s = point.iterations + spent[0], point.solve_s + spent[1]
        points.append(replace(point, iterations=it, solve_s=s, attempts=attempts))
        if spec.stop_at_infeasible and not res.success:
            name = spec.names[0]
            stop = f"{SKIPPED} ({name} = {values[name]:g}: {res.status})"
        if res.success:
            prev = res
    bnd = None
    if spec.boundary and prev is not None:
        bnd = _line_boundary(spec, setup, prev)
    return AtlasLine(
        task.key, task.line, "ok", tuple(points), time.perf_counter() - t0, boundary=bnd
    )
