"""The ``robust-plan`` guidance method: one control history planned for K microbursts.

A multi-scenario (robust) version of the landing OCP (:mod:`ocp.landing.problem`): the
elevator and throttle, with their rates, are **shared**; the 7 flight states
``[x, h, vx, vh, theta, q, power]`` are copied once per scenario ``k = 1..K``, each copy
driven by the equations of motion in its own wind ``W_k`` (the scenario's aircraft and
aerodynamics, ``wind_scale`` 1).  Augmented state (7 K + 2) and controls (2)::

    X = [x_1 (7), ..., x_K (7), delta_e, throttle],   u = [d delta_e/dt, d throttle/dt]
    dx_k/dt = f(x_k, delta_e, throttle; W_k),  d(delta_e, throttle)/dt = u

All copies start from the same state: the trimmed approach (still air, the scenario's
airspeed and glide slope at ``(x0, h0)``, trim elevator and throttle), the first row of
``ocp.guidance.flight.approach_start(...).plan``, where every guided flight starts.

Objective (fixed horizon ``T``, Hermite-Simpson), with the landing OCP's J integrand
``L`` and terminal cost ``phi`` (:mod:`ocp.model.objectives`), its weight ``w`` and
normalizations ``J_ref``, ``acc_ref`` (the scenario's ``[ocp]``)::

    w / J_ref * (1/K) sum_k [ integral_0^T L(x_k, delta_e) dt + phi(x_k(T)) ]
      + (1 - w) a_max / acc_ref + 1e-6 a_max
      + rho integral_0^T (u / rate limits)^2 dt

with one epigraph variable ``a_max`` shared by all scenarios.  Constraints at every
collocation point and for every scenario ``k``: ``acc_x,k^2 + acc_z,k^2 <= a_max^2``,
alpha within the aircraft's limits and the aerodynamic database's box, airspeed within
``[V_min, V_max]``, Mach within the database's box; state bounds on every copy (altitude
floor ``h_floor``, attitude, pitch rate, power) and on the shared elevator and throttle;
the same rate limits and regularization ``rho`` as the landing OCP.  The reference line
of J passes through the common start at the reference angle ``a0`` (the scenario's
``[objective] reference_angle``), and J's elevator reference is the trim elevator.

This module builds and solves the problem for *given* winds and a given start (the
layering keeps the Monte Carlo's draws out of :mod:`ocp.landing`); the convenience
wrapper that draws the K microbursts from the Monte Carlo's prior and computes the
guided flights' start is :func:`ocp.guidance.robust.robust_plan_for_draws`.

The tracking reference (:attr:`RobustPlan.trajectory`): the shared controls as the
feed-forward, and as states and outputs the **mean over the K scenarios** of their
collocated states and outputs (airspeed, alpha, ...), i.e. the tracking loop holds the
scenarios' mean path while the feed-forward is the robust control history.  (Outputs are
means of the scenarios' outputs, each in its own wind, not outputs of the mean state.)
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ocp.landing.config import ocp_config, with_aero_box
from ocp.landing.objective import Objective
from ocp.landing.params import ROBUST_PARAM_NAMES, RobustParams
from ocp.landing.problem import LandingOptions
from ocp.landing.solution import control_history
from ocp.model.aircraft import Aircraft
from ocp.model.dynamics import OUTPUT_NAMES, STATE_NAMES, LongitudinalDynamics
from ocp.model.integrator import rk4_function
from ocp.model.landing_model import (
    CONTROL_STATES,
    N_FLIGHT,
    PATH_NAMES,
    RATE_NAMES,
    copy_names,
    landing_envelope,
    path_values,
)
from ocp.model.objectives import ObjectiveSpec, running_cost, terminal_cost
from ocp.model.simulate import ControlHistory
from ocp.model.trajectory import Trajectory
from ocp.model.trim import approach_trim
from ocp.model.wind_field import WindField
from ocp.scenario import Scenario
from ocp.solver.collocation import HermiteSimpson
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult, Violation
from ocp.solver.options import SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem

__all__ = [
    "ROBUST_PARAM_NAMES",
    "RobustParams",
    "RobustPlan",
    "RobustPlanOCP",
    "RobustPlanSettings",
    "approach_trim_start",
    "robust_plan",
]

_NS = N_FLIGHT  # 7 flight states per scenario
_A_MAX_HI = 50.0  # m/s^2: upper bound of the epigraph variable (as the landing OCP)
_LAG = 0.5


@dataclass(frozen=True)
class RobustPlanSettings:
    """Settings of the robust multi-scenario plan.

    Attributes
    ----------
    scenarios
        K, the number of microbursts drawn by
        :func:`ocp.guidance.robust.robust_plan_for_draws` (-).  :func:`robust_plan`
        plans for the winds it is given, however many.
    seed
        Seed of those draws (``draw_microbursts(K, seed, ...)``).  The default 1_000_003
        is far from the small seeds of the Monte Carlo (0, 1, ...): draw ``i`` of seed
        ``s`` uses ``default_rng([s, i])``, so the plan's microbursts are a stream
        independent of the Monte Carlo's and the plan is not evaluated on the winds it was
        planned for.
    intervals
        Hermite-Simpson intervals over the horizon (-).
    duration_s
        Horizon, s; ``None``: the scenario's OCP horizon (``[approach] duration``, 60 s by
        default).
    max_iter
        IPOPT iteration limit; ``None``: the scenario's ``[solver] max_iter``.
    """

    scenarios: int = 4
    seed: int = 1_000_003
    intervals: int = 60
    duration_s: float | None = None
    max_iter: int | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.scenarios, int) and 1 <= self.scenarios <= 50):
            raise ValueError(f"RobustPlanSettings.scenarios = {self.scenarios!r}: allowed 1..50")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ValueError(f"RobustPlanSettings.seed = {self.seed!r}: must be an integer >= 0")
        if not (isinstance(self.intervals, int) and 2 <= self.intervals <= 1000):
            raise ValueError(f"RobustPlanSettings.intervals = {self.intervals!r}: allowed 2..1000")
        d = self.duration_s
        if d is not None and not (math.isfinite(d) and 1.0 <= d <= 1000.0):
            raise ValueError(f"RobustPlanSettings.duration_s = {d!r}: allowed 1..1000 s or None")
        m = self.max_iter
        if m is not None and not (isinstance(m, int) and m >= 1):
            raise ValueError(f"RobustPlanSettings.max_iter = {m!r}: must be an integer >= 1")


@dataclass(frozen=True)
class RobustPlan:
    """A solved (or failed) robust plan.

    Attributes
    ----------
    trajectory
        The tracking reference: shared controls; states and outputs the mean over the
        scenarios (module docstring), at every collocation point.
    scenario_trajectories
        One trajectory per scenario: its collocated states and outputs (in its own wind)
        under the shared controls.
    winds
        One-line descriptions of the K winds (``WindField.describe``).
    success, status, iterations, solve_s
        IPOPT's success flag, status, iterations and solve wall time (s).
    build_s
        Time to build the NLP (JIT compilation included unless cached), s.
    J_per_scenario
        J of every scenario's collocated trajectory (transcription quadrature), -.
    acc_max
        Largest acceleration magnitude over all scenarios and constraint points, m/s^2.
    a_max
        The epigraph variable at the solution, m/s^2.
    max_violation
        Largest constraint violation of the solution (problem units; defects scaled).
    violations
        The largest violations, named (state names carry the scenario: ``h_2``).
    n_variables, n_constraints
        Size of the NLP.
    controls
        The shared elevator (rad) and throttle (-) as a dense piecewise-linear history
        (exact integral of the piecewise-linear rates), for re-simulation.
    result
        The raw NLP result.
    """

    trajectory: Trajectory
    scenario_trajectories: tuple[Trajectory, ...]
    winds: tuple[str, ...]
    success: bool
    status: str
    iterations: int
    solve_s: float
    build_s: float
    J_per_scenario: tuple[float, ...]
    acc_max: float
    a_max: float
    max_violation: float
    violations: tuple[Violation, ...]
    n_variables: int
    n_constraints: int
    controls: ControlHistory
    result: NLPResult

    @property
    def J_mean(self) -> float:
        """Mean J over the scenarios (the objective's J part), -."""
        return float(np.mean(self.J_per_scenario))

    def summary(self) -> dict:
        """JSON-friendly summary."""
        return {
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "solve_s": self.solve_s,
            "build_s": self.build_s,
            "J_per_scenario": list(self.J_per_scenario),
            "J_mean": self.J_mean,
            "acc_max": self.acc_max,
            "max_violation": self.max_violation,
            "n_variables": self.n_variables,
            "n_constraints": self.n_constraints,
            "winds": list(self.winds),
        }


def approach_trim_start(scenario: Scenario, aircraft: Aircraft) -> np.ndarray:
    """The trimmed approach as a start ``[7 states, delta_e rad, throttle]`` (9,).

    :func:`ocp.model.trim.approach_trim` (as ``ocp.guidance.flight.approach_start``):
    still air, the approach's airspeed and glide slope at ``h0``, placed at ``x0``.
    """
    tr = approach_trim(scenario.approach, LongitudinalDynamics(aircraft))
    return np.concatenate([np.asarray(tr.state, float), np.asarray(tr.control, float)])


class RobustPlanOCP:
    """The multi-scenario NLP, built once for an aircraft and K winds.

    Parameters
    ----------
    aircraft
        The aircraft (with its aerodynamic model).
    winds
        The K wind fields (K >= 1).
    objective
        Definition of J.
    options
        Bounds, normalizations and regularization of the landing OCP (the aerodynamic box
        included, :func:`ocp.landing.config.with_aero_box`); ``duration`` is the horizon.
    intervals
        Hermite-Simpson intervals.
    solver
        Solver options.
    """

    def __init__(
        self,
        aircraft: Aircraft,
        winds: Sequence[WindField],
        objective: ObjectiveSpec,
        options: LandingOptions,
        intervals: int,
        solver: SolverOptions,
    ) -> None:
        if len(winds) < 1:
            raise ValueError("robust plan: need at least one wind")
        t0 = time.perf_counter()
        self.aircraft, self.objective, self.options = aircraft, objective, options
        self.winds = tuple(winds)
        self.K = len(self.winds)
        self.dyns = tuple(LongitudinalDynamics(aircraft, wind=w) for w in self.winds)
        self.problem = self._problem()
        integrals = {f"J_integral_{k}": fn for k, fn in enumerate(self._J_integrands)}
        self.nlp = CollocationNLP(self.problem, HermiteSimpson(intervals), solver, integrals)
        self.build_s = time.perf_counter() - t0

    # ------------------------------------------------------------------------------------
    def _problem(self) -> OptimalControlProblem:
        K, opt, spec = self.K, self.options, self.objective
        env = landing_envelope(self.aircraft.limits, opt)
        n_u = len(RATE_NAMES)
        n = _NS * K + len(CONTROL_STATES)
        xa, r = ca.SX.sym("xa", n), ca.SX.sym("rates", n_u)
        p = ca.SX.sym("p", len(ROBUST_PARAM_NAMES))
        v = ca.SX.sym("v", 1)
        P = RobustParams.symbols(p)
        a_max, u = v[0], xa[_NS * K :]
        xdots, path, Ls = [], [], []
        for k, dyn in enumerate(self.dyns):
            xk = xa[_NS * k : _NS * (k + 1)]
            xdot, y_all = dyn.fy(xk, u, 1.0)
            xdots.append(xdot)
            y = path_values(y_all)
            path += [*(y[name] for name in PATH_NAMES), y["acc2"] - a_max**2]
            Ls.append(
                running_cost(xk[0], xk[1], u[0], P["x0"], P["h0"], P["a0"], P["delta_e0"], spec)
            )
        dynamics = ca.Function("f_robust", [xa, r, p], [ca.vertcat(*xdots, r)])
        n_path = len(PATH_NAMES) + 1
        i_V = PATH_NAMES.index("airspeed")
        self._airspeeds = ca.Function("V", [xa], [ca.vertcat(*path[i_V::n_path])])
        lo1, hi1 = env.path_bounds(PATH_NAMES)
        p_lo = [*lo1, -np.inf] * K
        p_hi = [*hi1, 0.0] * K
        rate = env.rate_limits
        reg = opt.rate_regularization * ((r[0] / rate[0]) ** 2 + (r[1] / rate[1]) ** 2)
        w = P["w"]
        L_mean = sum(Ls) / K
        lagrange = ca.Function("L", [xa, r, v, p], [w * L_mean / P["J_ref"] + reg])
        self._J_integrands = [ca.Function(f"J_L{k}", [xa, r, v, p], [L]) for k, L in enumerate(Ls)]
        x0s, xfs = ca.SX.sym("x0", n), ca.SX.sym("xf", n)
        phis = [terminal_cost(xfs[_NS * k + 2], xfs[_NS * k + 3], P["a0"], spec) for k in range(K)]
        self.terminal_J = ca.Function("phi_J", [xfs, p], [ca.vertcat(*phis)])
        mayer = ca.Function(
            "phi",
            [x0s, xfs, v, p],
            [w * (sum(phis) / K) / P["J_ref"] + (1 - w) * a_max / P["acc_ref"] + 1e-6 * a_max],
        )
        # The common start: every copy's 7 states, the shared elevator and throttle.
        start = [x0s[_NS * k + i] - P[f"{s}0"] for k in range(K) for i, s in enumerate(STATE_NAMES)]
        start += [x0s[_NS * K] - P["delta_e0"], x0s[_NS * K + 1] - P["throttle0"]]
        u0s, ufs = ca.SX.sym("u0", n_u), ca.SX.sym("uf", n_u)
        boundary = ca.Function("b", [x0s, xfs, u0s, ufs, v, p], [ca.vertcat(*start)])
        x_lo, x_hi, x_sc = env.copies(K)
        names = copy_names(K)
        out_names = (*PATH_NAMES, "acc <= a_max")
        return OptimalControlProblem(
            dynamics=dynamics,
            x_bounds=Bounds.of(x_lo, x_hi, n, "x"),
            u_bounds=Bounds.of(env.u_lower, env.u_upper, n_u, "rates"),
            x_scale=x_sc,
            u_scale=env.u_scale,
            tf=float(opt.duration),
            v_bounds=Bounds.of([0.0], [_A_MAX_HI], 1, "v"),
            v_scale=np.array([1.0]),
            path=ca.Function("path", [xa, r, v, p], [ca.vertcat(*path)]),
            path_bounds=Bounds.of(p_lo, p_hi, n_path * K, "path"),
            lagrange=lagrange,
            mayer=mayer,
            boundary=boundary,
            boundary_bounds=Bounds.of(0.0, 0.0, len(start), "start"),
            state_names=names,
            control_names=RATE_NAMES,
            static_names=("a_max",),
            param_names=ROBUST_PARAM_NAMES,
            path_names=tuple(f"{c} {k}" for k in range(K) for c in out_names),
            boundary_names=tuple(f"start {s}" for s in names),
        )

    # ------------------------------------------------------------------------------------
    def params(self, start: np.ndarray, objective: Objective | None = None) -> np.ndarray:
        """NLP parameters for a start ``[7 states, delta_e, throttle]`` (9,) and the
        weight of J of ``objective`` (default J only; an acceleration bound ``eps`` is not
        part of the robust plan); a0 from the definition of J (the start's still-air alpha
        when the reference angle is ``alpha(0)``), J_ref and acc_ref from the options."""
        s = np.asarray(start, dtype=float).ravel()
        if s.size != _NS + 2 or not np.all(np.isfinite(s)):
            raise ValueError(f"start: need 9 finite numbers (7 states, delta_e, throttle), got {s}")
        objective = Objective.j_only() if objective is None else objective
        _, out = LongitudinalDynamics(self.aircraft).evaluate(s[:_NS], s[_NS:], 0.0)
        return RobustParams(
            x0=tuple(s[:_NS]),  # type: ignore[arg-type]
            delta_e0=s[_NS],
            throttle0=s[_NS + 1],
            w=objective.w,
            a0=self.objective.angle(float(out["alpha"])),
            J_ref=self.options.J_ref,
            acc_ref=self.options.acc_ref,
        ).pack()

    def default_guess(self, params: np.ndarray) -> Guess:
        """Every copy in straight flight along the reference line (at the start's speed and
        attitude), the controls held: the landing OCP's default guess, K times."""
        p = RobustParams.unpack(params)
        x0, u0, a0 = p.start[:_NS], p.start[_NS:], p.a0
        tf = float(self.options.duration)
        V = float(np.hypot(x0[2], x0[3]))
        vx, vh = V * np.cos(a0), -V * np.sin(a0)
        h_end = max(x0[1] + vh * tf, self.options.h_floor + 1.0)
        row0 = [x0[0], x0[1], vx, vh, x0[4], 0.0, x0[6]]
        row1 = [x0[0] + vx * tf, h_end, vx, vh, x0[4], 0.0, x0[6]]
        xs = np.array([row0 * self.K + list(u0), row1 * self.K + list(u0)])
        return Guess(np.array([0.0, tf]), xs, np.zeros((2, 2)), np.array([1.0]))

    def flown_guess(self, params: np.ndarray, dt: float = 0.1) -> Guess:
        """The K copies flown together (RK4, step ``dt`` s, rates held over each step:
        :func:`ocp.model.integrator.rk4_function`) under one feedback law on
        their *mean* state: the dynamics defects of the guess are those of the
        integrator only, and the copies are spread as much as one control history
        spreads them.

        The law (SI units, rad): pitch command ``theta_0 + clip(0.02 e_h + 0.04 e_vh,
        +-0.1)`` to the reference line of J (never below ``h_floor + 10 m``), elevator
        ``delta_e_0 - 3 (theta_cmd - theta) + 1.5 q``, throttle ``throttle_0 + 0.3
        (V_0 - V)`` (the tracking loop's gains, ``docs/results/validation.md``), reached through
        the rate limits with a 0.5 s lag.  On the default draws the solve from this
        guess needs a fraction of the IPOPT iterations of one from
        :meth:`default_guess`, which also ended in a worse local optimum.
        """
        p = RobustParams.unpack(params)
        K, opt = self.K, self.options
        x0, u0, a0 = p.start[:_NS], p.start[_NS:], p.a0
        step, V_of = rk4_function(self.problem.dynamics), self._airspeeds
        rate = self.problem.u_bounds.upper  # the rate limits
        lo, hi = self.problem.x_bounds.lower[-2:], self.problem.x_bounds.upper[-2:]
        n = int(round(float(opt.duration) / dt))
        X = np.concatenate([np.tile(x0, K), u0])
        V0 = float(np.mean(np.asarray(V_of(X)).ravel()))
        ts, xs = [0.0], [X.copy()]
        zero_p = np.zeros(len(ROBUST_PARAM_NAMES))
        acc = 0.0
        for i in range(n):
            m = X[: _NS * K].reshape(K, _NS).mean(axis=0)
            V = float(np.mean(np.asarray(V_of(X)).ravel()))
            h_ref = max(x0[1] - (m[0] - x0[0]) * math.tan(a0), opt.h_floor + 10.0)
            e_h, e_vh = h_ref - m[1], -m[2] * math.tan(a0) - m[3]
            theta_cmd = x0[4] + float(np.clip(0.02 * e_h + 0.04 * e_vh, -0.1, 0.1))
            cmd = np.array([u0[0] - 3.0 * (theta_cmd - m[4]) + 1.5 * m[5], u0[1] + 0.3 * (V0 - V)])
            r = np.clip((np.clip(cmd, lo, hi) - X[-2:]) / _LAG, -rate, rate)

            Xn, k1 = step(X, r, r, dt, zero_p)
            k1 = np.asarray(k1).ravel()
            acc = max(acc, float(np.max(np.hypot(k1[2 : _NS * K : _NS], k1[3 : _NS * K : _NS]))))
            X = np.asarray(Xn).ravel()
            ts.append((i + 1) * dt)
            xs.append(X.copy())
        # On the mesh nodes: the flown states; the rates the centred slopes of the flown
        # controls, and the controls their trapezoidal integral (consistent with them).
        tn = float(opt.duration) * np.concatenate([[0.0], np.cumsum(self.nlp.transcription.mesh)])
        ts_a, xs_a = np.array(ts), np.array(xs)
        Xn = np.column_stack([np.interp(tn, ts_a, xs_a[:, j]) for j in range(xs_a.shape[1])])
        R = np.clip(np.gradient(Xn[:, -2:], tn, axis=0), -rate, rate)
        steps = 0.5 * (R[1:] + R[:-1]) * np.diff(tn)[:, None]
        Xn[:, -2:] = np.clip(u0 + np.vstack([np.zeros(2), np.cumsum(steps, axis=0)]), lo, hi)
        a_max = float(np.clip(1.05 * acc, 0.1, _A_MAX_HI))
        return Guess(tn, Xn, R, np.array([a_max]))

    def solve(self, params: np.ndarray, guess: Guess | NLPResult | None = None) -> NLPResult:
        """Solve from :meth:`flown_guess` (or ``guess``: :meth:`default_guess`, or an
        :class:`NLPResult` as a primal start only)."""
        g = self.flown_guess(params) if guess is None else guess
        return self.nlp.solve(params, g, warm_start=False)

    # ------------------------------------------------------------------------------------
    def plan(self, res: NLPResult) -> RobustPlan:
        """Unpack a result into a :class:`RobustPlan` (also a failed one)."""
        K = self.K
        X, t = res.x_points, res.t_points
        controls = X[:, _NS * K :]
        trajs, outs = [], []
        for k, dyn in enumerate(self.dyns):
            states = X[:, _NS * k : _NS * (k + 1)]
            _, out = dyn.evaluate(states, controls, 1.0)
            Y = np.column_stack([out[name] for name in OUTPUT_NAMES])
            outs.append(Y)
            trajs.append(Trajectory(t, states, controls, Y, label=f"robust plan, scenario {k}"))
        mean = Trajectory(
            t,
            np.mean([tr.states for tr in trajs], axis=0),
            controls,
            np.mean(outs, axis=0),
            label=f"robust plan (mean of {K})",
        )
        phi = np.asarray(self.terminal_J(res.x_nodes[-1], res.params)).ravel()
        J = tuple(float(res.integrals.get(f"J_integral_{k}", np.nan) + phi[k]) for k in range(K))
        return RobustPlan(
            trajectory=mean,
            scenario_trajectories=tuple(trajs),
            winds=tuple(_describe(w) for w in self.winds),
            success=res.success,
            status=res.status,
            iterations=res.iterations,
            solve_s=res.solve_s,
            build_s=self.build_s,
            J_per_scenario=J,
            acc_max=float(max(np.max(tr["acc"]) for tr in trajs)),
            a_max=float(res.v[0]),
            max_violation=res.max_violation,
            violations=res.violations,
            n_variables=self.nlp.n_z,
            n_constraints=self.nlp.n_g,
            controls=shared_controls(res, K),
            result=res,
        )


def _describe(w: WindField) -> str:
    d = getattr(w, "describe", None)
    return d() if callable(d) else repr(w)


def shared_controls(res: NLPResult, K: int, per_interval: int = 10) -> ControlHistory:
    """The shared elevator and throttle of a K-scenario result as a dense piecewise-linear
    history: :func:`ocp.landing.solution.control_history` of the controls after the K
    scenarios' states."""
    return control_history(res, per_interval, first=_NS * K)


def robust_plan(
    scenario: Scenario,
    winds: Sequence[WindField] | None = None,
    settings: RobustPlanSettings | None = None,
    x_start_state: np.ndarray | None = None,
    aircraft: Aircraft | None = None,
) -> RobustPlan:
    """Plan one control history for the landing through every wind of ``winds``.

    Parameters
    ----------
    scenario
        Aircraft and aerodynamics, approach, objective (J's weights, reference angle),
        ``[ocp]`` (mode -> weight ``w``, bounds, ``J_ref``/``acc_ref``, altitude floor,
        regularization) and ``[solver]`` settings.
    winds
        The K wind fields planned for (each at scale 1); ``None``: the scenario's own
        wind alone (K = 1, the nominal plan from the approach start).  The Monte Carlo's
        draws come from :func:`ocp.guidance.robust.robust_plan_for_draws`.
    settings
        Mesh, horizon and iteration limit (``scenarios`` and ``seed`` are the draws'
        settings, unused here).
    x_start_state
        The common start ``[x, h, vx, vh, theta, q, power, delta_e, throttle]`` (9,) in
        SI units; ``None``: :func:`approach_trim_start` (the trimmed approach, where the
        guided flights start).
    aircraft
        The scenario's aircraft, if already built (``scenario.aircraft()`` otherwise).

    Returns
    -------
    RobustPlan
        Also when IPOPT fails (an infeasible draw set is a result: ``success`` False with
        its ``status`` and ``max_violation``).
    """
    settings = settings or RobustPlanSettings()
    aircraft = scenario.aircraft() if aircraft is None else aircraft
    cfg = ocp_config(scenario)
    duration = cfg.options.duration if settings.duration_s is None else settings.duration_s
    options = replace(with_aero_box(cfg.options, aircraft), horizon="time", duration=duration)
    solver = cfg.solver
    if settings.max_iter is not None:
        solver = replace(solver, max_iter=settings.max_iter)
    winds = [scenario.wind()] if winds is None else list(winds)
    ocp = RobustPlanOCP(aircraft, winds, scenario.objective, options, settings.intervals, solver)
    start = approach_trim_start(scenario, aircraft) if x_start_state is None else x_start_state
    return ocp.plan(ocp.solve(ocp.params(start, cfg.objective)))
