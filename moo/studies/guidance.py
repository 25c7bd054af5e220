"""The guidance Monte Carlo: every method flown in JSBSim through the same seeded
microburst draws, on the project's executors, resumable (``landing-opt guidance
montecarlo``).

A run folder holds::

    montecarlo.json     what was asked: scenario, seed, draws, methods, prior, NMPC settings
    plans.npz           the plans of "open-loop-optimal" and "robust-plan" (made once, in
                        the main process, before any flight; a resumed run reuses them)
    draws.json          the drawn microbursts (family, dV and the wind model's parameters)
    flights.jsonl       one line per flight, appended and flushed as each flight ends
    summary.json        the per-method statistics (the ``--json`` object)
    crash_probability.png, report.html

A flight is a task ``(draw, method)``; its key ``"00042/nmpc"``.  Workers rebuild the
draw from ``(seed, index)`` (:func:`ocp.guidance.draws.microburst_draw`, its own
generator), build the aircraft, the trimmed start and (for ``nmpc``) the NLP once per
process, and return a :class:`FlightRecord`; a flight that raises, or whose worker dies,
is recorded as failed with the reason and the run goes on.  Results never depend on the
worker: a killed run resumed gives the flights of an uninterrupted one.  A resumed run
may ask for more draws (earlier draws never change) or more methods.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.guidance import (
    FLIGHTS_FILE,
    METHODS,
    PLAN_METHODS,
    FlightRecord,
    FlightTask,
    GuidanceSpec,
    PlanArrays,
    flight_key,
    fly_task,
    make_plans,
    parse_methods,
    summarize_records,
)
from moo.figures.guidance import plot_crash_probability
from moo.runtime import RecordLog, check_stamp, check_version, run_stamp
from moo.runtime.executors import Executor, make_executor
from moo.studies.guidance_report import write_report
from ocp.config import ConfigError
from ocp.guidance.draws import MicroburstPrior, microburst_draw
from ocp.guidance.nmpc import NMPCSettings
from ocp.guidance.outcome import threshold_x_m
from ocp.guidance.sensing import SensingModel
from ocp.scenario import Scenario, scenario_from_dict

__all__ = ["MonteCarloResult", "read_flights", "run_montecarlo", "METHODS"]

RUN_FILE = "montecarlo.json"


# ---------------------------------------------------------------------------- the run
@dataclass(frozen=True)
class MonteCarloResult:
    """A finished (or resumed) Monte Carlo; ``to_json()`` is the ``--json`` object."""

    run_dir: Path
    draws: int
    seed: int
    methods: tuple[str, ...]
    summary: dict[str, Any]
    flights_new: int
    wall_s: float
    workers: int
    files: tuple[str, ...]
    ideal_sensors: bool = False

    def to_json(self) -> dict[str, Any]:
        return {
            "draws": self.draws,
            "seed": self.seed,
            "ideal_sensors": self.ideal_sensors,
            "methods": self.summary["methods"],
            "nmpc_solve_ms": self.summary["nmpc_solve_ms"],
            "nmpc_fallbacks": self.summary["nmpc_fallbacks"],
            "nmpc_late": self.summary["nmpc_late"],
            "lethal_draws": self.summary["lethal_draws"],
            "failed": sum(int(v.get("failed", 0)) for v in self.summary["methods"].values()),
            "flights_new": self.flights_new,
            "wall_s": self.wall_s,
            "workers": self.workers,
            "run_dir": str(self.run_dir),
            "files": list(self.files),
        }


def read_flights(path: Path) -> dict[str, FlightRecord]:
    """The records of ``flights.jsonl`` by key (the last of a key wins; a torn last line
    is ignored, :func:`moo.runtime.jsonl_log.read_jsonl`)."""
    return _log(path, read_only=True).by_key()


def _log(path: Path, read_only: bool = False) -> RecordLog[FlightRecord]:
    return RecordLog(path, FlightRecord.from_json, "a flight record", read_only)


def _save_plans(path: Path, plans: Mapping[str, PlanArrays]) -> None:
    arrays: dict[str, np.ndarray] = {}
    for name, p in plans.items():
        for f in ("t", "states", "controls", "outputs"):
            arrays[f"{name}|{f}"] = np.asarray(getattr(p, f))
        arrays[f"{name}|label"] = np.array(p.label)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def _load_plans(path: Path) -> dict[str, PlanArrays]:
    if not path.exists():
        return {}
    with np.load(path) as z:
        names = sorted({k.split("|")[0] for k in z.files})
        return {
            n: PlanArrays(
                z[f"{n}|t"],
                z[f"{n}|states"],
                z[f"{n}|controls"],
                z[f"{n}|outputs"],
                str(z[f"{n}|label"]),
            )
            for n in names
        }


def _write_json(path: Path, obj: Any) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, default=str) + "\n")
    os.replace(tmp, path)


def _check_out(out: Path) -> None:
    """A new run folder: absent, or an empty folder."""
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: is a file, not a folder")
    if out.is_dir() and any(out.iterdir()):
        what = "a guidance Monte Carlo" if (out / RUN_FILE).exists() else "other files"
        raise ValueError(
            f"--out {out}: the folder holds {what}; continue a Monte Carlo with --resume {out}"
            " or choose another folder"
        )


def run_montecarlo(
    scenario: Scenario | None,
    out: str | Path,
    *,
    draws: int | None = None,
    seed: int | None = None,
    methods: Sequence[str] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    prior: MicroburstPrior | None = None,
    nmpc: NMPCSettings | None = None,
    ideal_sensors: bool = False,
) -> MonteCarloResult:
    """Fly ``methods`` through ``draws`` seeded microbursts; store each flight as it ends.

    New run (``resume`` False): ``scenario`` given, ``out`` absent or empty; defaults
    100 draws, seed 0, all methods, real sensing (:mod:`ocp.guidance.sensing`: air-data
    errors and JSBSim turbulence drawn per draw, the NMPC's solve time as latency);
    ``ideal_sensors``: perfect sensors in smooth air, plans applied at once.  Resumed
    run: the scenario, seed, prior and plans are the run's; ``draws`` (at least the
    run's) and ``methods`` (added to the run's) may extend it.  Bad values raise
    ``ConfigError`` / ``ValueError`` with one line, before any flight.
    """
    t_start = time.perf_counter()
    out = Path(out)
    if draws is not None and (not isinstance(draws, int) or draws < 1):
        raise ConfigError(f"--draws {draws!r}: must be an integer >= 1")
    if seed is not None and (not isinstance(seed, int) or seed < 0):
        raise ConfigError(f"--seed {seed!r}: must be an integer >= 0")
    asked = parse_methods(methods) if methods is not None else None
    if resume:
        meta_path = out / RUN_FILE
        if not meta_path.exists():
            raise ValueError(f"--resume {out}: no {RUN_FILE} there (not a guidance Monte Carlo)")
        meta = json.loads(meta_path.read_text())
        check_version(meta_path, meta.get("stamp"))
        if seed is not None and seed != meta["seed"]:
            raise ConfigError(f"--seed {seed}: the run in {out} has seed {meta['seed']}")
        if draws is not None and draws < meta["draws"]:
            raise ConfigError(
                f"--draws {draws}: below the run's {meta['draws']} (a resumed run only adds)"
            )
        run_methods = parse_methods(sorted(set(meta["methods"]) | set(asked or ())))
        scenario = scenario_from_dict(meta["scenario"], source=meta["scenario_source"])
        spec = GuidanceSpec(
            meta["scenario"],
            meta["scenario_source"],
            int(meta["seed"]),
            MicroburstPrior(**_tuples(meta["prior"])),
            NMPCSettings(**meta["nmpc"]),
            _load_plans(out / "plans.npz"),
            float(meta["margin_s"]),
            SensingModel(**_tuples(meta["sensing"])),
            bool(meta["nmpc_latency"]),
        )
        if ideal_sensors and not spec.ideal_sensors:
            raise ConfigError(f"--ideal-sensors: the run in {out} flies with real sensing")
        check_stamp(meta_path, meta.get("stamp"), _stamped(spec))
        n_draws = draws or int(meta["draws"])
    else:
        if scenario is None:
            raise ValueError("run_montecarlo: a new run needs a scenario")
        _check_out(out)
        run_methods = asked or METHODS
        n_draws = 100 if draws is None else draws
        spec = GuidanceSpec(
            dict(scenario.raw),
            str(scenario.source),
            0 if seed is None else seed,
            prior or MicroburstPrior(),
            nmpc or NMPCSettings(),
            sensing=SensingModel.ideal_sensors() if ideal_sensors else SensingModel(),
            nmpc_latency=not ideal_sensors,
        )
    missing = [m for m in run_methods if m in PLAN_METHODS and m not in spec.plans]
    if missing:
        spec = replace(spec, plans={**spec.plans, **make_plans(scenario, missing)})
    out.mkdir(parents=True, exist_ok=True)
    _save_plans(out / "plans.npz", spec.plans)
    meta = {
        "kind": "guidance-montecarlo",
        "stamp": run_stamp(_stamped(spec)),
        "seed": spec.seed,
        "draws": n_draws,
        "methods": list(run_methods),
        "scenario": spec.scenario_doc,
        "scenario_source": spec.scenario_source,
        "prior": asdict(spec.prior),
        "nmpc": asdict(spec.nmpc),
        "margin_s": spec.margin_s,
        "sensing": asdict(spec.sensing),
        "nmpc_latency": spec.nmpc_latency,
    }
    _write_json(out / RUN_FILE, meta)
    ap = scenario.approach
    x_thr = threshold_x_m(ap.x0, ap.h0, ap.glide_slope)
    drawn = [microburst_draw(i, spec.seed, ap.x0, x_thr, spec.prior) for i in range(n_draws)]
    _write_json(out / "draws.json", [d.to_dict() for d in drawn])

    flights_path = out / FLIGHTS_FILE
    log = _log(flights_path)
    records = log.by_key()
    todo = [
        FlightTask(d, m)
        for d in range(n_draws)
        for m in run_methods
        if flight_key(d, m) not in records
    ]
    try:
        executor = make_executor(workers, scheduler)
    except BaseException:
        log.close()
        raise
    new = 0
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(
            total=n_draws * len(run_methods),
            initial=n_draws * len(run_methods) - len(todo),
            file=sys.stderr,
            disable=None,  # drawn only on a terminal: logs stay clean
            unit="flight",
            desc=f"{n_draws} draws x {len(run_methods)} methods",
            dynamic_ncols=True,
        )
    try:
        for rec in _stream(executor, spec, todo):
            records[log.put(rec).key] = rec
            new += 1
            if bar is not None:
                crashes = sum(r.crashed for r in records.values())
                bar.set_postfix(crashes=crashes, failed=sum(not r.ok for r in records.values()))
                bar.update(1)
    finally:
        log.close()
        if bar is not None:
            bar.close()
        executor.close()
    summary = summarize_records(records.values(), run_methods, n_draws)
    result = MonteCarloResult(
        out,
        n_draws,
        spec.seed,
        tuple(run_methods),
        summary,
        new,
        time.perf_counter() - t_start,
        executor.n_workers,
        (),
        spec.ideal_sensors,
    )
    files = _write_outputs(out, result, records, spec)
    result = replace(result, files=files)
    _write_json(out / "summary.json", result.to_json())
    return result


def _stamped(spec: GuidanceSpec) -> GuidanceSpec:
    """What shapes the flights of a run, for its stamp: the spec without the plans (made
    from its scenario once, kept in ``plans.npz``, added to when methods are)."""
    return replace(spec, plans={})


def _tuples(d: Mapping[str, Any]) -> dict[str, Any]:
    """JSON lists back to the tuples of a frozen dataclass's fields."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


def _stream(
    executor: Executor, spec: GuidanceSpec, todo: list[FlightTask]
) -> Iterator[FlightRecord]:
    yield from executor.run(spec, todo, fly_task)  # type: ignore[misc]


def _write_outputs(
    out: Path, result: MonteCarloResult, records: Mapping[str, FlightRecord], spec: GuidanceSpec
) -> tuple[str, ...]:
    """The crash-probability figure and the HTML report; returns the files written."""
    fig = out / "crash_probability.png"
    plot_crash_probability(
        result.summary["methods"], fig, title=f"{result.draws} draws, seed {result.seed}"
    )
    report = write_report(out, result.to_json(), records)
    return (str(out / FLIGHTS_FILE), str(out / "summary.json"), str(fig), str(report))
