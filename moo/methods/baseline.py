"""The paper's Kriging-based exploration of the fixed-control design space (``ga-kriging``).

Othman and Kanazaki explore ``(alpha0, Ma0, theta0, delta_e0)`` with Kriging models of
both objectives and a genetic algorithm maximizing their expected improvements:

1. round 0: a Latin hypercube of ``kriging_initial`` designs (seeded), each evaluated by
   the fixed-control time-series simulation
   (:class:`moo.evaluations.simulated.FixedControlEvaluator`);
2. every round ``r >= 1``: fit :class:`surrogate.Kriging` models of ``log10 J`` (J spans
   decades; ``[moo] kriging_log_J = false`` models J itself) and of ``acc_max`` on all
   successful samples (in key order, so the fit is reproducible); run NSGA-II (pop
   ``pop``, ``kriging_generations`` generations, seed ``seed + r``) maximizing the two
   expected improvements; add ``kriging_infill`` designs spread evenly along the EI front
   (sorted by the EI of J), skipping near-duplicates of existing samples; evaluate them.

Crashed designs (ground contact before the end of the horizon, ``docs/guides/moo.md``) are
infeasible, never a large J.  A third Kriging model, of the *crash margin* ``c`` (the
fraction of the horizon not flown for a crash, ``-h_min / h0`` for a flight that lands its
horizon: ``c <= 0`` is feasible), is fitted on every sample; each EI is multiplied by the
probability of feasibility ``P(c <= 0) = Phi(-mu_c / s_c)`` (Schonlau's constrained EI).
While fewer than 3 samples are feasible there is nothing to improve on: the round adds the
designs most likely to survive (NSGA-II on ``-P(c <= 0)``, spread along the front).

The plain GA baseline (``ga-baseline``) is NSGA-II over the same simulations, run by
:func:`moo.methods.nsga2.run_ga`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize
from scipy.stats import norm

from moo.evaluations.problems import EvalTask
from moo.evaluations.run_store import EvalRecord
from moo.evaluations.simulated import as_simulated
from moo.metrics.sensitivity import fit_objective_models
from surrogate import Kriging, expected_improvement, latin_hypercube

if TYPE_CHECKING:
    from moo.methods.driver import Session

__all__ = [
    "run_kriging",
    "fit_objective_models",
    "fit_margin_model",
    "crash_margin",
    "select_infill",
]


def crash_margin(record: EvalRecord, h0: float) -> float:
    """``c`` of a record (see the module docstring): > 0 crashed, <= 0 feasible."""
    extra = record.extra or {}
    if record.success:
        return -float(extra.get("h_min", 0.0)) / h0
    return float(extra.get("violation", 1.0))


def fit_margin_model(
    records: list[EvalRecord], lower: np.ndarray, upper: np.ndarray, h0: float, seed: int = 0
) -> Kriging:
    """Kriging of the crash margin ``c`` on all records (key order)."""
    recs = sorted(records, key=lambda r: r.key)
    X = np.array([r.x for r in recs])
    c = np.array([crash_margin(r, h0) for r in recs])
    X, keep = np.unique(X, axis=0, return_index=True)
    model = Kriging("gaussian", bounds=np.column_stack([lower, upper]), n_starts=2, seed=seed)
    return model.fit(X, c[keep])


def _feasibility(margin: Kriging, X: np.ndarray) -> np.ndarray:
    """``P(c <= 0)`` under the Kriging model of the crash margin."""
    mu, sd = margin.predict(X, return_std=True)
    mu, sd = np.ravel(mu), np.ravel(sd)
    return norm.cdf(-mu / np.maximum(sd, 1e-12))


def _ei_problem(
    model: Kriging | None,
    f_min: np.ndarray | None,
    margin: Kriging,
    lower: np.ndarray,
    upper: np.ndarray,
) -> Problem:
    """Maximize both constrained EIs, or (``model is None``) the feasibility alone."""

    class EIProblem(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=lower.size, n_obj=2, xl=lower, xu=upper)

        def _evaluate(self, X, out, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003
            pof = _feasibility(margin, X)
            if model is None:
                out["F"] = -np.column_stack([pof, pof])
                return
            mean, std = model.predict(X, return_std=True)
            ei = [expected_improvement(mean[:, k], std[:, k], float(f_min[k])) for k in (0, 1)]
            out["F"] = -np.column_stack(ei) * pof[:, None]

    return EIProblem()


def select_infill(
    candidates: np.ndarray,
    scores: np.ndarray,
    existing: np.ndarray,
    n: int,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 1e-3,
) -> np.ndarray:
    """Up to ``n`` candidates spread evenly along the EI front, none within ``tol``
    (normalized distance) of ``existing`` or of each other."""
    width = upper - lower
    order = np.argsort(scores[:, 0], kind="stable")
    C = candidates[order]
    picks = np.unique(np.round(np.linspace(0, len(C) - 1, min(n, len(C)))).astype(int))
    rest = [i for i in range(len(C)) if i not in set(picks.tolist())]
    chosen: list[np.ndarray] = []
    ref = [(e - lower) / width for e in existing]
    for i in [*picks.tolist(), *rest]:
        u = (C[i] - lower) / width
        if all(np.linalg.norm(u - r) > tol for r in ref):
            chosen.append(C[i])
            ref.append(u)
        if len(chosen) == n:
            break
    return np.array(chosen).reshape(-1, lower.size)


def run_kriging(session: Session) -> None:
    """The Kriging-assisted exploration in ``session`` (finished samples are read back).
    With ``max_cpu_s`` no round starts once the run's CPU time
    (:meth:`moo.evaluations.run_store.RunStore.cpu_s`, the model fits included) has passed it."""
    s, spec = session.settings, session.spec
    h0 = float(spec.scenario().approach.h0)
    lo, hi = spec.lower, spec.upper
    n0, n_add = s.kriging_initial, s.kriging_infill
    if s.evaluations:
        rounds = max(0, math.ceil((s.evaluations - n0) / n_add))
    else:
        rounds = s.generations
    X0 = latin_hypercube(n0, np.column_stack([lo, hi]), seed=s.seed)
    session.evaluate([EvalTask(f"g0000-i{i:04d}", 0, i, x) for i, x in enumerate(X0)])
    for r in range(1, rounds + 1):
        if s.max_cpu_s and session.store.cpu_s() > s.max_cpu_s:
            break  # the CPU budget of an equal-compute comparison: its own loop stops
        recs = [as_simulated(q) for q in session.store.records()]
        n_left = (s.evaluations - len(recs)) if s.evaluations else n_add
        if n_left <= 0:
            break
        margin = fit_margin_model(recs, lo, hi, h0, seed=s.seed)
        if sum(r.success for r in recs) >= 3:
            model, Y = fit_objective_models(recs, lo, hi, s.kriging_log_J, seed=s.seed)
            f_min = Y.min(axis=0)
        else:
            model, f_min = None, None
        res = minimize(
            _ei_problem(model, f_min, margin, lo, hi),
            NSGA2(pop_size=s.pop),
            ("n_gen", s.kriging_generations),
            seed=s.seed + r,
            verbose=False,
        )
        cand = np.atleast_2d(res.X)
        scores = np.atleast_2d(res.F)
        existing = np.array([q.x for q in recs])
        new = select_infill(cand, scores, existing, min(n_add, n_left), lo, hi)
        if new.shape[0] == 0:  # EI front collapsed on existing samples: explore randomly
            rng = np.random.default_rng(s.seed + r)
            new = lo + rng.random((min(n_add, n_left), lo.size)) * (hi - lo)
        session.evaluate(
            [EvalTask(f"g{r:04d}-i{i:04d}", r, i, np.asarray(x, float)) for i, x in enumerate(new)]
        )
