"""The exact front of the landing problem: design variables inside the NLP, an
epsilon-constraint continuation from the J-only end to the acc-only end.

``landing-opt pareto --method exact [--points N]`` (method ``exact``), ``N`` points:

1. the two ends, each from ``exact_starts`` starting designs (the design box's centre,
   then seeded uniform draws), keeping the best: ``end-J`` minimizes J over the design and
   the controls (``w = 1``), ``end-acc`` minimizes acc_max (``w = 0``); an acc end that
   IPOPT declares infeasible at a feasible point still sets where the eps grid ends
   (:func:`_feasible_stop`), without being a point of the front;
2. ``N - 2`` epsilon points, ``eps`` spaced evenly from the J-end's acc_max down to
   ``acc_min + 2 %`` of the range: minimize J subject to ``acc(t) <= eps``.  The last
   2 % are left to the acc end: at 1.02 acc_min one point ran into IPOPT's iteration
   limit, and the bound still held only in part on the ruler (the acceleration between
   the collocation points is of the bound's size).
   The list is cut in two continuation chains, one from each end towards the middle,
   warm-started along the chain; each step is queued as soon as the one it starts from
   is done (:meth:`moo.studies.session.Session.evaluate_chained`), so the chains and the
   nadir share the workers without waiting for one another.

3. ``nadir``: the nadir of J, solved: minimize J subject to ``acc(t) <= 1.02 acc_min``
   (:data:`moo.methods.anchors.NADIR_EPS_FACTOR`, the anchors' rule), warm from the acc
   chain's first point (the grid's lowest bound) along halvings of the bound
   (:func:`nadir_path`), queued beside the chains once that point is done.  The acc
   end's own J is arbitrary (J has no weight there), so the front's extent in J is the
   nadir's J, not the acc end's (:func:`exact_reference`).

Every point is measured on the ruler (:mod:`ocp.landing.ruler`), the epsilon bound backed
off where the fine grid exceeds it.  Every eps point is Pareto-optimal for the problem
(NSGA-II's four design variables plus the optimal controls) up to local optimality: an
NSGA-II design that dominates a point of this front marks a local optimum of the
continuation (:func:`front_gap`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from moo.evaluations.problems import EvalTask, chained_task
from moo.evaluations.run_store import EvalRecord
from moo.methods.anchors import NADIR_EPS_FACTOR
from moo.metrics.fronts import igd_points, pareto_mask
from ocp.landing.objective import Objective

if TYPE_CHECKING:
    from moo.methods.driver import Session

__all__ = [
    "run_exact",
    "exact_eps_grid",
    "FrontGap",
    "front_gap",
    "start_designs",
    "ExactReference",
    "exact_reference",
    "NADIR_KEY",
    "nadir_path",
]

#: The key of the exact front's nadir solve.
NADIR_KEY = "nadir"


END_MARGIN = 0.02  # the eps grid stops this fraction of the acc range above acc_min


def exact_eps_grid(acc_J: float, acc_min: float, n: int) -> np.ndarray:
    """The ``n`` bounds (m/s^2) from below ``acc_J`` down to ``acc_min + 2 %`` of the
    range (and at least ``1.02 acc_min``)."""
    if n < 1:
        raise ValueError(f"the exact front needs at least 3 points, got {n + 2}")
    lo = max(acc_min + END_MARGIN * (acc_J - acc_min), acc_min * NADIR_EPS_FACTOR)
    hi = max(acc_J, lo)
    return np.linspace(hi, lo, n + 1)[1:]


def start_designs(lower: np.ndarray, upper: np.ndarray, k: int, seed: int) -> np.ndarray:
    """``k`` starting designs: the box centre, then uniform draws (seeded); (k, 4)."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    rng = np.random.default_rng(seed)
    rows = [0.5 * (lo + hi)] + [lo + rng.random(4) * (hi - lo) for _ in range(k - 1)]
    return np.array(rows)


def _best(recs: list[EvalRecord], objective: int) -> EvalRecord | None:
    ok = [r for r in recs if r.success]
    return min(ok, key=lambda r: (r.objectives[objective], r.key)) if ok else None


#: The largest constraint violation of the NLP (its scaled rows) at which a solve that
#: IPOPT ends as locally infeasible still stands at a flyable point.
FEASIBLE_STOP_VIOLATION = 1e-6


def _feasible_stop(recs: list[EvalRecord]) -> EvalRecord | None:
    """The acc end that bounds the continuation when no acc-only solve succeeded: the one
    (least acc_max) that IPOPT ended as ``Infeasible_Problem_Detected`` at a point that is
    feasible, on the NLP (violation at most :data:`FEASIBLE_STOP_VIOLATION`) and on the
    ruler.  Where the least acceleration is small (still air, a weak burst) the rows
    ``acc^2 - a_max^2 <= 0`` lose their gradient in ``a_max`` as it tends to 0, and IPOPT
    stops there, declaring the problem infeasible.  The point stays a failed evaluation
    (no point of the front); only its acc_max sets the eps grid's lower end and the
    nadir's bound."""
    ok = [
        r
        for r in recs
        if not r.success
        and r.status == "Infeasible_Problem_Detected"
        and np.isfinite(r.acc_max)
        and float((r.extra or {}).get("max_violation", np.inf)) <= FEASIBLE_STOP_VIOLATION
        and bool((r.extra or {}).get("ruler_feasible", False))
    ]
    return min(ok, key=lambda r: (r.acc_max, r.key)) if ok else None


def run_exact(session: Session) -> None:
    """Run (or read back) the exact front in ``session`` (see the module docstring)."""
    s, store = session.settings, session.store
    box = s.box
    starts = start_designs(box.lower_array, box.upper_array, s.exact_starts, s.seed)
    ends = []
    for i, d in enumerate(starts):
        ends.append(
            chained_task(
                f"end-J-{i:02d}", 0, i, np.append(d, 1.0), None, store, objective=Objective.j_only()
            )
        )
        ends.append(
            chained_task(
                f"end-acc-{i:02d}",
                0,
                100 + i,
                np.append(d, 0.0),
                None,
                store,
                objective=Objective.acc_only(),
            )
        )
    recs = session.evaluate(ends)
    end_J = _best(recs[0::2], 0)
    end_acc = _best(recs[1::2], 1) or _feasible_stop(recs[1::2])
    if end_J is None or end_acc is None:
        return  # recorded as failed; nothing to continue between
    eps_nadir = float(end_acc.acc_max * NADIR_EPS_FACTOR)
    eps = exact_eps_grid(end_J.acc_max, end_acc.acc_max, s.exact_points - 2)
    half = (eps.size + 1) // 2
    chains = {
        "J": list(range(half)),  # from the J end down
        "acc": list(range(eps.size - 1, half - 1, -1)),  # from the acc end up
    }
    guess = np.append(starts[0], 1.0)
    prev = {"J": end_J, "acc": end_acc}
    place: dict[str, tuple[str, int]] = {}  # key -> (chain, position in it)

    def step(side: str, i: int) -> EvalTask:
        k = chains[side][i]
        x = guess.copy()
        x[4] = eps[k]
        key = f"eps-{k:04d}"
        place[key] = (side, i)
        return chained_task(key, 1 + i, k, x, prev[side], store, objective=Objective.bound(eps[k]))

    def nadir() -> EvalTask:
        # from the acc chain's first point, the lowest bound of the grid (the acc end
        # itself when there is none)
        return _nadir_task(starts[0], eps_nadir, prev["acc"], end_acc, store)

    def then(rec: EvalRecord) -> list[EvalTask]:
        if rec.key not in place:  # the nadir: nothing follows it
            return []
        side, i = place[rec.key]
        if rec.success:
            prev[side] = rec
        new = [step(side, i + 1)] if i + 1 < len(chains[side]) else []
        if side == "acc" and i == 0:
            new.append(nadir())
        return new

    first = [step(side, 0) for side in ("J", "acc") if chains[side]]
    session.evaluate_chained(first if chains["acc"] else [*first, nadir()], then)


#: The ratio of the bounds of the nadir's continuation (:func:`nadir_path`).
NADIR_PATH_RATIO = 0.5


def nadir_path(eps_from: float | None, eps_nadir: float) -> tuple[float, ...]:
    """The bounds (m/s^2) solved in turn between a start at the bound ``eps_from`` and the
    nadir's ``eps_nadir``: halving from ``eps_from``, down to and without ``eps_nadir``
    (none without a start bound).  Straight from the lowest grid point, far above the
    nadir's bound on the default scenario, the nadir took many times the IPOPT
    iterations it takes along the halvings."""
    if eps_from is None or not eps_from > eps_nadir > 0.0:
        return ()
    n = int(np.ceil(np.log(eps_from / eps_nadir) / np.log(1.0 / NADIR_PATH_RATIO))) - 1
    return tuple(float(eps_from * NADIR_PATH_RATIO ** (i + 1)) for i in range(max(n, 0)))


def _nadir_task(
    design: np.ndarray,
    eps_nadir: float,
    prev: EvalRecord,
    end_acc: EvalRecord,
    store,  # noqa: ANN001
) -> EvalTask:
    """The nadir solve, warm from ``prev`` along :func:`nadir_path`; no back-off of its
    bound below the acc end's acceleration at the constraint points."""
    x_nadir = np.append(design, eps_nadir)
    src_eps = (prev.extra or {}).get("eps") if prev.success else None
    floor = (end_acc.extra or {}).get("acc_max_ocp")
    task = chained_task(
        NADIR_KEY, 0, 200, x_nadir, prev, store, objective=Objective.bound(eps_nadir)
    )
    return replace(
        task,
        eps_path=nadir_path(src_eps, eps_nadir),
        acc_floor=None if floor is None else float(floor),
    )


@dataclass(frozen=True)
class FrontGap:
    """How far a front lies from the exact front.

    Attributes
    ----------
    igd
        Inverted generational distance to the exact front's non-dominated points, both
        objectives scaled linearly to [0, 1] over the exact front's extent (its ends), -.
    dominating
        Keys of the evaluations that dominate some point of the exact front (each marks a
        local optimum of the continuation).
    """

    igd: float
    dominating: tuple[str, ...]


def front_gap(records: list[EvalRecord], exact: list[EvalRecord]) -> FrontGap:
    """IGD of ``records`` to the exact front of ``exact``, and the designs dominating it."""
    ok = [r for r in records if r.success]
    F = np.array([r.objectives for r in ok]).reshape(-1, 2)
    E = np.array([r.objectives for r in exact if r.success]).reshape(-1, 2)
    if E.shape[0] == 0:
        return FrontGap(float("inf"), ())
    E = E[pareto_mask(E)]
    dominating = tuple(
        r.key
        for r, f in zip(ok, F, strict=True)
        if np.any(np.all(f <= E, axis=1) & np.any(f < E, axis=1))
    )
    lo, span = E.min(axis=0), np.maximum(np.ptp(E, axis=0), 1e-12)
    value = igd_points((F - lo) / span, (E - lo) / span) if F.size else float("inf")
    return FrontGap(value, dominating)


@dataclass(frozen=True)
class ExactReference:
    """The exact front as the reference of an IGD, with its ideal and nadir points.

    Attributes
    ----------
    front
        The non-dominated exact points, shape (n, 2) ``(J, acc_max)``; without the acc
        end (its J is arbitrary) when the nadir was solved.
    ideal
        ``(J of the J end, acc_max of the acc end)``.
    nadir
        ``(J of the nadir solve, acc_max of the J end)``; without a nadir solve the
        largest J and acc_max of the front (the acc end's J: labelled by
        ``nadir_solved``).
    nadir_solved
        The J of the nadir comes from its own solve.
    """

    front: np.ndarray
    ideal: tuple[float, float]
    nadir: tuple[float, float]
    nadir_solved: bool

    def scale(self, F: np.ndarray) -> np.ndarray:
        """``F`` (n, 2) mapped linearly so that the ideal is (0, 0) and the nadir (1, 1)."""
        lo = np.asarray(self.ideal)
        span = np.maximum(np.asarray(self.nadir) - lo, 1e-12 * np.maximum(np.abs(lo), 1.0))
        return (np.asarray(F, float).reshape(-1, 2) - lo) / span


def exact_reference(exact: list[EvalRecord]) -> ExactReference | None:
    """The reference of the exact run's records ``exact`` (``None``: no feasible point, or
    a front of one point, which has no extent to scale by)."""
    ok = [r for r in exact if r.success]
    if not ok:
        return None
    nadir = next((r for r in ok if r.key == NADIR_KEY), None)
    pts = [r for r in ok if nadir is None or not r.key.startswith("end-acc")]
    E = np.array([r.objectives for r in pts]).reshape(-1, 2)
    E = E[pareto_mask(E)]
    acc_min = float(min(r.acc_max for r in ok))
    ideal = (float(E[:, 0].min()), acc_min)
    if nadir is not None:
        E = E[E[:, 0] <= nadir.J * (1 + 1e-12)]
        ref = ExactReference(E, ideal, (float(nadir.J), float(E[:, 1].max())), True)
    else:
        ref = ExactReference(E, ideal, (float(E[:, 0].max()), float(E[:, 1].max())), False)
    if E.shape[0] < 2 or not all(n > i for n, i in zip(ref.nadir, ref.ideal, strict=True)):
        return None
    return ref
