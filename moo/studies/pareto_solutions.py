"""Optimal trajectories of a run's Pareto designs, written for validation and plots.

Each finished OCP evaluation stores its own primal/dual solution, so the trajectory of a
Pareto design is recovered by re-solving its NLP warm from that solution (a few IPOPT
iterations) — nothing is approximated.  Written as ``RUN/pareto/<key>.csv`` (Trajectory
CSVs); ``RUN/solution.csv`` is the knee of the front (the design closest to the ideal
point in rank-normalized objectives).  ``landing-opt validate RUN [--all]`` replays them
in JSBSim.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from moo.metrics import pareto_mask
from moo.problems import EvalTask, OCPEvaluator, ProblemSpec, decode_warm
from moo.store import RunStore
from ocp.landing.solution import make_solution

__all__ = ["write_pareto_solutions", "knee_index"]

OCP_METHODS = ("ocp-nsga2", "eps-sweep", "weighted-sweep")


def knee_index(F: np.ndarray) -> int:
    """Index of the point closest to the ideal point, objectives normalized by rank."""
    F = np.asarray(F, dtype=float)
    ranks = np.argsort(np.argsort(F, axis=0), axis=0) / max(len(F) - 1, 1)
    return int(np.argmin(np.hypot(ranks[:, 0], ranks[:, 1])))


def write_pareto_solutions(store: RunStore, spec: ProblemSpec) -> list[Path]:
    """Re-solve the Pareto designs of an OCP run warm and write their trajectories."""

    recs = [r for r in store.records(with_warm=True) if r.success and r.warm is not None]
    if not recs:
        return []
    F = np.array([r.objectives for r in recs]).reshape(-1, 2)
    front = [r for r, m in zip(recs, pareto_mask(F), strict=True) if m]
    ev = OCPEvaluator(spec)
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
            extra.get("w"),
            extra.get("eps"),
        )
        p = ev.params(task.x, w=task.w, eps=task.eps)

        res = ev.ocp.solve(p, warm=decode_warm(task.warm, p))
        sol = make_solution(ev.ocp, res)
        if not sol.success:
            continue
        path = sol.trajectory.to_csv(out_dir / f"{r.key}.csv")
        paths.append(path)
        objs.append((sol.J, sol.acc_max))
    if paths:
        shutil.copyfile(paths[knee_index(np.array(objs))], store.folder / "solution.csv")
    return paths
