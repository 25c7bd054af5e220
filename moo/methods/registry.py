"""The methods of a multiobjective run as objects, in one registry: what each evaluates
(its problem ``kind``), whether it is seeded, how many evaluations it plans and how it
runs, and the few facts the run, the comparison, the figures and the report ask of it.
Their names are the ``method`` of ``moo.run_study`` and of ``landing-opt
pareto/baseline/sweep --method`` alike.

Methods (the ``method`` of a run)::

    ocp-nsga2       NSGA-II over (alpha0, Ma0, theta0, delta_e0, w or eps), OCP in the
                    loop, weights normalized by the anchors (moo.methods.anchors); with
                    ``exact_front`` the exact front in RUN/exact and the gap to it
    eps-sweep       epsilon-constraint sweep of the OCP at the trim (moo.methods.sweep)
    weighted-sweep  weighted-sum sweep of the OCP at the trim (moo.methods.sweep)
    ga-baseline     the paper's GA: NSGA-II over fixed-control simulations
    ga-kriging      the paper's Kriging-assisted exploration (moo.methods.baseline)
    exact           the exact front: design variables in the NLP, eps continuation
                    (moo.methods.exact_front)
    ga-control      NSGA-II over the design and the control knots, simulated
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from moo.evaluations.evaluators import get_evaluator
from moo.evaluations.simulated import remeasure
from moo.evaluations.tasks import BATCH_KINDS, Kind
from moo.methods.anchors import ANCHOR_KEYS, Anchors, run_anchors
from moo.methods.baseline import run_kriging
from moo.methods.driver import DriverSettings
from moo.methods.driver import Session as DriverSession
from moo.methods.exact_front import run_exact
from moo.methods.nsga2 import run_ga, trim_design
from moo.methods.sweep import run_sweep
from ocp.config import ConfigError


class Session(DriverSession, Protocol):
    """The session :meth:`Method.run` is given: a driver's session that also takes the
    anchors normalizing its weighted objective."""

    def use_anchors(self, anchors: Anchors | None) -> None:
        """Normalize the weighted objective of every later task by ``anchors``."""
        ...


__all__ = ["Method", "METHOD_REGISTRY", "METHODS", "method_of", "methods_in_order"]


@dataclass(frozen=True)
class Method:
    """One method of a multiobjective run.

    Attributes
    ----------
    name
        The ``method`` of ``settings.json`` and of the command line.
    kind
        The problem its evaluations solve (:class:`moo.evaluations.tasks.ProblemSpec` ``kind``).
    stochastic
        Seeded: a comparison runs it once per seed.
    drive
        Runs the method in a session (after the anchors, when it uses them).
    planned
        The evaluations it plans for the run settings, anchors aside (the progress bar's
        total).
    anchors
        Its weighted objective is normalized by the anchors, evaluated first.
    in_process
        Evaluated in the calling process (the sweeps: a chain of warm starts).
    exact_front
        May compute the exact front of its problem beside it (``RUN/exact``).
    own_budget
        Its own population and generations (``ga_pop``, ``ga_generations``); in a
        comparison it runs for the wall time of the methods setting it.
    sets_equal_wall
        A comparison's equal wall time is the median of this method's runs.
    sobol
        Its figures include the Sobol indices of the design variables.
    report_keys
        The settings the HTML report shows for it beside the common ones.
    command
        The ``landing-opt`` subcommand that runs it (``--method NAME``) and resumes it.
    """

    name: str
    kind: Kind
    stochastic: bool
    drive: Callable[[Session], None]
    planned: Callable[[DriverSettings], int]
    anchors: bool = False
    in_process: bool = False
    exact_front: bool = False
    own_budget: bool = False
    sets_equal_wall: bool = False
    sobol: bool = True
    report_keys: tuple[str, ...] = ()
    command: str = "pareto"

    @property
    def simulated(self) -> bool:
        """Time-series simulations, evaluated a population at a time in this process and
        measured again on the ruler at the end."""
        return self.kind in BATCH_KINDS

    @property
    def optimizes_design(self) -> bool:
        """The design variables are in the NLP: a stored design is the optimum, not the
        task's guess (the exact front)."""
        return self.kind == "exact"

    @property
    def warm_started(self) -> bool:
        """Its OCP evaluations are warm-started from earlier designs."""
        return self.kind == "ocp"

    @property
    def knots(self) -> bool:
        """Its design includes control knots; the flown design (the gate or the initial
        state) is each evaluation's ``extra["design"]``."""
        return self.kind == "ga-control"

    def evaluations(self, settings: DriverSettings) -> int:
        """The evaluations the run plans, the anchors included."""
        return self.planned(settings) + (len(ANCHOR_KEYS) if self.anchors else 0)

    def run(self, session: Session) -> None:
        """Run the method in ``session``: the anchors first when it uses them, the
        re-measurement of the simulations on the ruler last."""
        if self.anchors:
            session.use_anchors(run_anchors(session, trim_design(session)))
        self.drive(session)
        if self.simulated:
            remeasure(session.store, get_evaluator(session.spec))


def _epsilon_sweep(session: Session) -> None:
    run_sweep(session, "epsilon")


def _weighted_sweep(session: Session) -> None:
    run_sweep(session, "weighted")


def _sweep_points(s: DriverSettings) -> int:
    return s.evaluations or s.sweep_points


def _generations(s: DriverSettings) -> int:
    return s.n_generations * s.pop


def _kriging(s: DriverSettings) -> int:
    return s.evaluations or s.kriging_initial + s.generations * s.kriging_infill


def _exact(s: DriverSettings) -> int:
    return 2 * s.exact_starts + s.exact_points - 2 + 1  # the ends, the eps points, the nadir


#: The methods, in the order of ``landing-opt`` and of ``settings.json``'s checks.
METHOD_REGISTRY: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "ocp-nsga2",
            "ocp",
            True,
            run_ga,
            _generations,
            anchors=True,
            exact_front=True,
            sets_equal_wall=True,
            report_keys=("w_bounds",),
        ),
        Method(
            "eps-sweep",
            "ocp",
            False,
            _epsilon_sweep,
            _sweep_points,
            in_process=True,
            sobol=False,
            command="sweep",
        ),
        Method(
            "weighted-sweep",
            "ocp",
            False,
            _weighted_sweep,
            _sweep_points,
            anchors=True,
            in_process=True,
            sobol=False,
            command="sweep",
        ),
        Method("ga-baseline", "fixed-control", True, run_ga, _generations, command="baseline"),
        Method("ga-kriging", "fixed-control", True, run_kriging, _kriging, command="baseline"),
        Method("exact", "exact", False, run_exact, _exact, sobol=False),
        Method(
            "ga-control",
            "ga-control",
            True,
            run_ga,
            _generations,
            own_budget=True,
            sobol=False,
            report_keys=("ga_knots", "ga_encoding", "ga_dt_s", "max_wall_s"),
            command="baseline",
        ),
    )
}
#: The method names.
METHODS = tuple(METHOD_REGISTRY)


def method_of(name: str) -> Method:
    """The method ``name``; an unknown name: ``ConfigError`` naming the allowed ones."""
    try:
        return METHOD_REGISTRY[name]
    except (KeyError, TypeError):
        raise ConfigError(f"method {name!r} unknown; allowed {', '.join(METHODS)}") from None


def methods_in_order(by_severity: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The methods of a comparison across strengths (``{"S": object}``), in order of first
    appearance."""
    methods: list[str] = []
    for c in by_severity.values():
        methods += [m for m in c["methods"] if m not in methods]
    return methods
