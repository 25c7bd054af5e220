"""Optimal trajectories of a run's Pareto designs, written for validation and plots.

Each finished OCP evaluation stores its own primal/dual solution and its final NLP
parameters, so the trajectory of a Pareto design is its stored solution unpacked (no solve) and
re-flown on the ruler
(:mod:`ocp.landing.ruler`, 0.05 s): the CSV is the trajectory its stored J and acc_max
were measured on.  Written as ``RUN/pareto/<key>.csv`` (Trajectory
CSVs); ``RUN/solution.csv`` is the knee of the front (the design closest to the ideal
point in rank-normalized objectives).  ``landing-opt validate RUN [--all]`` replays them
in JSBSim.

A front of more than :data:`MAX_PARETO_TRAJECTORIES` designs (a fixed-control GA's front
can hold thousands: its designs crowd one curve of the objective plane) gets trajectories
for that many of them, spread evenly along the front by J rank, both ends and the knee
always among them; ``RUN/pareto.csv`` still lists the whole front.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from moo.evaluations.evaluators import evaluator_class, get_evaluator
from moo.evaluations.problems import EvalTask, ProblemSpec, decode_warm
from moo.evaluations.run_store import RunStore
from moo.metrics.fronts import pareto_mask
from ocp.landing.objective import Objective
from ocp.landing.solution import make_solution

__all__ = [
    "MAX_PARETO_TRAJECTORIES",
    "front_sample",
    "knee_index",
    "write_ga_solutions",
    "write_pareto_solutions",
]

#: The most Pareto designs of one run that get a trajectory file (about 0.4 MB each on the
#: ruler's 0.05 s grid): enough to draw and replay a front, bounded in memory and disk.
MAX_PARETO_TRAJECTORIES = 101


def knee_index(F: np.ndarray) -> int:
    """Index of the point closest to the ideal point, objectives normalized by rank."""
    F = np.asarray(F, dtype=float)
    ranks = np.argsort(np.argsort(F, axis=0), axis=0) / max(len(F) - 1, 1)
    return int(np.argmin(np.hypot(ranks[:, 0], ranks[:, 1])))


def front_sample(F: np.ndarray, limit: int = MAX_PARETO_TRAJECTORIES) -> np.ndarray:
    """Indices (ascending) of at most ``limit`` rows of the front ``F`` (n, 2): all of them
    when there are no more than ``limit``, else ``limit`` spread evenly over the J ranks,
    the lowest and highest J and the knee (:func:`knee_index`) always included."""
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    n = len(F)
    if limit < 3:
        raise ValueError(f"limit: {limit} (allowed: 3 or more: both ends and the knee)")
    if n <= limit:
        return np.arange(n)
    by_J = np.argsort(F[:, 0], kind="stable")
    picked = set(by_J[np.round(np.linspace(0, n - 1, limit - 1)).astype(int)].tolist())
    picked.add(knee_index(F))
    return np.array(sorted(picked), dtype=int)


def _front(recs: list) -> tuple[list, int]:  # noqa: ANN001
    """The non-dominated records of ``recs`` that get a trajectory (:func:`front_sample`)
    and the position among them of the whole front's knee (-1 without records)."""
    if not recs:
        return [], -1
    F = np.array([r.objectives for r in recs]).reshape(-1, 2)
    front = [r for r, m in zip(recs, pareto_mask(F), strict=True) if m]
    Ff = np.array([r.objectives for r in front])
    keep = front_sample(Ff, MAX_PARETO_TRAJECTORIES)
    return [front[i] for i in keep], int(np.flatnonzero(keep == knee_index(Ff))[0])


def write_pareto_solutions(store: RunStore, spec: ProblemSpec) -> list[Path]:
    """Re-solve the Pareto designs of an OCP run warm and write their trajectories."""

    recs = [r for r in store.records(with_warm=True) if r.success and r.warm is not None]
    front, _ = _front(recs)
    if not front:
        return []
    ev = evaluator_class(spec)(spec)
    out_dir = store.folder / "pareto"
    out_dir.mkdir(exist_ok=True)
    paths, objs = [], []
    for r in front:
        extra = r.extra or {}
        task = EvalTask(
            r.key,
            r.generation,
            r.index,
            np.asarray(r.x, float),
            r.key,
            r.warm,
            Objective(extra["w"], extra.get("eps")) if extra.get("w") is not None else None,
        )
        if "params" in extra:  # the NLP parameters of the final solve (refs, back-off)
            p = np.asarray(extra["params"], dtype=float)
        else:
            p = ev.params(task.x, task.objective)

        stored = decode_warm(task.warm, p)
        if stored.z.size != ev.ocp.nlp.n_z:
            continue
        res = ev.ocp.nlp.result_of(stored.z, p, stored.lam_x, stored.lam_g, r.status)
        sol = make_solution(ev.ocp, res)
        if not sol.success:
            continue
        m = ev.ruler.measure(sol)
        path = m.trajectory.to_csv(out_dir / f"{r.key}.csv")
        paths.append(path)
        objs.append((m.J, m.acc_max))
    if paths:
        shutil.copyfile(paths[knee_index(np.array(objs))], store.folder / "solution.csv")
    return paths


def write_ga_solutions(store: RunStore, spec: ProblemSpec) -> list[Path]:
    """Fly the Pareto designs of a GA run on the ruler and write their trajectories (the
    flights their stored J and acc_max were measured on), the knee as ``solution.csv``."""
    front, knee = _front([r for r in store.records() if r.success])
    if not front:
        return []
    ev = get_evaluator(spec)
    out_dir = store.folder / "pareto"
    out_dir.mkdir(exist_ok=True)
    trajs = ev.trajectories(np.array([r.x for r in front]), [r.key for r in front])
    paths = [t.to_csv(out_dir / f"{r.key}.csv") for r, t in zip(front, trajs, strict=True)]
    shutil.copyfile(paths[knee], store.folder / "solution.csv")
    return paths
