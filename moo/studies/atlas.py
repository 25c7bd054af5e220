"""``landing-opt atlas``: the landing OCP over a grid of microburst parameters, on the
project's executors, resumable; the survivability boundary from the grid.

A run folder holds ``atlas.json`` (scenario, grid, objective), ``lines.jsonl`` (one
line of JSON per solved continuation line, appended and flushed as each ends; a torn
last line is cut on resume and that line solved again), ``summary.json`` (the
``--json`` object) and ``atlas.png`` (contour maps, :mod:`moo.figures.atlas`).  Each point
records whether a feasible approach exists (the solver's status), its optimal J and
acc_max for the chosen objective, and its altitude, airspeed and angle-of-attack
margins.  The boundary: for each combination of the other parameters, the largest value
of the first (continuation) parameter with a feasible approach, computed directly by the
boundary NLP (:mod:`ocp.landing.boundary`, from the line's strongest feasible grid
point) and given beside the grid's value (``{"X1_m", "XL_m", "KW_max_mps",
"KW_max_grid_mps", "status"}`` for a KW/X1/XL grid); without the NLP
(``with_boundary=False``) the grid's value; ``null`` where there is none.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from moo.evaluations.atlas import (
    VERDICTS,
    AtlasLine,
    AtlasPoint,
    AtlasSpec,
    AtlasTask,
    solve_line,
)
from moo.figures.atlas import plot_atlas
from moo.runtime import RecordLog, check_stamp, check_version, run_stamp
from moo.runtime.executors import make_executor
from moo.studies.wind_grid import WindGrid, parse_grid
from ocp.config import ConfigError
from ocp.landing.objective import Objective
from ocp.scenario import Scenario, scenario_from_dict

__all__ = ["AtlasResult", "boundary", "run_atlas"]

RUN_FILE = "atlas.json"
LINES_FILE = "lines.jsonl"
_SUFFIX = {"m": "m", "m/s": "mps", "-": ""}


def _label(name: str, unit: str, extra: str = "") -> str:
    suffix = _SUFFIX.get(unit, unit.replace("/", "p"))
    return "_".join(s for s in (name, extra, suffix) if s)


def boundary(
    grid: WindGrid,
    points: Iterable[AtlasPoint],
    nlp: Mapping[tuple[int, ...], Mapping[str, Any] | None] | None = None,
) -> list[dict[str, Any]]:
    """Per combination of the other parameters, the largest first-parameter value with a
    feasible approach: from the boundary NLP where ``nlp`` (by the other parameters'
    indices) has it (``None`` where it failed, with its ``status``; the grid's value
    beside it as ``<name>_max_grid_<unit>``), else from the grid (``None``: no feasible
    grid point)."""
    best: dict[tuple[int, ...], float | None] = {}
    for line in grid.lines():
        best[line[0][1:]] = None
    for p in points:
        if p.feasible:
            rest, v = p.index[1:], p.values[grid.names[0]]
            if best.get(rest) is None or v > best[rest]:
                best[rest] = v
    out = []
    first = _label(grid.names[0], grid.units[0], "max")
    for rest, v in best.items():
        row: dict[str, float | None] = {
            _label(n, u): float(a[i])
            for n, u, a, i in zip(grid.names[1:], grid.units[1:], grid.axes[1:], rest, strict=True)
        }
        if nlp is None:
            row[first] = v
        else:
            b = nlp.get(rest)
            row[first] = None if b is None else b.get("value")
            row[_label(grid.names[0], grid.units[0], "max_grid")] = v
            row["status"] = "no feasible grid point" if b is None else b.get("status")
            row["at_bound"] = bool(b.get("at_bound")) if b is not None else False
        out.append(row)
    return out


@dataclass(frozen=True)
class AtlasResult:
    """A finished atlas; ``to_json()`` is the ``--json`` object."""

    run_dir: Path
    grid: WindGrid
    points: tuple[AtlasPoint, ...]
    nlp_boundary: dict[tuple[int, ...], dict[str, Any] | None] | None
    solves_new: int
    solve_wall_s: float
    wall_s: float
    workers: int
    failed_lines: int
    files: tuple[str, ...]
    horizon_s: float = math.nan

    def to_json(self) -> dict[str, Any]:
        n = len(self.points)
        feasible = sum(p.feasible for p in self.points)
        skipped = sum(p.skipped for p in self.points)
        verdicts = {v: sum(p.verdict == v for p in self.points) for v in VERDICTS}
        # every grid point counts: a failed line's points and the points skipped beyond a
        # line's first infeasible one are points without a known approach
        total = self.grid.size
        return {
            "run_dir": str(self.run_dir),
            "solves": n - skipped,
            "failed": n - skipped - feasible,
            "skipped": skipped,
            "wall_s": self.wall_s,
            "solves_per_s": self.solves_new / self.solve_wall_s if self.solve_wall_s > 0 else None,
            "workers": self.workers,
            "survivable_fraction": feasible / total if total else None,
            "survivable_over": {
                "points": total,
                "box": {
                    name: [float(min(axis)), float(max(axis))]
                    for name, axis in zip(self.grid.names, self.grid.axes, strict=True)
                },
                "horizon_s": self.horizon_s,
            },
            "infeasible": verdicts["infeasible"],
            "solver_failed": verdicts["failed"],
            "boundary": boundary(self.grid, self.points, self.nlp_boundary),
            "grid": self.grid.to_json(),
            "points": self.grid.size,
            "failed_lines": self.failed_lines,
            "solves_new": self.solves_new,
            "files": list(self.files),
        }


def read_lines(path: Path) -> dict[str, AtlasLine]:
    """The solved lines of ``lines.jsonl`` by key (a torn last line is left out,
    :func:`moo.runtime.jsonl_log.read_jsonl`)."""
    return _log(path, read_only=True).by_key()


def _log(path: Path, read_only: bool = False) -> RecordLog[AtlasLine]:
    return RecordLog(path, AtlasLine.from_json, "an atlas line", read_only)


def _grid_of(spec: AtlasSpec, scenario: Scenario) -> WindGrid:
    text = ",".join(f"{n}={v[0]}:{v[-1]}:{len(v)}" for n, v in spec.grid.items())
    return parse_grid(text, scenario.wind())


def run_atlas(
    scenario: Scenario | None,
    out: str | Path,
    *,
    grid: str | None = None,
    objective: str = "J",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    with_boundary: bool = True,
    stop_at_infeasible: bool = False,
    slice_at: str | None = None,
) -> AtlasResult:
    """Solve the landing OCP over ``grid`` (new run) or the rest of the run in ``out``
    (``resume``; a finished run then only re-draws its figure).  ``slice_at``: the
    figure's plane, ``"NAME=VALUE,..."`` for the parameters after the first two (default
    their middle grid values).  Bad input raises ``ConfigError`` / ``ValueError`` with one
    line, before any solve."""
    t_start = time.perf_counter()
    out = Path(out)
    if resume:
        meta_path = out / RUN_FILE
        if not meta_path.exists():
            raise ValueError(f"--resume {out}: no {RUN_FILE} there (not an atlas run)")
        if grid is not None:
            raise ConfigError(f"--resume {out}: the run's grid is fixed; do not give --grid")
        meta = json.loads(meta_path.read_text())
        check_version(meta_path, meta.get("stamp"))
        if stop_at_infeasible and not meta["stop_at_infeasible"]:
            raise ValueError(
                f"--resume {out}: the run solves every point of a line; do not give "
                "--stop-at-infeasible"
            )
        scenario = scenario_from_dict(meta["scenario"], source=meta["scenario_source"])
        spec = AtlasSpec(
            meta["scenario"],
            meta["scenario_source"],
            {k: tuple(v) for k, v in meta["grid"].items()},
            meta["objective"],
            bool(meta["boundary"]),
            bool(meta["stop_at_infeasible"]),
        )
        check_stamp(meta_path, meta.get("stamp"), spec)
        wgrid = _grid_of(spec, scenario)
        fixed = wgrid.slice_index(slice_at)
    else:
        if scenario is None or grid is None:
            raise ValueError("run_atlas: a new run needs a scenario and a grid")
        Objective.parse(objective)  # a bad --objective fails before any solve or file
        wgrid = parse_grid(grid, scenario.wind())
        fixed = wgrid.slice_index(slice_at)  # a bad slice fails before any solve or file
        if out.exists() and (not out.is_dir() or any(out.iterdir())):
            raise ValueError(
                f"--out {out}: not an empty folder; continue an atlas with --resume {out} "
                "or choose another folder"
            )
        spec = AtlasSpec(
            dict(scenario.raw),
            str(scenario.source),
            {n: tuple(float(v) for v in a) for n, a in zip(wgrid.names, wgrid.axes, strict=True)},
            objective,
            with_boundary,
            stop_at_infeasible,
        )
        out.mkdir(parents=True, exist_ok=True)
        meta = {
            "kind": "atlas",
            "scenario": spec.scenario_doc,
            "scenario_source": spec.scenario_source,
            "grid": {k: list(v) for k, v in spec.grid.items()},
            "objective": objective,
            "boundary": with_boundary,
            "stop_at_infeasible": stop_at_infeasible,
            "stamp": run_stamp(spec),
        }
        (out / RUN_FILE).write_text(json.dumps(meta, indent=2, default=str) + "\n")
    path = out / LINES_FILE
    log = _log(path)
    done = log.by_key()
    tasks = [
        AtlasTask(i, tuple(line))
        for i, line in enumerate(wgrid.lines())
        if f"line{i:05d}" not in done
    ]
    try:
        executor = make_executor(workers, scheduler)
    except BaseException:
        log.close()
        raise
    bar = None
    if progress and tasks:
        from tqdm import tqdm

        bar = tqdm(
            total=wgrid.size,
            initial=wgrid.size - sum(len(t.indices) for t in tasks),
            file=sys.stderr,
            disable=None,  # drawn only on a terminal: logs stay clean
            unit="solve",
            desc="atlas",
            dynamic_ncols=True,
        )
    new, t_solve = 0, time.perf_counter()
    try:
        for res in executor.run(spec, tasks, solve_line):
            done[log.put(res).key] = res
            new += sum(not p.skipped for p in res.points)
            if bar is not None:
                bar.update(len(res.points) or len(wgrid.lines()[res.line]))
                bar.set_postfix(
                    infeasible=sum(not p.feasible for r in done.values() for p in r.points)
                )
    finally:
        log.close()
        if bar is not None:
            bar.close()
        executor.close()
    solve_wall = time.perf_counter() - t_solve
    points = tuple(p for r in sorted(done.values(), key=lambda r: r.line) for p in r.points)
    lines = wgrid.lines()
    nlp = {lines[r.line][0][1:]: r.boundary for r in done.values()} if spec.boundary else None
    failed_lines = sum(not r.ok for r in done.values())
    fig = out / "atlas.png"
    files = [str(path), str(out / "summary.json")]
    if any(p.feasible for p in points):
        title = f"objective {spec.objective}"
        plot_atlas(wgrid, points, fig, title=title, boundary=nlp, fixed=fixed)
        files.append(str(fig))
    result = AtlasResult(
        out,
        wgrid,
        points,
        nlp,
        new,
        solve_wall if tasks else 0.0,
        time.perf_counter() - t_start,
        executor.n_workers,
        failed_lines,
        tuple(files),
        float(scenario.approach.duration),
    )
    (out / "summary.json").write_text(json.dumps(result.to_json(), indent=2) + "\n")
    return result
