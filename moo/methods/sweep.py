"""Control-optimal fronts at fixed initial conditions (the trim of the scenario's approach).

Epsilon-constraint sweep (``eps-sweep``), ``n`` evaluations:

1. ``anchor-J``: minimize J alone (``w = 1``, no bound) -> ``acc_J``, the acceleration of
   the J-optimal approach;
2. ``anchor-acc``: minimize acc_max alone (``w = 0``) -> ``acc_min``;
3. ``eps-0000 .. eps-{n-3}``: minimize J subject to ``acc(t) <= eps_k`` for ``eps_k``
   spaced evenly from ``acc_J`` down to ``acc_min (1 + 1e-3)`` (the first point excluded),
   each warm-started from the previous point of the sweep.

Every point of the sweep is Pareto-optimal for the OCP from the trim (J minimal for its
acceleration bound), also in the non-convex parts of the front.

Weighted-sum sweep (``weighted-sweep``): first the three anchors (:mod:`moo.methods.anchors`),
then minimize ``w J / J_range + (1 - w) acc_max / acc_range`` (the anchors' ranges) for
``n`` weights from 1 down to ``W_LAST = 1e-3``, warm-started along the sweep.  The last
weight is not 0: at ``w = 0`` J is free and the optimum only weakly Pareto-optimal (J of
1e3 where the front ends near 36).  It only finds points on the convex hull of the front:
where the front is not convex, weights jump across it and the points bunch (compare the
two in ``landing-opt compare``).

The sweeps are a chain of warm starts, so they run sequentially in this process
(``--workers`` and ``--scheduler`` do not apply).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from moo.evaluations.evaluators import get_evaluator
from moo.evaluations.tasks import chained_task
from ocp.landing.objective import Objective

if TYPE_CHECKING:
    from moo.methods.driver import Session

__all__ = ["run_sweep", "eps_grid", "weight_grid", "W_LAST"]


def eps_grid(acc_J: float, acc_min: float, n: int) -> np.ndarray:
    """The ``n`` epsilon values (m/s^2) below ``acc_J`` down to just above ``acc_min``."""
    if n < 1:
        raise ValueError(f"n = {n} must be at least 1")
    lo = acc_min * (1.0 + 1e-3)
    hi = max(acc_J, lo)
    return np.linspace(hi, lo, n + 1)[1:]


W_LAST = 1e-3  # the last weight of the weighted sweep (w = 0 leaves J free)


def weight_grid(n: int) -> np.ndarray:
    """``n`` weights of J from 1 down to :data:`W_LAST`."""
    if n < 2:
        raise ValueError(f"n = {n} must be at least 2")
    return np.linspace(1.0, W_LAST, n)


def run_sweep(session: Session, kind: Literal["epsilon", "weighted"]) -> None:
    """Run the sweep of ``kind`` in ``session`` (finished points are read back)."""
    s = session.settings
    n = s.evaluations or s.sweep_points
    ev = get_evaluator(session.spec)
    tr = ev.trim
    store = session.store
    if kind == "weighted":
        prev = None
        for i, w in enumerate(weight_grid(n)):
            x = np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e, w])
            (prev,) = session.evaluate(
                [chained_task(f"w-{i:04d}", i, 0, x, prev, store, objective=Objective.weighted(w))]
            )
        return
    if n < 3:
        raise ValueError(f"the epsilon sweep needs at least 3 points, got {n}")
    x1 = np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e, 1.0])
    x0 = np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e, 0.0])
    (aJ,) = session.evaluate(
        [chained_task("anchor-J", 0, 0, x1, None, store, objective=Objective.j_only())]
    )
    (aA,) = session.evaluate(
        [chained_task("anchor-acc", 0, 1, x0, aJ, store, objective=Objective.acc_only())]
    )
    if not (aJ.success and aA.success):
        return  # both recorded as failed; nothing to sweep between
    prev = aJ
    for k, eps in enumerate(eps_grid(aJ.acc_max, aA.acc_max, n - 2)):
        (rec,) = session.evaluate(
            [
                chained_task(
                    f"eps-{k:04d}", 1 + k, 0, x1, prev, store, objective=Objective.bound(float(eps))
                )
            ]
        )
        prev = rec if rec.success else prev
