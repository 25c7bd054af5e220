"""The typed result of a multiobjective run (:func:`moo.studies.runs.run_study`,
:func:`~moo.studies.runs.resume_study`), read like pymoo's ``Result``: the designs ``X``,
the objectives ``F``, the Pareto front, the records, the run folder.

It is also a read-only mapping of the run's summary (``summary.json``, the ``--json`` of
``landing-opt pareto``), so ``result["hypervolume"]`` and ``dict(result)`` work as they did
when the run functions returned that dict.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.run_store import EvalRecord, RunStore
from moo.metrics.fronts import pareto_mask

__all__ = ["OBJECTIVE_NAMES", "StudyResult", "study_result"]

#: The columns of :attr:`StudyResult.F`.
OBJECTIVE_NAMES = ("J", "acc_max")


@dataclass(frozen=True, eq=False)
class StudyResult(Mapping[str, Any]):
    """One multiobjective run, finished or stopped.

    Attributes
    ----------
    method
        The method's registry name (:data:`moo.methods.registry.METHODS`, the same names
        as ``landing-opt``'s).
    run_dir
        The run folder (``settings.json``, ``evaluations.sqlite``, ``pareto.csv``, ...).
    design_names
        Names of the columns of ``X`` (e.g. ``alpha0, mach0, theta0, delta_e0, w``).
    X
        Designs of every evaluation, (n, d), SI units (rad, -, rad, rad, then the weight
        ``w`` (-) or the bound ``eps`` (m/s^2), or the control knots); NaN where an
        evaluation stored fewer variables (the anchors of a knot method).
    F
        Objectives of every evaluation, (n, 2): J (-) and acc_max (m/s^2); NaN where an
        evaluation failed before producing them.
    success
        Whether each evaluation counts as feasible, (n,).
    front
        Row indices (into ``X``, ``F``, ``records``) of the non-dominated successful
        evaluations, sorted by J.
    records
        The evaluations as stored (:class:`moo.evaluations.run_store.EvalRecord`), in the
        order of ``X`` and ``F``.
    finished
        The run ran to its end (``False``: stopped; continue with ``resume_study``).
    summary
        The run's summary (``summary.json``): evaluations total/new/failed, n_pareto,
        hypervolume, wall_s, anchors, the gap to the exact front.
    """

    method: str
    run_dir: Path
    design_names: tuple[str, ...]
    X: np.ndarray
    F: np.ndarray
    success: np.ndarray
    front: np.ndarray
    records: tuple[EvalRecord, ...]
    finished: bool
    summary: Mapping[str, Any]

    @property
    def front_X(self) -> np.ndarray:
        """Designs of the front, (k, d)."""
        return self.X[self.front]

    @property
    def front_F(self) -> np.ndarray:
        """Objectives of the front, (k, 2): J (-), acc_max (m/s^2)."""
        return self.F[self.front]

    @property
    def front_records(self) -> tuple[EvalRecord, ...]:
        """The front's records."""
        return tuple(self.records[i] for i in self.front)

    @property
    def status(self) -> str:
        """``"finished"`` or ``"stopped"``."""
        return "finished" if self.finished else "stopped"

    @property
    def evaluations(self) -> int:
        """Evaluations in the run (successful or failed)."""
        return len(self.records)

    @property
    def hypervolume(self) -> float:
        """Normalized hypervolume of the successful evaluations, -."""
        return float(self.summary["hypervolume"])

    # Mapping of the summary: result["n_pareto"], dict(result), json_dict(result).
    def __getitem__(self, key: str) -> Any:
        return self.summary[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.summary)

    def __len__(self) -> int:
        return len(self.summary)

    def to_json(self) -> dict[str, Any]:
        """The summary as a JSON object (``summary.json``)."""
        return dict(self.summary)

    def __repr__(self) -> str:
        return (
            f"StudyResult(method={self.method!r}, run_dir={str(self.run_dir)!r}, "
            f"evaluations={self.evaluations}, front={self.front.size}, status={self.status!r})"
        )


def study_result(
    store: RunStore, method: str, design_names: tuple[str, ...], summary: Mapping[str, Any]
) -> StudyResult:
    """The :class:`StudyResult` of the run in ``store`` (open), with its ``summary``."""
    records = tuple(store.records())
    d = len(design_names)
    X = np.full((len(records), d), np.nan)
    for i, r in enumerate(records):
        x = np.asarray(r.x, dtype=float).ravel()[:d]
        X[i, : x.size] = x
    F = np.array([r.objectives for r in records], dtype=float).reshape(-1, 2)
    success = np.array([r.success for r in records], dtype=bool)
    feasible = np.where(success[:, None], F, np.nan)
    front = np.flatnonzero(pareto_mask(feasible)) if F.size else np.zeros(0, int)
    front = front[np.argsort(F[front, 0], kind="stable")]
    return StudyResult(
        method=method,
        run_dir=Path(store.folder),
        design_names=tuple(design_names),
        X=X,
        F=F,
        success=success,
        front=front,
        records=records,
        finished=store.finished,
        summary=dict(summary),
    )
