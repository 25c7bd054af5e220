"""The comparison of every method on one scenario: same problem, same ruler, several seeds.

``run_comparison`` runs (or resumes) the six methods in sub-folders of one comparison
folder::

    exact/                the exact front (deterministic)
    eps-sweep/            the epsilon-constraint sweep at the trim (deterministic)
    ocp-nsga2/seed-S/     NSGA-II with the OCP in the loop (no exact front of its own)
    ga-control/seed-S/    NSGA-II over design and control knots, simulated; its budget is
                          the median wall time of the ocp-nsga2 seeds (equal wall time)
    ga-baseline/seed-S/   the paper's GA over fixed-control simulations
    ga-kriging/seed-S/    the paper's Kriging-EI exploration

with ``S`` = the scenario's seed + 0..K-1.  Every evaluation is measured on the ruler (the
OCP plans re-flown by RK4 on <= 0.05 s, the GA methods' fronts re-flown on 0.05 s), and
every front is measured the same way:

* ``hypervolume``: median over the seeds of the normalized hypervolume
  (:mod:`moo.metrics.fronts`: ``log10 J`` between ``hv_J_min`` and ``hv_J_max``, ``acc_max /
  hv_acc_max``, reference point (1, 1)), with the interquartile range ``hypervolume_iqr``;
* ``hypervolume_raw``: the same on the raw objectives ``(J, acc_max)``, reference point
  1.1 x the nadir of all fronts together, as a fraction of the box from (0, 0) to it;
* ``hypervolume_at_equal_wall``: the normalized hypervolume of what each seed had found at
  ``equal_wall_s`` (the median wall time of the ocp-nsga2 seeds);
* ``igd_to_exact``: the IGD of the method's evaluations to the exact front
  (:func:`moo.methods.exact_front.front_gap`), and ``igd`` to the best combined front (all methods);
* ``evaluations``, ``wall_s``, ``n_pareto``: medians over the seeds;
* ``J_best``: the smallest J of the method's feasible evaluations (J against the
  scenario's ``[objective] elevator_reference``, the common ruler), median over the seeds;
* ``J_best_acc1``: the smallest J of the method's feasible evaluations whose acc_max is at
  most :data:`ACC_LIMIT_BEST_J` (1 m/s^2), median over the seeds, a seed without one
  counting as worst (``None`` when that is the median); ``J_best_acc1_per_seed`` per seed;
* ``J_paper_best``: the fixed-control methods (``ga-baseline``, ``ga-kriging``): the
  smallest paper's J (against each flight's held elevator ``delta_e(0)``, no elevator term;
  ``extra["J_held"]``) of their feasible designs re-flown on the ruler, median over the
  seeds; ``None`` for the other methods and for runs stored without it.

``comparison.json``, ``comparison.csv``, the overlaid fronts and the hypervolume curves
(median and interquartile band over the seeds, against evaluations and wall time) are
written to the comparison folder.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.run_store import FOREIGN_FILES, EvalRecord, RunStore, StoreError
from moo.figures.comparison import plot_comparison_fronts, plot_hv_bands
from moo.figures.runs import history
from moo.methods.exact_front import exact_reference, front_gap
from moo.methods.registry import METHOD_REGISTRY, method_of
from moo.metrics.fronts import (
    Normalization,
    hypervolume,
    hypervolume_2d,
    igd,
    igd_scaled,
    pareto_mask,
)
from moo.studies.runs import (
    check_executor,
    load_settings,
    make_settings,
    resume_study,
    run_study,
)

__all__ = [
    "COMPARED",
    "STOCHASTIC",
    "run_comparison",
    "comparison_metrics",
    "comparison_runs",
    "METHOD_KEYS",
]

COMPARED = ("exact", "ocp-nsga2", "eps-sweep", "ga-control", "ga-baseline", "ga-kriging")
#: The seeded methods (run once per seed).
STOCHASTIC = tuple(name for name, m in METHOD_REGISTRY.items() if m.stochastic)
#: The keys of every method in comparison.json.
METHOD_KEYS = (
    "hypervolume",
    "hypervolume_iqr",
    "hypervolume_raw",
    "hypervolume_at_equal_wall",
    "evaluations",
    "wall_s",
    "n_pareto",
    "igd_to_exact",
    "igd",
    "failed",
    "seeds",
    "cpu_s",
    "cpu_s_per_seed",
    "evaluations_per_seed",
    "hypervolume_at_equal_cpu",
    "ruler_infeasible",
    "igd_exact",
    "failure_reasons",
    "cpu_s_search",
    "J_best",
    "J_paper_best",
    "J_best_acc1",
    "J_best_acc1_per_seed",
)
#: The keys of :data:`METHOD_KEYS` holding lists (not columns of comparison.csv).
LIST_KEYS = (
    "hypervolume_iqr",
    "seeds",
    "cpu_s_per_seed",
    "evaluations_per_seed",
    "failure_reasons",
    "J_best_acc1_per_seed",
)
#: The acceleration bound (m/s^2) of ``J_best_acc1``: the best J of a gentle landing.
ACC_LIMIT_BEST_J = 1.0
NADIR_FACTOR = 1.1
#: Generations of ga-control in a comparison: its wall-time budget ends it first.
GA_CONTROL_MAX_GENERATIONS = 10000


def comparison_runs(folder: Path, method: str, seeds: Sequence[int]) -> list[Path]:
    """The run folders of ``method`` in the comparison ``folder``."""
    if method in STOCHASTIC:
        return [folder / method / f"seed-{s}" for s in seeds]
    return [folder / method]


def ruler_feasible(r: EvalRecord) -> EvalRecord:
    """``r`` as the comparison counts it: feasible only when its optimizer counted it so
    *and* its flight met every path constraint on the ruler (``extra["ruler_feasible"]``,
    written for OCP plans and GA designs alike; records without it are taken as they are)."""
    if r.success and (r.extra or {}).get("ruler_feasible") is False:
        return replace(r, success=False)
    return r


def _off_ruler(r: EvalRecord) -> bool:
    """``r`` met its optimizer's rule but broke a path constraint on the ruler."""
    return (r.extra or {}).get("ruler_feasible") is False


def failure_reason(r: EvalRecord) -> str | None:
    """Why the comparison counts ``r`` infeasible (``None``: it is feasible):
    ``ruler: <term>`` for a path constraint broken on the ruler (the largest term),
    ``crashed`` for ground contact, else ``solver: <status>`` (its first words)."""
    if r.success:
        return None
    e = r.extra or {}
    terms = e.get("ruler_violations") or {}
    if e.get("ruler_feasible") is False and terms:
        return f"ruler: {max(terms, key=terms.get)}"
    if e.get("crashed"):
        return "crashed"
    status = str(r.status)
    if "path: " in status:
        return "ruler: " + status.split("path: ", 1)[1].rstrip(")")
    if status.startswith("infeasible: "):  # the GA's own step (ga-control's constraints)
        return "GA step: " + status.split(": ", 1)[1]
    return "solver: " + " ".join(status.split(":")[0].split()[:3])


def _reasons(runs: list[list[EvalRecord]]) -> dict[str, int]:
    """The failure reasons of every seed's records, counted (largest first)."""
    n: dict[str, int] = {}
    for recs in runs:
        for r in recs:
            why = failure_reason(r)
            if why is not None:
                n[why] = n.get(why, 0) + 1
    return dict(sorted(n.items(), key=lambda kv: (-kv[1], kv[0])))


def _records(path: Path) -> tuple[list[EvalRecord], float]:
    store = RunStore.open(path, read_only=True)
    try:
        recs = [ruler_feasible(r) for r in store.records()]
        return recs, float(store.get_meta("wall_s", "0") or 0.0)
    finally:
        store.close()


def _cpu_at(r: EvalRecord) -> float:
    """The run CPU time when ``r`` finished, s (0 for records written without it)."""
    return float((r.extra or {}).get("cpu_at", 0.0))


def _feasible(recs: list[EvalRecord]) -> np.ndarray:
    return np.array([r.objectives for r in recs if r.success]).reshape(-1, 2)


def _J_best(recs: list[EvalRecord]) -> float | None:
    """The smallest J (m^2 s + deg^2 s) of the feasible evaluations ``recs`` (``None``
    without any)."""
    F = _feasible(recs)
    return float(F[:, 0].min()) if F.size else None


def _J_best_within(recs: list[EvalRecord], acc_limit: float) -> float | None:
    """The smallest J (m^2 s + deg^2 s) of the feasible evaluations ``recs`` with acc_max
    <= ``acc_limit`` (m/s^2); ``None`` without any."""
    F = _feasible(recs)
    F = F[F[:, 1] <= acc_limit] if F.size else F
    return float(F[:, 0].min()) if F.size else None


def _median_worst_none(v: list[float | None]) -> float | None:
    """Median over the seeds with ``None`` (no such design) counted as the worst value;
    ``None`` when the median falls on a missing one."""
    a = np.array([np.inf if x is None else x for x in v], float)
    if not a.size:
        return None
    m = float(np.median(a))
    return m if np.isfinite(m) else None


def _J_paper_best(recs: list[EvalRecord]) -> float | None:
    """The smallest paper's J (``extra["J_held"]``, m^2 s + deg^2 s) of the feasible
    evaluations ``recs`` measured on the ruler (``None`` without any)."""
    J = [
        float(r.extra["J_held"])
        for r in recs
        if r.success and (r.extra or {}).get("ruler") and "J_held" in r.extra
    ]
    J = [j for j in J if np.isfinite(j)]
    return min(J) if J else None


def _front(F: np.ndarray) -> np.ndarray:
    return F[pareto_mask(F)] if F.size else F


def _raw_hv(F: np.ndarray, ref: tuple[float, float]) -> float:
    """Hypervolume of raw ``(J, acc_max)`` against ``ref``, as a fraction of ``ref``'s box."""
    if not F.size:
        return 0.0
    return hypervolume_2d(F / np.asarray(ref), (1.0, 1.0))


def _hv(recs: list[EvalRecord], norm: Normalization) -> float:
    """Normalized hypervolume of the feasible evaluations ``recs`` (0 without any)."""
    F = _feasible(recs)
    return hypervolume(F, norm) if F.size else 0.0


def _hv_at(recs: list[EvalRecord], wall: float, norm: Normalization) -> float:
    return _hv([r for r in recs if r.wall_at <= wall], norm)


def _finite(v: float) -> float | None:
    """``v``, or ``None`` when it is not finite (no feasible design: no distance)."""
    return float(v) if np.isfinite(v) else None


def _median_or_none(v: list[float | None]) -> float | None:
    """Median over the seeds; ``None`` if any seed has no value (JSON has no infinity)."""
    if not v or any(x is None for x in v):
        return None
    return float(np.median(v))


def _quartiles(v: list[float]) -> tuple[float, list[float]]:
    a = np.asarray(v, float)
    return float(np.median(a)), [float(np.quantile(a, 0.25)), float(np.quantile(a, 0.75))]


def comparison_metrics(
    folder: str | Path, seeds: Sequence[int], methods: Sequence[str] = COMPARED
) -> dict[str, Any]:
    """Metrics of the method runs of a comparison folder (one ruler, one reference)."""
    folder = Path(folder)
    runs = {
        m: [p for p in comparison_runs(folder, m, seeds) if (p / "settings.json").exists()]
        for m in methods
    }
    runs = {m: p for m, p in runs.items() if p}
    if not runs:
        raise StoreError(f"{folder}: no method runs to compare")
    first = next(iter(runs.values()))[0]
    s0 = load_settings(first)
    norm = s0.normalization
    data = {m: [_records(p) for p in paths] for m, paths in runs.items()}
    fronts = {m: [_front(_feasible(r)) for r, _ in d] for m, d in data.items()}
    every = [f for fs in fronts.values() for f in fs if f.size]
    allF = np.vstack(every) if every else np.zeros((0, 2))
    best = _front(allF)
    nadir = allF.max(axis=0) if allF.size else np.ones(2)
    ref_raw = (float(NADIR_FACTOR * nadir[0]), float(NADIR_FACTOR * nadir[1]))
    exact = next((d[0][0] for m, d in data.items() if method_of(m).optimizes_design), [])
    walls_ocp = [w for m, d in data.items() if method_of(m).sets_equal_wall for _, w in d]
    equal_wall = float(np.median(walls_ocp)) if walls_ocp else None
    cpu = {m: [_run_cpu(p) for p in paths] for m, paths in runs.items()}
    acc1 = {m: [_J_best_within(r, ACC_LIMIT_BEST_J) for r, _ in d] for m, d in data.items()}
    budget = _read_budget(folder)
    cpus_ocp = [c for m in runs if method_of(m).sets_equal_wall for c in cpu[m]]
    equal_cpu = budget if budget is not None else (float(np.median(cpus_ocp)) if cpus_ocp else None)
    ref = exact_reference(exact) if exact else None
    out: dict[str, Any] = {}
    hvs = {m: [_hv(r, norm) for r, _ in d] for m, d in data.items()}
    for m, d in data.items():
        med, iqr = _quartiles(hvs[m])
        gaps = [_finite(front_gap(r, exact).igd) for r, _ in d] if exact else []
        out[m] = {
            "hypervolume": med,
            "hypervolume_iqr": iqr,
            "hypervolume_raw": float(np.median([_raw_hv(f, ref_raw) for f in fronts[m]])),
            "hypervolume_at_equal_wall": (
                float(np.median([_hv_at(r, equal_wall, norm) for r, _ in d]))
                if equal_wall is not None
                else None
            ),
            "evaluations": float(np.median([len(r) for r, _ in d])),
            "wall_s": float(np.median([w for _, w in d])),
            "n_pareto": float(np.median([len(f) for f in fronts[m]])),
            "igd_to_exact": _median_or_none(gaps),
            "igd": _median_or_none([_finite(igd(_feasible(r), best, norm)) for r, _ in d]),
            "failed": float(np.median([sum(not q.success for q in r) for r, _ in d])),
            "seeds": [load_settings(p).seed for p in runs[m]] if m in STOCHASTIC else [],
            "igd_exact": (
                _median_or_none([_finite(igd_scaled(f, ref.front, ref.scale)) for f in fronts[m]])
                if ref is not None
                else None
            ),
            "failure_reasons": _reasons([r for r, _ in d]),
            "ruler_infeasible": float(np.median([sum(_off_ruler(q) for q in r) for r, _ in d])),
            "cpu_s": float(np.median(cpu[m])),
            "cpu_s_search": float(
                np.median([max((_cpu_at(q) for q in r), default=0.0) for r, _ in d])
            ),
            "J_best": _median_or_none([_J_best(r) for r, _ in d]),
            "J_best_acc1": _median_worst_none(acc1[m]),
            "J_best_acc1_per_seed": acc1[m],
            "J_paper_best": (
                _median_or_none([_J_paper_best(r) for r, _ in d])
                if method_of(m).kind == "fixed-control"
                else None
            ),
            "cpu_s_per_seed": cpu[m],
            "evaluations_per_seed": [len(r) for r, _ in d],
            "hypervolume_at_equal_cpu": (
                float(
                    np.median([_hv([q for q in r if _cpu_at(q) <= equal_cpu], norm) for r, _ in d])
                )
                if equal_cpu is not None
                else None
            ),
        }
    wind = "still air" if s0.wind_scale == 0 else f"wind x{s0.wind_scale:g}"
    title = f"{(s0.scenario_doc or {}).get('scenario', {}).get('name', '')} ({wind})"
    _figures(folder, data, hvs, norm, title)
    return {
        "reference_point": list(norm.reference_point),
        "reference_point_raw": list(ref_raw),
        "normalization": {
            "J": "log10(J / J_min) / log10(J_max / J_min), clipped at 0",
            "acc_max": "acc_max / acc_hi",
            "J_min": norm.J_min,
            "J_max": norm.J_max,
            "acc_hi_mps2": norm.acc_hi,
            "reference_point": [1.0, 1.0],
            "raw_reference": f"{NADIR_FACTOR} x the nadir of all fronts",
        },
        "equal_wall_s": equal_wall,
        "budget": {"rule": BUDGET_RULE, "cpu_s_per_seed": equal_cpu},
        "exact_reference": (
            {
                "ideal": list(ref.ideal),
                "nadir": list(ref.nadir),
                "nadir_solved": ref.nadir_solved,
                "points": int(ref.front.shape[0]),
                "igd_exact": "IGD of each method's non-dominated ruler-feasible set to the "
                "exact front, both objectives scaled linearly from the ideal (0) to the "
                "nadir (1); the nadir's J from its own solve (min J, acc <= 1.02 acc_min)",
            }
            if ref is not None
            else None
        ),
        "wind_scale": s0.wind_scale,
        "title": title,
        "methods": out,
    }


def _figures(
    folder: Path,
    data: dict[str, list[tuple[list[EvalRecord], float]]],
    hvs: dict[str, list[float]],
    norm: Normalization,
    title: str,
) -> None:
    """Overlaid fronts (the median-hypervolume seed of each method, ``hvs`` its seeds'
    hypervolumes) and the hypervolume curves (median and interquartile band over the
    seeds)."""
    shown, points, curves_n, curves_t = {}, {}, {}, {}
    for m, d in data.items():
        k = int(np.argsort(hvs[m])[len(hvs[m]) // 2])
        points[m] = _feasible(d[k][0])
        shown[m] = _front(points[m])
        hist = [history(r, norm) for r, _ in d]  # (evaluations, wall_s, hv) per seed
        curves_n[m] = [(h[0], h[2]) for h in hist]
        curves_t[m] = [(h[1], h[2]) for h in hist]
    plot_comparison_fronts(shown, folder / "fronts.png", title, points)
    plot_hv_bands(curves_n, folder / "hv_evaluations.png", "model evaluations", title)
    plot_hv_bands(curves_t, folder / "hv_wall_time.png", "wall time (s)", title)


def _check_comparison_folder(out: Path, methods: Sequence[str], seeds: Sequence[int]) -> None:
    """Raise :class:`StoreError` unless ``out`` can hold (or holds) a comparison."""
    if out.exists() and not out.is_dir():
        raise StoreError(f"{out}: is a file, not a folder; choose another --out")
    if not (out / "comparison.json").exists():
        foreign = [n for n in FOREIGN_FILES if (out / n).exists()]
        if (out / "evaluations.sqlite").exists() or foreign:
            files = ", ".join(foreign) or "evaluations.sqlite"
            raise StoreError(
                f"{out}: holds another run ({files}), not a comparison; choose another --out"
            )
    for m in methods:
        top = out / m
        if m in STOCHASTIC and (top / "evaluations.sqlite").exists():
            what = load_settings(top).method
            raise StoreError(
                f"{top}: holds one run of {what!r}, not the seed folders of a comparison "
                "(an older comparison layout?); choose another --out"
            )
        for d in comparison_runs(out, m, seeds):
            if (d / "evaluations.sqlite").exists():
                method = load_settings(d).method
                RunStore.check(d, tables=True)
                if method != m:
                    raise StoreError(f"{d}: holds a run of {method!r}, not of {m!r}")
            else:
                RunStore.check_new(d)


def _complete(folder: Path) -> bool:
    """Whether the sub-run in ``folder`` has finished its evaluations and written its
    outputs (``summary.json``, written last).  One killed while writing them (its
    evaluations done) is resumed: that writes them, without a new evaluation and without
    changing its times (a finished run keeps them:
    :meth:`~moo.evaluations.run_store.RunStore.mark_finished`)."""
    store = RunStore.open(folder, read_only=True)
    try:
        return store.finished and (folder / "summary.json").exists()
    finally:
        store.close()


def _check_comparison(
    scenario,  # noqa: ANN001
    out: Path,
    workers: int | None,
    scheduler: str | None,
    seeds: int,
    methods: Sequence[str],
    overrides: dict[str, Any],
) -> list[int]:
    """Check everything a comparison into ``out`` needs before its first evaluation
    (``seeds``, ``out`` and its sub-folders, ``workers``, ``scheduler``, the settings);
    returns the seeds."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or not 1 <= seeds <= 1000:
        raise ValueError(f"--seeds: value {seeds!r} out of range; allowed an integer in [1, 1000]")
    base = make_settings(scenario, "ocp-nsga2", **overrides).seed
    seed_list = [base + k for k in range(seeds)]
    _check_comparison_folder(out, methods, seed_list)
    check_executor(workers, scheduler)
    for m in methods:
        make_settings(scenario, m, **overrides)
    scenario.check_inputs()
    return seed_list


BUDGET_FILE = "budget.json"


def _read_budget(out: Path) -> float | None:
    """The CPU budget per seed fixed by the first session of the comparison in ``out``
    (``None``: not yet fixed).  Fixed once, so that seeds added later get the same."""
    try:
        return float(json.loads((out / BUDGET_FILE).read_text())["cpu_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _write_budget(out: Path, cpu_s: float) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / BUDGET_FILE).write_text(json.dumps({"cpu_s": cpu_s, "rule": BUDGET_RULE}, indent=2))


def _run_cpu(path: Path) -> float:
    """The CPU time of the run in ``path`` (its processes and workers), s."""
    store = RunStore.open(path, read_only=True)
    try:
        return store.cpu_s()
    finally:
        store.close()


#: The equal-compute rule of a comparison, as comparison.json states it.
BUDGET_RULE = (
    "every stochastic method gets, per seed, the median CPU time of the ocp-nsga2 seeds "
    "(CPU seconds of the run's own process and of its evaluations in worker processes, "
    "not wall time); it stops after the generation (Kriging round) that passes it, unless "
    "its budget was given as evaluations or generations"
)


def run_comparison(
    scenario,  # noqa: ANN001
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    seeds: int = 5,
    methods: Sequence[str] = COMPARED,
    **overrides: Any,
) -> dict[str, Any]:
    """Run (or resume) ``methods`` into ``out`` (``seeds`` seeds of the stochastic ones) and
    compare them.  Everything is checked before the first evaluation: ``seeds``, ``out``
    and its sub-folders, ``workers``, ``scheduler`` and the settings."""
    out = Path(out)
    seed_list = _check_comparison(scenario, out, workers, scheduler, seeds, methods, overrides)
    return _run_checked(scenario, out, workers, scheduler, progress, seed_list, methods, overrides)


def _run_checked(
    scenario,  # noqa: ANN001
    out: Path,
    workers: int | None,
    scheduler: str | None,
    progress: bool,
    seed_list: list[int],
    methods: Sequence[str],
    overrides: dict[str, Any],
) -> dict[str, Any]:
    """:func:`run_comparison` after its checks."""
    overrides = {**overrides, "exact_front": False}
    cpus: list[float] = []
    budget = _read_budget(out)
    for m in methods:
        for s, d in zip(seed_list, comparison_runs(out, m, seed_list), strict=False):
            o = dict(overrides, seed=s) if m in STOCHASTIC else dict(overrides)
            setter = method_of(m).sets_equal_wall
            if m in STOCHASTIC and not setter and not o.get("max_cpu_s"):
                if budget is None and cpus:
                    budget = float(np.median(cpus))
                    _write_budget(out, budget)
                if budget is not None:
                    # The OCP study's CPU time per seed; generations (rounds) until then,
                    # unless the budget was given in evaluations or generations.
                    o["max_cpu_s"] = budget
                    if o.get("evaluations") is None and o.get("generations") is None:
                        o["generations"] = GA_CONTROL_MAX_GENERATIONS
            if (d / "evaluations.sqlite").exists():
                if not _complete(d):
                    resume_study(d, workers, scheduler, progress)
            else:
                run_study(scenario, m, d, workers, scheduler, progress, **o)
            if setter:
                cpus.append(_run_cpu(d))
    out.mkdir(parents=True, exist_ok=True)
    metrics = comparison_metrics(out, seed_list, methods)
    result = {
        "reference_point": metrics["reference_point"],
        "normalization": metrics["normalization"],
        "scenario": scenario.name,
        "seeds": seed_list,
        "wind_scale": metrics["wind_scale"],
        "reference_point_raw": metrics["reference_point_raw"],
        "equal_wall_s": metrics["equal_wall_s"],
        "budget": metrics["budget"],
        "exact_reference": metrics["exact_reference"],
        "methods": metrics["methods"],
    }
    (out / "comparison.json").write_text(json.dumps(result, indent=2))
    with (out / "comparison.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        cols = [c for c in METHOD_KEYS if c not in LIST_KEYS]
        w.writerow(["method", *cols, "hypervolume_q25", "hypervolume_q75"])
        for m, d in result["methods"].items():
            w.writerow([m, *(d[c] for c in cols), *d["hypervolume_iqr"]])
    return result
