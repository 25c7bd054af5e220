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
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.evaluators import get_evaluator
from moo.evaluations.problems import ProblemSpec, decode_warm
from moo.evaluations.run_store import EvalRecord, RunStore
from moo.metrics.fronts import pareto_mask
from moo.runtime import unit_of_work
from moo.runtime.executors import Executor, SerialExecutor
from ocp.landing.objective import Objective
from ocp.landing.solution import make_solution

__all__ = [
    "MAX_PARETO_TRAJECTORIES",
    "SolutionFile",
    "SolutionTask",
    "front_sample",
    "knee_index",
    "solution_task",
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


@dataclass(frozen=True)
class SolutionTask:
    """The trajectory of one finished OCP evaluation (a work unit of the runtime):
    its stored solution unpacked and flown on the ruler.

    Attributes
    ----------
    key
        The evaluation's key (the file is ``RUN/pareto/<key>.csv``).
    x, objective
        Its design and objective (``None``: the evaluator's weighted one of ``x``).
    warm
        Its stored primal/dual solution (:func:`moo.evaluations.problems.decode_warm`).
    params
        The NLP parameters of its final solve, or ``None`` to rebuild them from ``x``.
    status
        IPOPT's status of that solve.
    """

    key: str
    x: np.ndarray
    objective: Objective | None
    warm: bytes
    params: np.ndarray | None
    status: str

    def failed(self, reason: str, time_s: float, extra: Mapping[str, Any]) -> SolutionFile:
        """No trajectory: the task raised or lost its worker (``reason``), a defect."""
        return SolutionFile(self.key, None, float("nan"), float("nan"), reason, error=True)

    def skipped(self, reason: str) -> SolutionFile:
        """No trajectory, for ``reason``: the stored solution has none to give."""
        return SolutionFile(self.key, None, float("nan"), float("nan"), reason)


@dataclass(frozen=True)
class SolutionFile:
    """A :class:`SolutionTask`'s result: the trajectory's CSV text (``None`` when there
    is none: a stored solution of another NLP size, a failed unpacking, or ``error``) and
    its J and acc_max (m/s^2) on the ruler; the writing process saves the text, so
    workers on other machines need no access to the run folder.  ``error``: the task
    raised or its worker was lost (``reason`` says which)."""

    key: str
    csv: str | None
    J: float
    acc_max: float
    reason: str = ""
    error: bool = False

    @property
    def ok(self) -> bool:
        return self.csv is not None


@unit_of_work
def solution_task(spec: ProblemSpec, task: SolutionTask) -> SolutionFile:
    """Fly ``task``'s stored solution on the ruler, in this process's evaluator of
    ``spec`` (built on first use: on a run's workers, the one that solved it)."""
    ev = get_evaluator(spec)
    p = ev.params(task.x, task.objective) if task.params is None else task.params
    stored = decode_warm(task.warm, p)
    if stored.z.size != ev.ocp.nlp.n_z:
        return task.skipped(f"stored solution of {stored.z.size} variables")
    res = ev.ocp.nlp.result_of(stored.z, p, stored.lam_x, stored.lam_g, task.status)
    sol = make_solution(ev.ocp, res)
    if not sol.success:
        return task.skipped(f"solution unpacked as failed: {res.status}")
    m = ev.ruler.measure(sol)
    return SolutionFile(task.key, m.trajectory.csv_text(), float(m.J), float(m.acc_max))


def _solution_task(r: EvalRecord) -> SolutionTask:
    extra = r.extra or {}
    objective = Objective(extra["w"], extra.get("eps")) if extra.get("w") is not None else None
    # the NLP parameters of the final solve (refs, back-off), when the record keeps them
    params = np.asarray(extra["params"], dtype=float) if "params" in extra else None
    return SolutionTask(r.key, np.asarray(r.x, float), objective, r.warm, params, r.status)


def write_pareto_solutions(
    store: RunStore, spec: ProblemSpec, executor: Executor | None = None
) -> list[Path]:
    """Write the trajectories of the Pareto designs of an OCP run (their stored solutions
    flown on the ruler, :func:`solution_task`), on ``executor``'s workers (default: this
    process), the knee as ``solution.csv``."""
    recs = [r for r in store.records(with_warm=True) if r.success and r.warm is not None]
    front, _ = _front(recs)
    if not front:
        return []
    out_dir = store.folder / "pareto"
    out_dir.mkdir(exist_ok=True)
    done = {
        f.key: f
        for f in (executor or SerialExecutor()).run(
            spec, [_solution_task(r) for r in front], solution_task
        )
    }
    paths, objs = [], []
    broken = [f for f in done.values() if f.error]
    if broken:  # a defect, not a design without a trajectory: say which and why
        raise RuntimeError(f"trajectory of {broken[0].key}: {broken[0].reason}")
    for r in front:  # the front's order, whatever order the workers finished in
        f = done.get(r.key)
        if f is None or not f.ok:
            continue
        path = out_dir / f"{r.key}.csv"
        with path.open("w", newline="") as fh:
            fh.write(f.csv)
        paths.append(path)
        objs.append((f.J, f.acc_max))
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
