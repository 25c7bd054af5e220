"""The ``[ocp]`` and ``[solver]`` tables of a scenario: transcription, mesh, objective mode,
bounds and IPOPT settings, parsed into :class:`OCPConfig`."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from ocp.config import ConfigError, Key, parse_table
from ocp.landing.problem import LandingOptions
from ocp.model.aircraft import Aircraft
from ocp.scenario import Scenario
from ocp.solver.nlp import SolverOptions

__all__ = ["OCPConfig", "ocp_config", "with_aero_box"]

_OCP_KEYS = {
    "transcription": Key(
        "hermite-simpson", kind="str", choices=("hermite-simpson", "trapezoidal", "radau")
    ),
    "intervals": Key(50, "-", 2, 2000, kind="int", doc="mesh intervals N"),
    "degree": Key(3, "-", 1, 9, kind="int", doc="Radau degree"),
    "horizon": Key("time", kind="str", choices=("time", "distance")),
    "distance": Key(4000.0, "m", 10.0, 1e6, doc="distance to fly in 'distance' mode"),
    "h_floor": Key(15.0, "m", -100.0, 3000.0, doc="altitude floor"),
    "V_min": Key(55.0, "m/s", 1.0, 400.0),
    "V_max": Key(110.0, "m/s", 1.0, 400.0),
    "mode": Key("J", kind="str", choices=("J", "acc", "weighted", "epsilon")),
    "w": Key(0.5, "-", 0.0, 1.0, doc="weight of J in 'weighted' mode"),
    "eps": Key(1.0, "m/s", 1e-3, 100.0, doc="acceleration bound in 'epsilon' mode, m/s^2"),
    "J_ref": Key(1e4, "-", 1e-9, 1e12, doc="normalization of J"),
    "acc_ref": Key(1.0, "-", 1e-6, 100.0, doc="normalization of acc_max, m/s^2"),
    "rate_regularization": Key(1e-4, "-", 0.0, 10.0),
    "resim_tol_h": Key(0.5, "m", 1e-4, 100.0, doc="re-simulation tolerance on altitude"),
    "resim_tol_V": Key(0.1, "m/s", 1e-5, 10.0, doc="re-simulation tolerance on airspeed"),
    "max_refinements": Key(2, "-", 0, 10, kind="int", doc="mesh refinement rounds"),
}
_SOLVER_KEYS = {
    "max_iter": Key(1000, "-", 1, 100000, kind="int"),
    "tol": Key(1e-7, "-", 1e-14, 1e-2),
    "print_level": Key(0, "-", 0, 12, kind="int"),
    "symbolic": Key("MX", kind="str", choices=("MX", "SX")),
    "jit": Key(
        "auto", kind="str", choices=("auto", "on", "off"), doc="compile the per-point model"
    ),
}


@dataclass(frozen=True)
class OCPConfig:
    """The parsed ``[ocp]`` and ``[solver]`` tables."""

    options: LandingOptions
    transcription: str
    intervals: int
    degree: int
    mode: str
    w: float
    eps: float
    solver: SolverOptions
    resim_tol_h: float = 0.5
    resim_tol_V: float = 0.1
    max_refinements: int = 2

    def weight_and_eps(self) -> tuple[float, float | None]:
        """``(w, eps)`` NLP parameters of the configured objective mode."""
        if self.mode == "J":
            return 1.0, None
        if self.mode == "acc":
            return 0.0, None
        if self.mode == "weighted":
            return self.w, None
        return 1.0, self.eps


def ocp_config(scenario: Scenario) -> OCPConfig:
    """Parse the scenario's ``[ocp]`` and ``[solver]`` tables (defaults when absent)."""
    raw = scenario.raw
    o = parse_table(raw.get("ocp"), _OCP_KEYS, "ocp")
    solver_t = dict(raw.get("solver", {}))
    ipopt = solver_t.pop("ipopt", {})
    if not isinstance(ipopt, Mapping):
        raise ConfigError("solver.ipopt: must be a table of raw IPOPT options")
    s = parse_table(solver_t, _SOLVER_KEYS, "solver")
    if o["V_min"] >= o["V_max"]:
        raise ConfigError("ocp.V_min: must be below ocp.V_max")
    ap = scenario.approach
    opts = LandingOptions(
        horizon=o["horizon"],
        duration=ap.duration,
        distance=o["distance"],
        h_floor=o["h_floor"],
        V_min=o["V_min"],
        V_max=o["V_max"],
        rate_regularization=o["rate_regularization"],
        J_ref=o["J_ref"],
        acc_ref=o["acc_ref"],
    )
    solver = SolverOptions(
        max_iter=s["max_iter"],
        tol=s["tol"],
        print_level=s["print_level"],
        symbolic=s["symbolic"],
        jit={"auto": None, "on": True, "off": False}[s["jit"]],
        ipopt_options=dict(ipopt),
    )
    return OCPConfig(
        opts,
        o["transcription"],
        o["intervals"],
        o["degree"],
        o["mode"],
        o["w"],
        o["eps"],
        solver,
        o["resim_tol_h"],
        o["resim_tol_V"],
        o["max_refinements"],
    )


def with_aero_box(options: LandingOptions, aircraft: Aircraft) -> LandingOptions:
    """Keep alpha, Mach and elevator inside the aerodynamic database's box, if any."""
    box = aircraft.metadata.get("aero_box") if aircraft.metadata else None
    if box is None:
        return options
    return replace(options, alpha_box=box.alpha, mach_box=box.mach, delta_e_box=box.delta_e)
