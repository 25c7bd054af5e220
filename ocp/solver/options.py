"""Solver options of the collocation NLP: which NLP solver (IPOPT or FATROP), what the
toolkit relies on, plus raw IPOPT options passed through untouched."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ocp.config import tunable
from ocp.solver.jit_cache import compiler_available, jit_options

__all__ = ["NLP_SOLVERS", "SolverOptions"]

#: The NLP solvers a collocation NLP can be solved with (``SolverOptions.nlp``).
NLP_SOLVERS = ("ipopt", "fatrop")


@dataclass(frozen=True)
class SolverOptions:
    """What the toolkit relies on; anything else goes through ``ipopt_options`` untouched.

    Attributes
    ----------
    nlp
        The NLP solver: ``"ipopt"`` (the collocation NLP in its own layout, IPOPT with
        MUMPS) or ``"fatrop"`` (the same NLP ordered stage by stage,
        ``ocp.solver.stage_layout``, solved by FATROP's structure-exploiting Riccati
        recursion).  ``max_iter``, ``tol``, ``constr_viol_tol``, ``print_level``, the graph
        and derivative settings apply to either; FATROP ignores the IPOPT-only ones
        (``linear_solver``, ``warm_mu_strategy``, ``ipopt_options``) and takes its own raw
        options from ``fatrop_options``.
    max_iter
        Iteration limit.
    tol
        Convergence tolerance (scaled NLP).  The default solve with it and with a
        tighter one: the settings block of ``docs/guides/ocp.md``.
    constr_viol_tol
        Absolute constraint violation tolerance (scaled NLP; states are divided by their
        nominal magnitudes, so 1e-6 is 0.3 mm of altitude and 5e-8 rad/s of pitch rate).
    print_level
        IPOPT verbosity 0..12 (0 silent).
    linear_solver
        IPOPT linear solver (``"mumps"`` ships with CasADi).
    symbolic
        ``"MX"``: the per-point model is one mapped function call (fast to build; with
        ``jit`` compiled to C, the fastest per iteration); ``"SX"``: everything inlined
        (no compiler needed, slower build, dearer iterations than MX+JIT: the ``SX`` rows
        of the sweep in ``docs/results/benchmarks_ocp.md``).
    expand
        Expand an MX graph to SX inside ``nlpsol``.
    jit
        Compile the per-point model to C, cached on disk (``ocp.solver.jit_cache``); ``None``
        compiles when ``symbolic == "MX"`` and gcc is available.
    jit_background
        When the compiled code of the per-point model is not cached yet: start solving at
        once with the model in CasADi's virtual machine (equal values, about 3x the time
        per IPOPT iteration) while ``gcc`` compiles it in the background, and switch to
        the compiled code at the first solve after it is ready (``False``: wait for the
        compilation, its functions compiled side by side).
    jit_derivatives
        Levels of the per-point model's derivative Functions compiled with it (1: the
        first derivatives IPOPT's constraint Jacobian and gradient call; 2: also the
        second derivatives of its Lagrangian Hessian).  CasADi does not compile the
        derivatives of a compiled Function on its own: at 0 they run in its SX virtual
        machine, several times slower than the compiled code (the ``MX+JIT0`` rows of the
        sweep in ``docs/results/benchmarks_ocp.md``).
    structured_derivatives
        MX graph: the solver's constraint Jacobian and Lagrangian Hessian are assembled from
        the per-point model's own Jacobian and Hessian, compiled and mapped over the
        points, by the chain rule (``ocp.solver.structured``) instead of CasADi's
        colouring of the whole graph; the same values to rounding, cheaper calls
        (``ocp.solver.structured``).  The objective gradient stays CasADi's.
    warm_mu_init, warm_mu_strategy
        IPOPT barrier start of warm solves.  The default (1e-6, adaptive) suits small
        parameter steps such as an epsilon sweep; for steps in the initial condition or
        the weight, (1e-4, "monotone") did better; large jumps of the weight are new
        problems and gain little from any warm start (the weight-step block of
        ``docs/guides/ocp.md``).  FATROP takes no multipliers: ``warm_mu_init`` is its
        barrier start from a previous result's primal point.
    ipopt_options
        Raw IPOPT options, passed as given (keys without the ``ipopt.`` prefix).
    fatrop_options
        Raw FATROP options, passed as given (keys without the ``fatrop.`` prefix).
    """

    # Tunables are keys of the scenario's [solver] table (ocp.landing.config).
    nlp: str = tunable(
        "ipopt",
        choices=NLP_SOLVERS,
        doc="NLP solver: IPOPT, or FATROP on the stage-ordered NLP",
    )
    max_iter: int = tunable(1000, "-", 1, 100000, doc="iteration limit (IPOPT or FATROP)")
    tol: float = tunable(
        1e-7, "-", 1e-14, 1e-2, doc="solver tolerance (constraint violation tolerance 1e-6)"
    )
    constr_viol_tol: float = 1e-6
    print_level: int = tunable(0, "-", 0, 12, doc="solver verbosity (0 silent)")
    linear_solver: str = "mumps"
    symbolic: str = tunable(
        "MX",
        choices=("MX", "SX"),
        doc="NLP graph: MX (one mapped per-point function) or SX (all inlined)",
    )
    expand: bool = False
    jit: bool | None = tunable(
        "auto",
        choices={"auto": None, "on": True, "off": False},
        doc="compile the per-point model to C (MX; cached on disk)",
    )
    jit_background: bool = tunable(
        "on",
        choices={"on": True, "off": False},
        field_default=False,
        doc="solve in CasADi's virtual machine while the model compiles (first run)",
    )
    jit_derivatives: int = 2
    structured_derivatives: bool = tunable(
        "on",
        choices={"on": True, "off": False},
        doc="assemble the solver's Jacobian and Hessian from the point model's derivatives (MX)",
    )
    warm_mu_init: float = 1e-6
    warm_mu_strategy: str = "adaptive"
    ipopt_options: dict[str, Any] = field(default_factory=dict)
    fatrop_options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.nlp not in NLP_SOLVERS:
            raise ValueError(f"SolverOptions.nlp = {self.nlp!r}: allowed {', '.join(NLP_SOLVERS)}")

    def jit_function_options(self, derivatives: int | None = None) -> dict[str, Any]:
        """Function options of the per-point model: JIT-compiled (cached) when ``jit``,
        with ``derivatives`` levels of derivative Functions (default ``jit_derivatives``).

        ``jit=None`` (default) compiles when the graph is MX and gcc is available.
        """
        use = self.jit
        if use is None:
            use = self.symbolic == "MX" and compiler_available()
        levels = self.jit_derivatives if derivatives is None else derivatives
        return jit_options(derivatives=levels) if use else {}

    def to_casadi(self, warm: bool) -> dict[str, Any]:
        """The option dict for ``casadi.nlpsol``."""
        ip = {
            "max_iter": int(self.max_iter),
            "tol": float(self.tol),
            "constr_viol_tol": float(self.constr_viol_tol),
            "print_level": int(self.print_level),
            "linear_solver": self.linear_solver,
            "sb": "yes",
            "mu_strategy": "monotone",
        }
        if warm:
            ip.update(
                {
                    "warm_start_init_point": "yes",
                    "warm_start_bound_push": 1e-9,
                    "warm_start_bound_frac": 1e-9,
                    "warm_start_slack_bound_frac": 1e-9,
                    "warm_start_slack_bound_push": 1e-9,
                    "warm_start_mult_bound_push": 1e-9,
                    "mu_init": float(self.warm_mu_init),
                    "mu_strategy": self.warm_mu_strategy,
                }
            )
        ip.update(self.ipopt_options)
        return {
            "ipopt": ip,
            "print_time": False,
            "record_time": True,  # the solver's timers in stats() (NLPResult.profile)
            "error_on_fail": False,
            "expand": bool(self.expand),
        }

    def fatrop_casadi(
        self, max_iter: int | None = None, mu_init: float | None = None
    ) -> dict[str, Any]:
        """The option dict for ``casadi.nlpsol(..., "fatrop", ...)`` without the structure
        keys (``ocp.solver.stage_layout`` adds them): iteration limit ``max_iter``
        (default the options'), barrier start ``mu_init`` (default FATROP's)."""
        fat: dict[str, Any] = {
            "max_iter": int(self.max_iter if max_iter is None else max_iter),
            "tol": float(self.tol),
            "constr_viol_tol": float(self.constr_viol_tol),
            "print_level": int(self.print_level),
        }
        if mu_init is not None:
            fat["mu_init"] = float(mu_init)
        fat.update(self.fatrop_options)
        return {
            "fatrop": fat,
            "print_time": False,
            "record_time": True,
            "error_on_fail": False,
            "expand": bool(self.expand),
        }


#: Options that silence each QP solver of CasADi's ``sqpmethod``.
QUIET_QP: dict[str, dict[str, Any]] = {
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False},
    "qpoases": {"printLevel": "none", "sparse": True},
    "osqp": {"osqp": {"verbose": False}},
    "hpipm": {},
}


def sqpmethod_options(
    qpsol: str, iterations: int, qpsol_options: dict[str, Any] | None = None
) -> dict[str, Any]:
    """CasADi ``sqpmethod`` options of ``iterations`` full steps (no line search) of the
    exact-Hessian Lagrangian, regularized to convexity, each QP solved by ``qpsol`` (with
    ``qpsol_options``, default :data:`QUIET_QP`'s), silent, tolerances 1e-6."""
    quiet = QUIET_QP.get(qpsol, {}) if qpsol_options is None else qpsol_options
    return {
        "qpsol": qpsol,
        "qpsol_options": {"error_on_fail": False} | quiet,
        "max_iter": int(iterations),
        "max_iter_ls": 0,
        "convexify_strategy": "regularize",
        "print_header": False,
        "print_iteration": False,
        "print_status": False,
        "print_time": False,
        "error_on_fail": False,
        "show_eval_warnings": False,
        "tol_pr": 1e-6,
        "tol_du": 1e-6,
        "record_time": True,
    }


def sqpmethod_key(
    qpsol: str, iterations: int, qpsol_options: dict[str, Any] | None = None
) -> tuple[str, int, str]:
    """The key of a kept ``sqpmethod`` solver: its QP solver, steps and QP options."""
    return (qpsol, int(iterations), repr(sorted((qpsol_options or {}).items())))
