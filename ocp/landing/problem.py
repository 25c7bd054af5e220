"""The landing approach as an optimal control problem.

Augmented state (9): the 7 flight states of :mod:`ocp.model.dynamics` plus the elevator
position ``delta_e`` (rad) and the throttle command (-), whose *rates* are the OCP's
controls (2).  The controls are therefore continuous, rate limited and flyable, and the
engine's spool lag sits between the throttle command and the thrust.

Parameters of the NLP (changed between solves without rebuilding; by name the fields of
:class:`~ocp.landing.params.LandingParams`, which alone packs them into the NLP's
vector and unpacks them)::

    x0[7]            initial flight state (entry "paper"); the entry point and the guess
                     (entry "trimmed")
    delta_e0, thr0   initial elevator (rad) and throttle (-) ("paper"); J's elevator
                     reference (with [objective] elevator_reference = "trim") and the
                     guess ("trimmed")
    wind_scale       wind multiplier (0 = still air)
    w                weight of J against acc_max (1 = J only, 0 = acc_max only)
    eps              epsilon-constraint bound on the acceleration, m/s^2 (large = off);
                     w and eps are LandingParams.objective (ocp.landing.objective)
    a0               reference path angle of J, rad (descending positive)
    J_ref, acc_ref   normalizations of the weighted objective
    design_*[4]      the design (alpha0 rad, mach0 -, theta0 rad, delta_e0 rad); with
                     ``free_design`` only the initial guess of the design variables
    acc_scale        back-off of the acceleration bounds (1 = none; below 1 the bounds
                     hold with a margin between the constraint points)
    entry_gamma      air-relative path angle of a trimmed entry, rad (negative descends;
                     the scenario's glide slope)

Entry (``LandingOptions.entry``), how the design sets the start of the approach:

* ``"paper"`` (the paper's literal reading): the initial state *is* the design, possibly
  untrimmed, so its acceleration at t = 0 is fixed before any control acts.
* ``"trimmed"`` (default): the aircraft enters at ``(x0, h0)`` in steady flight (zero
  acceleration, pitch rate and spool rate, in the local wind) at Mach ``mach0`` on the
  approach's path angle ``entry_gamma``; the controls must then bring it to ``alpha0``,
  ``theta0`` and ``delta_e0`` at the gate ``entry_s`` (the mesh node nearest to it).  The
  entry segment is part of the trajectory: its accelerations count.

With ``free_design`` the four design variables are bounded static decision variables of
the NLP (``design_lower``/``design_upper``): one solve optimizes the design and the
controls together (the exact front of ``landing-opt pareto --method exact``).

Objective (one NLP for all four modes)::

    w * J / J_ref + (1 - w) * a_max / acc_ref + rho * integral (rates / rate limits)^2 dt

with the epigraph variable ``a_max`` subject to ``acc_x^2 + acc_z^2 <= a_max^2`` and
``a_max <= eps`` (so "J only" is ``w = 1``, "acc_max only" is ``w = 0``, "weighted" is
``0 < w < 1``, "epsilon-constraint" is ``w = 1`` with a finite ``eps``).  ``rho`` is a small
regularization of the control rates (default 1e-4), reported separately from J.

Path constraints at every constraint point: angle of attack within the aircraft's limits
*and* the aerodynamic database's box, airspeed and Mach bounds, the acceleration
epigraph ``acc <= acc_scale a_max`` and the epsilon bound ``acc <= acc_scale eps``.
State bounds: altitude floor, elevator and throttle ranges.  Horizon: fixed time, or fixed
distance to a point (free final time).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Literal

import casadi as ca
import numpy as np

from ocp.config import tunable
from ocp.landing.design import DESIGN_NAMES
from ocp.landing.objective import EPS_OFF, Objective
from ocp.landing.params import DESIGN_PARAMS, PARAM_NAMES, LandingParams
from ocp.landing.warm_start import WARM_WEIGHT_STEP
from ocp.model import atmosphere
from ocp.model.dynamics import STATE_NAMES, LongitudinalDynamics
from ocp.model.landing_model import (
    AUG_STATE_NAMES,
    N_AUG,
    N_FLIGHT,
    PATH_NAMES,
    RATE_NAMES,
    augmented_rhs,
    landing_envelope,
    path_values,
)
from ocp.model.objectives import ObjectiveSpec, running_cost, terminal_cost
from ocp.solver.collocation import HermiteSimpson, Transcription
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult, SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem

__all__ = [
    "LandingOptions",
    "LandingOCP",
    "LandingParams",
    "PARAM_NAMES",
    "AUG_STATE_NAMES",
    "DESIGN_PARAMS",
    "EPS_OFF",
    "HELD_REFERENCE",
]

#: The static variable holding the flight's initial elevator (rad), J's elevator reference
#: with ``[objective] elevator_reference = "held"`` and the trimmed entry.
HELD_REFERENCE = "delta_e_held"


@dataclass(frozen=True)
class LandingOptions:
    """Bounds and settings of the landing OCP (SI units, radians).

    Attributes
    ----------
    horizon
        ``"time"`` (fixed ``duration``) or ``"distance"`` (reach ``x0 + distance``, free
        final time within ``duration_bounds``).
    duration
        Fixed final time, s (and the initial guess of a free one).
    duration_bounds
        Bounds of a free final time, s.
    distance
        Along-track distance to fly in ``"distance"`` mode, m.
    h_floor
        Altitude floor, m.
    V_min, V_max
        Airspeed bounds, m/s.
    alpha_box, mach_box
        Aerodynamic database box: alpha (rad) and Mach ranges the model is valid in
        (intersected with the aircraft's alpha limits).
    delta_e_box
        Elevator range of the database (intersected with the aircraft limits), rad.
    rate_regularization
        ``rho``: weight of the squared normalized control rates.
    J_ref, acc_ref
        Default normalizations of J and acc_max in the weighted objective.
    entry
        ``"trimmed"`` (steady entry, then a gate at ``entry_s``) or ``"paper"`` (the
        design is the initial state); see the module docstring.
    entry_s
        Time of the entry gate, s (snapped to the nearest mesh node).
    free_design
        The design variables are decision variables of the NLP, bounded by
        ``design_lower``/``design_upper`` (alpha0 rad, mach0 -, theta0 rad, delta_e0 rad).
    """

    # Tunables are keys of the scenario's [ocp] table (ocp.landing.config); duration comes
    # from [approach], the boxes from the aerodynamic database.
    horizon: Literal["time", "distance"] = tunable(
        "time",
        choices=("time", "distance"),
        doc="fixed final time (approach.duration) or fixed distance (free final time)",
    )
    duration: float = 60.0
    duration_bounds: tuple[float, float] = (20.0, 200.0)
    distance: float = tunable(4000.0, "m", 10.0, 1e6, doc="distance to fly in 'distance' mode")
    h_floor: float = tunable(15.0, "m", -100.0, 3000.0, doc="altitude floor")
    V_min: float = tunable(55.0, "m/s", 1.0, 400.0, doc="lower airspeed bound")
    V_max: float = tunable(110.0, "m/s", 1.0, 400.0, doc="upper airspeed bound")
    alpha_box: tuple[float, float] = (-np.inf, np.inf)
    mach_box: tuple[float, float] = (0.0, 1.0)
    delta_e_box: tuple[float, float] = (-np.inf, np.inf)
    rate_regularization: float = tunable(
        1e-4, "-", 0.0, 10.0, doc="weight of the squared normalized control rates"
    )
    J_ref: float = tunable(1e4, "-", 1e-9, 1e12, doc="normalization of J")
    acc_ref: float = tunable(1.0, "m/s^2", 1e-6, 100.0, doc="normalization of acc_max")
    entry: Literal["trimmed", "paper"] = tunable(
        "trimmed",
        choices=("trimmed", "paper"),
        doc="'trimmed': steady entry at Ma(0) on theta(0) - alpha(0), gate at entry_s; "
        "'paper': the design is the (untrimmed) initial state",
    )
    entry_s: float = tunable(6.0, "s", 0.0, 60.0, doc="time of the entry gate ('trimmed')")
    free_design: bool = False
    design_lower: tuple[float, float, float, float] = (-np.inf, 0.05, -np.inf, -np.inf)
    design_upper: tuple[float, float, float, float] = (np.inf, 0.9, np.inf, np.inf)


@dataclass(frozen=True, eq=False)
class LandingOCP:
    """Build once; solve for many initial conditions, weights, epsilons and wind scales.

    Immutable after construction: a different mesh, bound or objective is a new
    ``LandingOCP`` (as :func:`ocp.landing.refine.solve_with_refinement` builds one per round).

    Parameters
    ----------
    dyn
        Equations of motion (aircraft, wind).
    objective
        Definition of J.
    options
        Bounds and horizon.
    transcription
        A transcription object (default Hermite-Simpson with 50 intervals).
    solver
        Solver options.

    Attributes
    ----------
    problem
        The generic optimal control problem (augmented state, rates as controls).
    nlp
        The built collocation NLP (IPOPT solvers created once).
    terminal_J
        ``casadi.Function`` ``(x_aug(tf), p) -> phi``: the terminal part of J, for reports.
    """

    dyn: LongitudinalDynamics
    objective: ObjectiveSpec
    options: LandingOptions = field(default_factory=LandingOptions)
    transcription: Transcription | None = None
    solver: SolverOptions = field(default_factory=SolverOptions)
    problem: OptimalControlProblem = field(init=False, repr=False)
    nlp: CollocationNLP = field(init=False, repr=False)
    _epigraph_rows: np.ndarray = field(init=False, repr=False, compare=False)
    _eps_rows: np.ndarray = field(init=False, repr=False, compare=False)
    terminal_J: ca.Function = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.transcription is None:
            object.__setattr__(self, "transcription", HermiteSimpson(50))
        problem, integrals, terminal_J = self._problem()
        nlp = CollocationNLP(
            problem,
            self.transcription,
            self.solver,
            integrals=integrals,
            lifted_rows=self._unused_acceleration_rows,
        )
        object.__setattr__(self, "problem", problem)
        object.__setattr__(self, "nlp", nlp)
        object.__setattr__(self, "terminal_J", terminal_J)
        epigraph = nlp.rows("path", "acc <= a_max")
        eps_rows = np.concatenate(
            [nlp.rows("path", "acc <= eps"), nlp.rows("boundary", "a_max <= eps")]
        )
        object.__setattr__(self, "_epigraph_rows", epigraph)
        object.__setattr__(self, "_eps_rows", eps_rows)

    def epigraph_start(self, result: NLPResult, params: np.ndarray) -> NLPResult:
        """``result`` as a start for a solve with ``params``: when ``result`` is J-only
        (``w = 1``: its epigraph rows lifted, ``a_max`` near 0) and ``params`` weight
        acc_max (``w < 1``), with ``a_max`` raised to the largest acceleration of its points
        (over the new ``acc_scale``, within ``a_max``'s bounds), so that the start meets the
        epigraph; else ``result`` itself."""
        old, new = self.unpack(result.params), self.unpack(params)
        if old.objective.w < 1.0 or new.objective.w >= 1.0:
            return result
        pr = self.problem
        M = result.x_points.shape[0]
        v = np.asarray(result.v, dtype=float)
        c = np.asarray(
            pr.path.map(M)(
                result.x_points.T,
                result.u_points.T,
                np.tile(v[:, None], M),
                np.tile(np.asarray(result.params, float)[:, None], M),
            )
        )
        j = pr.path_names.index("acc <= a_max")
        acc2 = c[j] + (old.acc_scale * v[0]) ** 2
        lo, hi = pr.v_bounds.lower[0], pr.v_bounds.upper[0]
        a_max = float(np.clip(np.sqrt(max(float(np.max(acc2)), 0.0)) / new.acc_scale, lo, hi))
        v_new = v.copy()
        v_new[0] = max(v[0], a_max)
        z = result.z.copy()
        z[z.size - v.size] = v_new[0] / pr.v_scale[0]
        return replace(result, z=z, v=v_new)

    def _unused_acceleration_rows(self, params: np.ndarray) -> np.ndarray:
        """The acceleration rows that cannot bind in a solve with ``params`` (lifted for it,
        :class:`~ocp.solver.nlp.CollocationNLP` ``lifted_rows``): the epigraph
        ``acc <= a_max`` when ``w = 1`` (the objective ignores ``a_max`` but for its 1e-6
        tie-breaker, so ``a_max`` only floats above the acceleration), and the epsilon rows
        when ``eps`` is off.  Lifting them leaves the solve's feasible set and optimum as
        they were (``a_max`` then rests at its lower bound) and removes a direction that
        was flat but for the barrier: on the atlas's continuation lines 22 % fewer IPOPT
        iterations, cold solves about 20 instead of 40 (docs/reference/design_decisions.md)."""
        rows = []
        objective = self.unpack(params).objective
        if objective.w >= 1.0:
            rows.append(self._epigraph_rows)
        if objective.eps is None:
            rows.append(self._eps_rows)
        return np.concatenate(rows) if rows else np.zeros(0, int)

    # ------------------------------------------------------------------------------------
    def _problem(self) -> tuple[OptimalControlProblem, dict[str, ca.Function], ca.Function]:
        """The problem, the integrands reported separately (J's running cost) and the
        terminal part of J."""
        dyn, opt, spec = self.dyn, self.options, self.objective
        clash = sorted(set(dyn.wind_params) & set(PARAM_NAMES))
        if clash:
            raise ValueError(f"wind parameters {clash} clash with the landing OCP's {PARAM_NAMES}")
        lim = dyn.aircraft.limits
        env = landing_envelope(lim, opt)
        if opt.free_design and spec.reference_angle is None:
            raise ValueError(
                "free design variables need a fixed reference angle of J "
                "([objective] reference_angle = 'glide_slope' or a number of degrees)"
            )
        xa = ca.SX.sym("xa", N_AUG)
        r = ca.SX.sym("rates", len(RATE_NAMES))
        p = ca.SX.sym("p", len(self.param_names))
        P = LandingParams.symbols(p, dyn.wind_params)
        pd = ca.vertcat(P["wind_scale"], *(P[n] for n in dyn.wind_params))  # the dynamics' p
        x, u = xa[:N_FLIGHT], xa[N_FLIGHT:N_AUG]
        f_aug = augmented_rhs(dyn, xa, r, pd)
        dynamics = ca.Function("f_aug", [xa, r, p], [f_aug], ["x", "u", "p"], ["xdot"])

        y = path_values(dyn.outputs(x, u, pd))
        alpha, acc2 = y["alpha"], y["acc2"]
        n_v_names = ["a_max"] + (["tf"] if opt.horizon == "distance" else [])
        if opt.free_design:
            n_v_names += list(DESIGN_NAMES)
        if self.held_reference_variable:
            n_v_names.append(HELD_REFERENCE)
        v = ca.SX.sym("v", len(n_v_names))
        a_max = v[0]
        # The design: static decision variables (free) or parameters (fixed).
        if opt.free_design:
            D = [v[n_v_names.index(n)] for n in DESIGN_NAMES]
        else:
            D = [P[n] for n in DESIGN_PARAMS]
        kappa = P["acc_scale"]
        path = ca.Function(
            "path",
            [xa, r, v, p],
            [
                ca.vertcat(
                    *(y[n] for n in PATH_NAMES),
                    acc2 - (kappa * a_max) ** 2,
                    acc2 - (kappa * P["eps"]) ** 2,
                )
            ],
        )
        p_lo, p_hi = env.path_bounds(PATH_NAMES)
        path_bounds = Bounds.of(
            [*p_lo, -np.inf, -np.inf], [*p_hi, 0.0, 0.0], len(PATH_NAMES) + 2, "path"
        )

        w = P["w"]
        # J's elevator reference: "trim", the trimmed approach's elevator (trimmed entry) or
        # the design's delta_e(0) (paper entry); "held", the flight's own delta_e(0).
        de_ref = D[3] if (opt.entry == "paper" and opt.free_design) else P["delta_e0"]
        if self.held_reference_variable:
            de_ref = v[n_v_names.index(HELD_REFERENCE)]
        L = running_cost(x[0], x[1], u[0], P["x0"], P["h0"], P["a0"], de_ref, spec)
        rate = env.rate_limits
        reg = opt.rate_regularization * ((r[0] / rate[0]) ** 2 + (r[1] / rate[1]) ** 2)
        lagrange = ca.Function("L", [xa, r, v, p], [w * L / P["J_ref"] + reg])
        # The paper's integrand alone, integrated with the same quadrature for reports.
        integrals = {"J_integral": ca.Function("J_L", [xa, r, v, p], [L])}
        terminal_J = ca.Function("phi_J", [xa, p], [terminal_cost(xa[2], xa[3], P["a0"], spec)])
        x0s, xfs = ca.SX.sym("x0", N_AUG), ca.SX.sym("xf", N_AUG)
        phi = terminal_cost(xfs[2], xfs[3], P["a0"], spec)
        mayer = ca.Function(
            "phi",
            [x0s, xfs, v, p],
            [w * phi / P["J_ref"] + (1 - w) * a_max / P["acc_ref"] + 1e-6 * a_max],
        )
        u0s, ufs = ca.SX.sym("u0", len(RATE_NAMES)), ca.SX.sym("uf", len(RATE_NAMES))
        init, b_names = self._initial_constraints(x0s, D, P, pd)
        if self.held_reference_variable:
            init.append(x0s[7] - v[n_v_names.index(HELD_REFERENCE)])
            b_names.append("held elevator reference")
        b_lo, b_hi = [0.0] * len(init), [0.0] * len(init)
        # a_max <= eps (the epsilon-constraint), as a boundary-type constraint on v.
        init.append(a_max - P["eps"])
        b_names.append("a_max <= eps")
        b_lo.append(-np.inf)
        b_hi.append(0.0)
        if opt.horizon == "distance":
            init.append(xfs[0] - (P["x0"] + opt.distance))
            b_names.append("final x")
            b_lo.append(0.0)
            b_hi.append(0.0)
        boundary = ca.Function("b", [x0s, xfs, u0s, ufs, v, p], [ca.vertcat(*init)])
        gate = None
        if opt.entry == "trimmed":
            # The gate: the design's attitude and elevator at the end of the entry segment.
            gate = ca.Function(
                "gate", [xa, v, p], [ca.vertcat(alpha - D[0], xa[4] - D[2], xa[7] - D[3])]
            )

        v_lo = [0.0] + ([opt.duration_bounds[0]] if opt.horizon == "distance" else [])
        v_hi = [50.0] + ([opt.duration_bounds[1]] if opt.horizon == "distance" else [])
        v_sc = [1.0] + ([opt.duration] if opt.horizon == "distance" else [])
        if opt.free_design:
            v_lo += list(opt.design_lower)
            v_hi += list(opt.design_upper)
            v_sc += [0.05, 0.02, 0.05, 0.05]
        if self.held_reference_variable:
            v_lo.append(env.bounds("delta_e")[0])
            v_hi.append(env.bounds("delta_e")[1])
            v_sc.append(0.05)
        problem = OptimalControlProblem(
            dynamics=dynamics,
            x_bounds=Bounds.of(env.x_lower, env.x_upper, N_AUG, "x"),
            u_bounds=Bounds.of(env.u_lower, env.u_upper, len(RATE_NAMES), "rates"),
            x_scale=env.x_scale,
            u_scale=env.u_scale,
            tf="tf" if opt.horizon == "distance" else opt.duration,
            v_bounds=Bounds.of(v_lo, v_hi, len(n_v_names), "v"),
            v_scale=np.array(v_sc),
            path=path,
            path_bounds=path_bounds,
            lagrange=lagrange,
            mayer=mayer,
            boundary=boundary,
            boundary_bounds=Bounds.of(b_lo, b_hi, len(b_lo), "boundary"),
            interior=gate,
            interior_bounds=Bounds.of(0.0, 0.0, 3, "gate") if gate is not None else None,
            interior_fraction=min(1.0, opt.entry_s / opt.duration),
            state_names=AUG_STATE_NAMES,
            control_names=RATE_NAMES,
            static_names=tuple(n_v_names),
            param_names=self.param_names,
            path_names=(*PATH_NAMES, "acc <= a_max", "acc <= eps"),
            boundary_names=tuple(b_names),
            interior_names=("gate alpha", "gate theta", "gate delta_e"),
        )
        return problem, integrals, terminal_J

    def _initial_constraints(
        self, x0s: ca.SX, D: list[ca.SX], P: dict[str, ca.SX], pd: ca.SX
    ) -> tuple[list[ca.SX], list[str]]:
        """Equality constraints (= 0) on the augmented initial state ``x0s`` (9) of the
        entry mode, given the design ``D`` (4 expressions), the parameters ``P`` and the
        dynamics' parameter vector ``pd``."""
        opt, dyn = self.options, self.dyn
        if opt.entry == "paper" and not opt.free_design:
            init = [x0s[i] - P[f"{n}0"] for i, n in enumerate(STATE_NAMES)]
            init += [x0s[7] - P["delta_e0"], x0s[8] - P["throttle0"]]
            return init, [f"initial {n}" for n in AUG_STATE_NAMES]
        # The entry velocity: Mach at h0, air-relative path angle theta0 - alpha0 (paper)
        # or the approach's (trimmed), plus the wind at the entry point (as
        # ocp.model.dynamics.state_from_paper_variables).
        V0 = D[1] * atmosphere.speed_of_sound(P["h0"])
        gamma0 = D[2] - D[0] if opt.entry == "paper" else P["entry_gamma"]
        Wx, Wh = dyn.wind_fn(P["x0"], P["h0"], pd)  # scaled, with its parameters
        init = [
            x0s[0] - P["x0"],
            x0s[1] - P["h0"],
            (x0s[2] - (V0 * ca.cos(gamma0) + Wx)) / 100.0,
            (x0s[3] - (V0 * ca.sin(gamma0) + Wh)) / 100.0,
            x0s[5] - P["q0"],
        ]
        names = ["initial x", "initial h", "initial vx", "initial vh", "initial q"]
        if opt.entry == "paper":  # free design, the paper's initial state
            init += [x0s[4] - D[2], x0s[6] - P["power0"], x0s[7] - D[3], x0s[8] - P["throttle0"]]
            names += ["initial theta", "initial power", "initial delta_e", "initial throttle"]
            return init, names
        # Trimmed entry: steady at t = 0 (no acceleration, pitch or spool rate).
        xdot0 = dyn.f(x0s[:7], x0s[7:9], pd)
        init += [xdot0[2] / dyn.g0, xdot0[3] / dyn.g0, xdot0[5], xdot0[6]]
        names += ["trimmed entry acc_x", "trimmed entry acc_z", "trimmed entry q_dot"]
        names += ["trimmed entry spool"]
        return init, names

    # ------------------------------------------------------------------------------------
    def params(
        self,
        x0: np.ndarray,
        delta_e0: float,
        throttle0: float,
        wind_scale: float = 1.0,
        objective: Objective | None = None,
        J_ref: float | None = None,
        acc_ref: float | None = None,
        design: tuple[float, float, float, float] | None = None,
        acc_scale: float = 1.0,
        entry_gamma: float | None = None,
        wind_values: Mapping[str, float] | None = None,
    ) -> np.ndarray:
        """The NLP parameter vector for one solve (see the module docstring).

        ``objective``: what to minimize (default J only).  ``design`` is ``(alpha0 rad,
        mach0 -, theta0 rad, delta_e0 rad)``; ``None`` takes it from ``x0`` and
        ``delta_e0`` (alpha, Mach and theta of the state).  ``acc_scale`` in (0, 1] backs
        the acceleration bounds off.  ``entry_gamma`` (rad) is the path angle of a trimmed
        entry; ``None``: the air-relative path angle of ``x0``.  ``wind_values``: values of
        the dynamics' ``wind_params`` (default the wind model's own).  J's reference angle
        ``a0`` comes from the OCP's definition of J (``ObjectiveSpec.angle``) and the
        design's alpha0.
        """
        x0 = np.asarray(x0, dtype=float).ravel()
        if x0.size != 7:
            raise ValueError(f"x0 has {x0.size} entries, expected 7")
        V0 = float(np.hypot(x0[2], x0[3]))  # ground speed; alpha from attitude below
        if V0 <= 0:
            raise ValueError("initial velocity must be non-zero")
        pdyn = self.dyn.param_vector(wind_scale, **dict(wind_values or {}))
        _, out = self.dyn.evaluate(x0, np.array([delta_e0, throttle0]), params=pdyn)
        if design is None:
            design = (float(out["alpha"]), float(out["mach"]), float(x0[4]), float(delta_e0))
        params = LandingParams(
            x0=tuple(x0),  # type: ignore[arg-type]
            delta_e0=delta_e0,
            throttle0=throttle0,
            wind_scale=wind_scale,
            objective=Objective.j_only() if objective is None else objective,
            a0=self.objective.angle(design[0]),
            J_ref=self.options.J_ref if J_ref is None else J_ref,
            acc_ref=self.options.acc_ref if acc_ref is None else acc_ref,
            design=design,
            acc_scale=acc_scale,
            entry_gamma=float(out["gamma"]) if entry_gamma is None else entry_gamma,
            wind=dict(zip(self.dyn.wind_params, pdyn[1:], strict=True)),
        )
        return self.pack(params)

    def pack(self, params: LandingParams) -> np.ndarray:
        """The NLP's parameter vector of ``params`` (its wind values in the order of the
        dynamics' ``wind_params``)."""
        return params.pack(self.dyn.wind_params)

    def unpack(self, params: np.ndarray) -> LandingParams:
        """The named parameters of the NLP's vector ``params``."""
        return LandingParams.unpack(params, self.dyn.wind_params)

    @property
    def held_reference_variable(self) -> bool:
        """J references the flight's own initial elevator, which the trimmed entry leaves
        free: the static variable :data:`HELD_REFERENCE` equals it (the paper's entry
        fixes it to the design's ``delta_e(0)``, already the reference)."""
        return self.objective.held and self.options.entry == "trimmed"

    @property
    def param_names(self) -> tuple[str, ...]:
        """Names of the NLP parameters: :data:`PARAM_NAMES`, then the dynamics'
        ``wind_params`` (e.g. ``KW``, ``X1``, ``XL``: one NLP for a family of winds)."""
        return PARAM_NAMES + tuple(self.dyn.wind_params)

    def dynamics_params(self, params: np.ndarray) -> np.ndarray:
        """The dynamics' parameter vector ``[wind_scale, *wind_params]`` inside the NLP
        parameters ``params`` (for re-simulating and evaluating a solution)."""
        lp = self.unpack(params)
        return self.dyn.param_vector(lp.wind_scale, **lp.wind)

    def default_guess(self, params: np.ndarray) -> Guess:
        """Straight flight along the initial velocity at the initial attitude and controls.

        This guess needs no simulation and is the same for every wind: IPOPT starts from
        the reference line, where J's distance term is small, and bends it through the
        wind.  With a free final time the guess covers the distance at the initial speed.
        """
        p = self.unpack(params)
        x0, de0, thr0 = p.x0, p.delta_e0, p.throttle0
        opt = self.options
        if opt.horizon == "distance":
            tf = float(np.clip(opt.distance / max(x0[2], 1.0), *opt.duration_bounds))
        else:
            tf = opt.duration
        t = np.array([0.0, tf])
        a0 = p.a0
        V = float(np.hypot(x0[2], x0[3]))
        vx, vh = V * np.cos(a0), -V * np.sin(a0)
        xs = np.array(
            [
                [x0[0], x0[1], vx, vh, x0[4], 0.0, x0[6], de0, thr0],
                [x0[0] + vx * tf, x0[1] + vh * tf, vx, vh, x0[4], 0.0, x0[6], de0, thr0],
            ]
        )
        xs[1, 1] = max(xs[1, 1], opt.h_floor + 1.0)
        us = np.zeros((2, 2))
        v = [1.0] + ([tf] if opt.horizon == "distance" else [])
        if opt.free_design:
            v += list(np.clip(p.design, opt.design_lower, opt.design_upper))
        if self.held_reference_variable:
            v.append(de0)
        return Guess(t=t, x=xs, u=us, v=np.array(v))

    def solve(
        self,
        params: np.ndarray,
        warm: NLPResult | None = None,
        warm_start: bool = True,
        warm_max_iter: int | None = None,
    ) -> NLPResult:
        """Solve for ``params`` from the default guess or warm from a previous result
        (``warm_max_iter``: the iteration limit of a start from ``warm``, default the
        solver options'; abandoning a warm start is
        :func:`ocp.landing.warm_start.solve_warm_or_cold`).

        A warm start whose weight ``w`` differs by more than
        :data:`ocp.landing.warm_start.WARM_WEIGHT_STEP` is a new problem for the interior
        point method (the epigraph turns active on whole arcs): it keeps only the primal
        point and IPOPT's cold barrier, which takes fewer iterations than a start with the
        previous multipliers (the weight-step block of ``docs/guides/ocp.md``).  Smaller
        steps, and those of eps and the initial condition, reuse primal and dual values.
        """
        if warm is None:
            return self.nlp.solve(params, self.default_guess(params))
        warm = self.epigraph_start(warm, params)
        dw = abs(self.unpack(params).objective.w - self.unpack(warm.params).objective.w)
        if dw > WARM_WEIGHT_STEP:
            warm_start = False
        return self.nlp.solve(params, warm, warm_start=warm_start, max_iter=warm_max_iter)
