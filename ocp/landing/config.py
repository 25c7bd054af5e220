"""The ``[ocp]`` and ``[solver]`` tables of a scenario: transcription, mesh, objective mode,
bounds and IPOPT settings, parsed into :class:`OCPConfig`.

The keys are declared on the dataclasses that use them: ``[ocp]`` is the union of the
tunables of :class:`OCPConfig` (transcription, mesh, objective mode, re-simulation) and of
:class:`~ocp.landing.problem.LandingOptions` (horizon, bounds, normalizations);
``[solver]`` is :class:`~ocp.solver.nlp.SolverOptions` plus the raw ``[solver.ipopt]`` and
``[solver.fatrop]`` sub-tables.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from ocp.config import (
    ConfigError,
    Key,
    field_values,
    parse_dataclass,
    parse_table,
    schema_of,
    show_value,
    tunable,
)
from ocp.landing.objective import MODES, Objective
from ocp.landing.problem import LandingOptions
from ocp.model.aircraft import Aircraft
from ocp.scenario import Scenario
from ocp.solver.nlp import SolverOptions

__all__ = ["OCPConfig", "ocp_config", "ocp_schema", "solver_schema", "with_aero_box"]


@dataclass(frozen=True)
class OCPConfig:
    """The parsed ``[ocp]`` and ``[solver]`` tables.

    Attributes
    ----------
    options
        Bounds and horizon of the landing OCP.
    transcription
        ``"hermite-simpson"``, ``"trapezoidal"`` or ``"radau"``.
    intervals, degree
        Mesh intervals N and Radau points per interval.
    mode
        Objective mode: ``"J"``, ``"acc"``, ``"weighted"`` or ``"epsilon"``.
    w
        Weight of J in ``"weighted"`` mode, -.
    eps
        Acceleration bound in ``"epsilon"`` mode, m/s^2.
    solver
        IPOPT settings.
    resim_tol_h, resim_tol_V
        Re-simulation tolerances on altitude (m) and airspeed (m/s); beyond them the mesh
        is refined.
    max_refinements
        Mesh refinement rounds.
    """

    options: LandingOptions = field(default_factory=LandingOptions)
    transcription: str = tunable(
        "hermite-simpson",
        choices=("hermite-simpson", "trapezoidal", "radau"),
        doc="collocation method",
    )
    intervals: int = tunable(100, "-", 2, 2000, doc="mesh intervals N")
    degree: int = tunable(3, "-", 1, 9, doc="Radau points per interval")
    mode: str = tunable("J", choices=MODES, doc="objective mode")
    w: float = tunable(0.5, "-", 0.0, 1.0, doc="weight of J in 'weighted' mode")
    eps: float = tunable(1.0, "m/s^2", 1e-3, 100.0, doc="acceleration bound in 'epsilon' mode")
    solver: SolverOptions = field(default_factory=SolverOptions)
    resim_tol_h: float = tunable(0.5, "m", 1e-4, 100.0, doc="re-simulation tolerance on altitude")
    resim_tol_V: float = tunable(0.1, "m/s", 1e-5, 10.0, doc="re-simulation tolerance on airspeed")
    max_refinements: int = tunable(2, "-", 0, 10, doc="mesh refinement rounds")

    @property
    def objective(self) -> Objective:
        """The configured objective: ``mode`` with its ``w`` or ``eps``."""
        return Objective.from_mode(self.mode, self.w, self.eps)


def ocp_schema() -> dict[str, Key]:
    """Keys of the ``[ocp]`` table: :class:`OCPConfig`'s and :class:`LandingOptions`'."""
    return {**schema_of(OCPConfig), **schema_of(LandingOptions)}


def solver_schema() -> dict[str, Key]:
    """Keys of the ``[solver]`` table (besides the raw ``[solver.ipopt]`` and
    ``[solver.fatrop]`` sub-tables)."""
    return schema_of(SolverOptions)


def ocp_config(scenario: Scenario) -> OCPConfig:
    """Parse the scenario's ``[ocp]`` and ``[solver]`` tables (defaults when absent)."""
    raw = scenario.raw
    o = parse_table(raw.get("ocp"), ocp_schema(), "ocp")
    solver_t = raw.get("solver", {})
    if not isinstance(solver_t, Mapping):
        raise ConfigError(f"solver: expected a table ([solver]), got {show_value(solver_t)}")
    solver_t = dict(solver_t)
    passthrough = {}
    for name, label in (("ipopt", "IPOPT"), ("fatrop", "FATROP")):
        table = solver_t.pop(name, {})
        if not isinstance(table, Mapping):
            raise ConfigError(
                f"solver.{name}: must be a table of raw {label} options, got {show_value(table)}"
            )
        passthrough[f"{name}_options"] = dict(table)
    solver = parse_dataclass(SolverOptions, solver_t, "solver", **passthrough)
    if o["V_min"] >= o["V_max"]:
        raise ConfigError(
            f"ocp.V_min: must be below ocp.V_max (V_min = {o['V_min']:g} m/s, "
            f"V_max = {o['V_max']:g} m/s)"
        )
    opts = LandingOptions(**field_values(LandingOptions, o), duration=scenario.approach.duration)
    return OCPConfig(options=opts, solver=solver, **field_values(OCPConfig, o))


def with_aero_box(options: LandingOptions, aircraft: Aircraft) -> LandingOptions:
    """Keep alpha, Mach and elevator inside the aerodynamic database's box, if any
    (``aircraft.aero_box``, set by :func:`ocp.aero.kriging_aero.database_aircraft`)."""
    box = aircraft.aero_box
    if box is None:
        return options
    return replace(options, alpha_box=box.alpha, mach_box=box.mach, delta_e_box=box.delta_e)
