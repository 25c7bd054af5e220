"""NSGA-II by ask-and-tell over a session's problem (the drivers of ``ocp-nsga2``,
``ga-baseline`` and ``ga-control``), with the OCP's warm starts from the nearest
successful design of earlier generations."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from moo.evaluations.problems import FAILED_F, EvalTask, constraint_violation, pymoo_problem
from moo.evaluations.run_store import EvalRecord
from moo.evaluations.simulated import as_simulated
from ocp.landing.recipe import flight_setup

if TYPE_CHECKING:
    from moo.methods.driver import Session

__all__ = ["run_ga", "trim_design"]


def _warm_index(
    records: list[EvalRecord], before: int, lower: np.ndarray, upper: np.ndarray
) -> tuple[list[str], np.ndarray] | None:
    """The keys and normalized designs of the successful evaluations of generations
    ``< before``, sorted by key (``None``: none yet)."""
    ok = sorted((r for r in records if r.success and r.generation < before), key=lambda r: r.key)
    if not ok:
        return None
    U = np.array([(r.x - lower) / (upper - lower) for r in ok])
    return [r.key for r in ok], U


def run_ga(session: Session) -> None:
    """NSGA-II by ask-and-tell over the session's problem (ocp-nsga2, ga-baseline,
    ga-control).  With ``max_wall_s`` the loop stops after the first generation that ends
    beyond it (the budget of equal-wall-time comparisons; the generations done then depend
    on the machine); with ``max_cpu_s`` likewise after the generation whose end passes that
    CPU time of the run (:meth:`moo.evaluations.run_store.RunStore.cpu_s`: the budget of
    equal-compute comparisons)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.termination import NoTermination
    from pymoo.problems.static import StaticProblem

    s, spec = session.settings, session.spec
    problem = pymoo_problem(spec)
    algo = NSGA2(pop_size=s.pop, eliminate_duplicates=True)
    algo.setup(problem, termination=NoTermination(), seed=s.seed, verbose=False)
    lo, hi = spec.lower, spec.upper
    warm_started = session.method.warm_started
    for g in range(s.n_generations):
        pop = algo.ask()
        X = pop.get("X")
        index = _warm_index(session.store.records(), g, lo, hi) if warm_started else None
        tasks = []
        for i, x in enumerate(X):
            key, warm_key, warm = f"g{g:04d}-i{i:04d}", None, None
            if index is not None:
                keys, U = index
                d = np.sum(((x - lo) / (hi - lo) - U) ** 2, axis=1)
                warm_key = keys[int(np.argmin(d))]
                warm = session.store.warm_data(warm_key)
            tasks.append(EvalTask(key, g, i, np.asarray(x, float), warm_key, warm))
        recs = [as_simulated(r) for r in session.evaluate(tasks)]
        F = np.array([r.objectives if r.success else FAILED_F for r in recs], dtype=float)
        G = np.array([[constraint_violation(r.success, r.extra)] for r in recs])
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
        algo.tell(infills=pop)
        if s.max_wall_s and session.store.wall_s() > s.max_wall_s:
            break
        if s.max_cpu_s and session.store.cpu_s() > s.max_cpu_s:
            break


def trim_design(session: Session) -> np.ndarray:
    """``(alpha0, mach0, theta0, delta_e0)`` of the scenario's trimmed approach."""
    tr = flight_setup(session.spec.scenario()).trim
    return np.array([tr.alpha, tr.mach, tr.theta, tr.delta_e])
