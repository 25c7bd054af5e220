"""The landing approach as an optimal control problem.

Augmented state (9): the 7 flight states of :mod:`ocp.dynamics` plus the elevator
position ``delta_e`` (rad) and the throttle command (-), whose *rates* are the OCP's
controls (2).  The controls are therefore continuous, rate limited and flyable, and the
engine's spool lag sits between the throttle command and the thrust.

Parameters of the NLP (changed between solves without rebuilding)::

    x0[7]            initial flight state
    delta_e0, thr0   initial elevator (rad) and throttle (-)
    wind_scale       wind multiplier (0 = still air)
    w                weight of J against acc_max (1 = J only, 0 = acc_max only)
    eps              epsilon-constraint bound on the acceleration, m/s^2 (large = off)
    a0               reference path angle of J, rad (descending positive)
    J_ref, acc_ref   normalizations of the weighted objective

Objective (one NLP for all four modes)::

    w * J / J_ref + (1 - w) * a_max / acc_ref + rho * integral (rates / rate limits)^2 dt

with the epigraph variable ``a_max`` subject to ``acc_x^2 + acc_z^2 <= a_max^2`` and
``a_max <= eps`` (so "J only" is ``w = 1``, "acc_max only" is ``w = 0``, "weighted" is
``0 < w < 1``, "epsilon-constraint" is ``w = 1`` with a finite ``eps``).  ``rho`` is a small
regularization of the control rates (default 1e-4), reported separately from J.

Path constraints at every constraint point: angle of attack within the aircraft's limits
*and* the aerodynamic database's box, airspeed and Mach bounds, the acceleration
epigraph and the epsilon bound.  State bounds: altitude floor, elevator and throttle
ranges.  Horizon: fixed time, or fixed distance to a point (free final time).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import casadi as ca
import numpy as np

from ocp.config import tunable
from ocp.model.dynamics import OUTPUT_NAMES, STATE_NAMES, LongitudinalDynamics
from ocp.model.objectives import ObjectiveSpec, running_cost, terminal_cost
from ocp.solver.collocation import HermiteSimpson, Transcription
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult, SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem

__all__ = ["LandingOptions", "LandingOCP", "PARAM_NAMES", "AUG_STATE_NAMES"]

AUG_STATE_NAMES = (*STATE_NAMES, "delta_e", "throttle")
RATE_NAMES = ("delta_e_rate", "throttle_rate")
PARAM_NAMES = (
    *(f"{n}0" for n in STATE_NAMES),
    "delta_e0",
    "throttle0",
    "wind_scale",
    "w",
    "eps",
    "a0",
    "J_ref",
    "acc_ref",
)
EPS_OFF = 1e3  # m/s^2: an epsilon this large never binds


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
    terminal_J: ca.Function = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.transcription is None:
            object.__setattr__(self, "transcription", HermiteSimpson(50))
        problem, integrals, terminal_J = self._problem()
        nlp = CollocationNLP(problem, self.transcription, self.solver, integrals=integrals)
        object.__setattr__(self, "problem", problem)
        object.__setattr__(self, "nlp", nlp)
        object.__setattr__(self, "terminal_J", terminal_J)

    # ------------------------------------------------------------------------------------
    def _problem(self) -> tuple[OptimalControlProblem, dict[str, ca.Function], ca.Function]:
        """The problem, the integrands reported separately (J's running cost) and the
        terminal part of J."""
        dyn, opt, spec = self.dyn, self.options, self.objective
        lim = dyn.aircraft.limits
        xa = ca.SX.sym("xa", 9)
        r = ca.SX.sym("rates", 2)
        p = ca.SX.sym("p", len(PARAM_NAMES))
        P = {n: p[i] for i, n in enumerate(PARAM_NAMES)}
        x, u = xa[:7], xa[7:9]
        f_aug = ca.vertcat(dyn.f(x, u, P["wind_scale"]), r)
        dynamics = ca.Function("f_aug", [xa, r, p], [f_aug], ["x", "u", "p"], ["xdot"])

        y = dyn.outputs(x, u, P["wind_scale"])
        idx = {n: i for i, n in enumerate(OUTPUT_NAMES)}
        alpha, V, mach = y[idx["alpha"]], y[idx["V"]], y[idx["mach"]]
        acc2 = y[idx["acc_x"]] ** 2 + y[idx["acc_z"]] ** 2
        n_v_names = ["a_max"] + (["tf"] if opt.horizon == "distance" else [])
        v = ca.SX.sym("v", len(n_v_names))
        a_max = v[0]
        path = ca.Function(
            "path",
            [xa, r, v, p],
            [ca.vertcat(alpha, V, mach, acc2 - a_max**2, acc2 - P["eps"] ** 2)],
        )
        alpha_lo = max(lim.alpha_min_rad, opt.alpha_box[0])
        alpha_hi = min(lim.alpha_max_rad, opt.alpha_box[1])
        path_bounds = Bounds.of(
            [alpha_lo, opt.V_min, opt.mach_box[0], -np.inf, -np.inf],
            [alpha_hi, opt.V_max, opt.mach_box[1], 0.0, 0.0],
            5,
            "path",
        )

        w = P["w"]
        L = running_cost(x[0], x[1], u[0], P["x0"], P["h0"], P["a0"], P["delta_e0"], spec)
        reg = opt.rate_regularization * (
            (r[0] / lim.delta_e_rate_max_rad_s) ** 2 + (r[1] / lim.throttle_rate_max_per_s) ** 2
        )
        lagrange = ca.Function("L", [xa, r, v, p], [w * L / P["J_ref"] + reg])
        # The paper's integrand alone, integrated with the same quadrature for reports.
        integrals = {"J_integral": ca.Function("J_L", [xa, r, v, p], [L])}
        terminal_J = ca.Function("phi_J", [xa, p], [terminal_cost(xa[2], xa[3], P["a0"], spec)])
        x0s, xfs = ca.SX.sym("x0", 9), ca.SX.sym("xf", 9)
        phi = terminal_cost(xfs[2], xfs[3], P["a0"], spec)
        mayer = ca.Function(
            "phi",
            [x0s, xfs, v, p],
            [w * phi / P["J_ref"] + (1 - w) * a_max / P["acc_ref"] + 1e-6 * a_max],
        )
        u0s, ufs = ca.SX.sym("u0", 2), ca.SX.sym("uf", 2)
        init = [x0s[i] - P[f"{n}0"] for i, n in enumerate(STATE_NAMES)]
        init += [x0s[7] - P["delta_e0"], x0s[8] - P["throttle0"]]
        b_names = [f"initial {n}" for n in AUG_STATE_NAMES]
        b_lo, b_hi = [0.0] * 9, [0.0] * 9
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

        de_lo = max(lim.delta_e_min_rad, opt.delta_e_box[0])
        de_hi = min(lim.delta_e_max_rad, opt.delta_e_box[1])
        x_lo = [-np.inf, opt.h_floor, -np.inf, -np.inf, -0.6, -1.0, 0.0, de_lo, lim.throttle_min]
        x_hi = [np.inf, np.inf, np.inf, np.inf, 0.6, 1.0, 1.0, de_hi, lim.throttle_max]
        v_lo = [0.0] + ([opt.duration_bounds[0]] if opt.horizon == "distance" else [])
        v_hi = [50.0] + ([opt.duration_bounds[1]] if opt.horizon == "distance" else [])
        V_nom = 0.5 * (opt.V_min + opt.V_max)
        problem = OptimalControlProblem(
            dynamics=dynamics,
            x_bounds=Bounds.of(x_lo, x_hi, 9, "x"),
            u_bounds=Bounds.of(
                [-lim.delta_e_rate_max_rad_s, -lim.throttle_rate_max_per_s],
                [lim.delta_e_rate_max_rad_s, lim.throttle_rate_max_per_s],
                2,
                "rates",
            ),
            x_scale=np.array([V_nom * opt.duration, 300.0, V_nom, 5.0, 0.1, 0.05, 0.5, 0.1, 0.5]),
            u_scale=np.array([lim.delta_e_rate_max_rad_s, lim.throttle_rate_max_per_s]),
            tf="tf" if opt.horizon == "distance" else opt.duration,
            v_bounds=Bounds.of(v_lo, v_hi, len(n_v_names), "v"),
            v_scale=np.array([1.0] + ([opt.duration] if opt.horizon == "distance" else [])),
            path=path,
            path_bounds=path_bounds,
            lagrange=lagrange,
            mayer=mayer,
            boundary=boundary,
            boundary_bounds=Bounds.of(b_lo, b_hi, len(b_lo), "boundary"),
            state_names=AUG_STATE_NAMES,
            control_names=RATE_NAMES,
            static_names=tuple(n_v_names),
            param_names=PARAM_NAMES,
            path_names=("alpha", "airspeed", "mach", "acc <= a_max", "acc <= eps"),
            boundary_names=tuple(b_names),
        )
        return problem, integrals, terminal_J

    # ------------------------------------------------------------------------------------
    def params(
        self,
        x0: np.ndarray,
        delta_e0: float,
        throttle0: float,
        wind_scale: float = 1.0,
        w: float = 1.0,
        eps: float | None = None,
        J_ref: float | None = None,
        acc_ref: float | None = None,
    ) -> np.ndarray:
        """The NLP parameter vector for one solve (see the module docstring)."""
        if not 0.0 <= w <= 1.0:
            raise ValueError(f"weight w = {w!r} outside [0, 1]")
        if eps is not None and not eps > 0:
            raise ValueError(f"eps = {eps!r} m/s^2 must be positive")
        x0 = np.asarray(x0, dtype=float).ravel()
        if x0.size != 7:
            raise ValueError(f"x0 has {x0.size} entries, expected 7")
        V0 = float(np.hypot(x0[2], x0[3]))  # ground speed; alpha from attitude below
        if V0 <= 0:
            raise ValueError("initial velocity must be non-zero")
        _, out = self.dyn.evaluate(x0, np.array([delta_e0, throttle0]), wind_scale)
        a0 = self.objective.angle(out["alpha"])
        return np.concatenate(
            [
                x0,
                [
                    delta_e0,
                    throttle0,
                    wind_scale,
                    w,
                    EPS_OFF if eps is None else eps,
                    a0,
                    self.options.J_ref if J_ref is None else J_ref,
                    self.options.acc_ref if acc_ref is None else acc_ref,
                ],
            ]
        )

    def default_guess(self, params: np.ndarray) -> Guess:
        """Straight flight along the initial velocity at the initial attitude and controls.

        This guess needs no simulation and is the same for every wind: IPOPT starts from
        the reference line, where J's distance term is small, and bends it through the
        wind.  With a free final time the guess covers the distance at the initial speed.
        """
        p = np.asarray(params, dtype=float)
        x0 = p[:7]
        de0, thr0 = p[7], p[8]
        opt = self.options
        if opt.horizon == "distance":
            tf = float(np.clip(opt.distance / max(x0[2], 1.0), *opt.duration_bounds))
        else:
            tf = opt.duration
        t = np.array([0.0, tf])
        a0 = p[PARAM_NAMES.index("a0")]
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
        return Guess(t=t, x=xs, u=us, v=np.array(v))

    def solve(
        self, params: np.ndarray, warm: NLPResult | None = None, warm_start: bool = True
    ) -> NLPResult:
        """Solve for ``params`` from the default guess or warm from a previous result.

        A warm start whose weight ``w`` differs from the previous solve's is a new
        problem for the interior-point method (the acceleration epigraph changes from
        inactive to active on whole arcs): it keeps only the previous primal point and
        IPOPT's cold barrier, which measured 51-55 iterations against 101-290 with the
        previous multipliers (and 45-82 from the default guess).  Epsilon and initial-
        condition steps reuse primal and dual values with a small barrier (8-20).
        """
        if warm is None:
            return self.nlp.solve(params, self.default_guess(params))
        i_w = PARAM_NAMES.index("w")
        if abs(params[i_w] - warm.params[i_w]) > 1e-12:
            warm_start = False
        return self.nlp.solve(params, warm, warm_start=warm_start)
