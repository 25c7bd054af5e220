"""Abort landing in the presence of windshear: the classic maximin benchmark.

Boeing 727 point-mass model in feet and seconds (Miele, Wang, Tzeng, Melvin, JOTA 55,
1987; Bulirsch, Montrone, Pesch, JOTA 70, 1991; Betts, *Practical Methods for Optimal
Control*, 2nd ed., 2010).  The aircraft aborts a landing at 600 ft in the Miele windshear
(:func:`ocp.model.wind_models.miele_A`, :func:`~ocp.model.wind_models.miele_B`); the pilot ramps the
power setting up and the only control is the angle-of-attack rate.  The objective is to
*maximize the minimum altitude* over ``[0, 40 s]``, posed with an epigraph static variable
``h_min`` and the path constraint ``h(t) >= h_min`` at every collocation point.

Everything is built from plain ``casadi.Function`` objects and solved with the generic
:class:`~ocp.solver.problem.OptimalControlProblem` / :class:`~ocp.solver.nlp.CollocationNLP`: this
module is also the tutorial of how a user poses their own problem
(``docs/guides/abort_landing.md``).

States ``[x ft, h ft, V ft/s, gamma rad, alpha rad, t s]``, control ``[alpha_dot rad/s]``,
parameter ``[k]`` (windshear intensity, 1 = published case)::

    xdot     = V cos(gamma) + Wx
    hdot     = V sin(gamma) + Wh
    Vdot     = T/m cos(alpha + delta) - D/m - g sin(gamma) - (Wx' cos(gamma) + Wh' sin(gamma))
    gammadot = T/(m V) sin(alpha + delta) + L/(m V) - g/V cos(gamma)
               + (Wx' sin(gamma) - Wh' cos(gamma)) / V
    alphadot = u,    tdot = 1

with the *exact* wind rates along the path (:func:`wind_rates`)::

    Wx' = k A'(x) xdot,    Wh' = (k / h*) (B'(x) xdot h + B(x) hdot)

Time is a state (``tdot = 1``, ``t(0) = 0``) because the power ramp
``beta(t) = min(beta0 + beta_dot t, 1)`` depends on time and the dynamics ``f(x, u, p)``
does not take time.  The ramp keeps its published kink at ``sigma = (1 - beta0)/beta_dot``;
a mesh node is placed exactly at ``sigma`` (:func:`ramp_mesh`) so that every collocation
interval sees a smooth right-hand side.  ``C_L`` has the published quadratic correction
above ``alpha_star``, which is already C1 (the correction and its slope vanish at the
join); it is used as published.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from ocp.model import symbolic as sym
from ocp.model.wind_models import MIELE_H_STAR_FT, miele_A, miele_B, miele_dA, miele_dB
from ocp.solver.collocation import make_transcription
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult, SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem

__all__ = [
    "AbortLandingConstants",
    "AbortLandingSolution",
    "STATE_NAMES",
    "CONTROL_NAMES",
    "power_setting",
    "lift_coefficient",
    "wind_rates",
    "abort_landing_dynamics",
    "abort_landing_problem",
    "ramp_mesh",
    "initial_guess",
    "solver_options",
    "solve_abort_landing",
    "mesh_convergence",
    "build_nlp",
    "guess_from",
    "with_constants",
]

STATE_NAMES = ("x", "h", "V", "gamma", "alpha", "t")
CONTROL_NAMES = ("alpha_dot",)


@dataclass(frozen=True)
class AbortLandingConstants:
    """Published constants of the abort-landing problem (feet, seconds, radians).

    Sources (see ``docs/guides/abort_landing.md``): Bulirsch, Montrone, Pesch (1991), Betts (2010),
    as implemented in ICLOCS2 ``WindshearGoAround.m``.  ``m`` is ``150000 lb / g``.
    """

    m: float = 4662.0  # lb s^2 / ft
    g: float = 32.172  # ft / s^2
    rho: float = 2.203e-3  # lb s^2 / ft^4
    S: float = 1560.0  # ft^2
    delta: float = math.radians(2.0)  # thrust inclination, rad (3.49e-2)
    A0: float = 4.456e4  # lb
    A1: float = -2.398e1  # lb s / ft
    A2: float = 1.442e-2  # lb s^2 / ft^2
    B0: float = 0.15523333333
    B1: float = 0.1236914764  # 1/rad
    B2: float = 2.420265075  # 1/rad^2
    C0: float = 0.7125
    C1: float = 6.087676573  # 1/rad
    C2: float = -9.027717451  # 1/rad^2
    alpha_star: float = math.radians(12.0)  # C_L join, rad
    alpha_max: float = 0.3002  # rad
    u_max: float = math.radians(3.0)  # |alpha_dot| bound, rad/s (0.05236)
    beta0: float = 0.3825  # power setting at t = 0
    beta_dot: float = 0.2  # 1/s
    x0: float = 0.0  # ft
    h0: float = 600.0  # ft
    V0: float = 239.7  # ft/s
    gamma0: float = -0.03925  # rad
    alpha0: float = 0.1283  # rad
    gamma_f: float | None = 0.12969  # final flight-path angle, rad (None: free)
    tf: float = 40.0  # s
    h_star: float = MIELE_H_STAR_FT  # ft

    @property
    def sigma(self) -> float:
        """End of the power ramp, s: ``(1 - beta0) / beta_dot`` (3.0875 s)."""
        return (1.0 - self.beta0) / self.beta_dot

    def __post_init__(self) -> None:
        for name in ("m", "g", "rho", "S", "tf", "V0", "beta_dot", "u_max", "h_star"):
            v = getattr(self, name)
            if not v > 0:
                raise ValueError(f"AbortLandingConstants.{name} = {v!r}; must be > 0")
        if not 0.0 < self.beta0 <= 1.0:
            raise ValueError(f"AbortLandingConstants.beta0 = {self.beta0!r}; allowed (0, 1]")
        if not self.alpha0 <= self.alpha_max:
            raise ValueError(
                f"AbortLandingConstants.alpha0 = {self.alpha0!r} above alpha_max "
                f"= {self.alpha_max!r}"
            )


def power_setting(t: Any, c: AbortLandingConstants, width_s: float = 0.0) -> Any:
    """Power setting ``beta(t) = min(beta0 + beta_dot t, 1)`` (-).

    Parameters
    ----------
    t
        Time, s (float, array or CasADi symbol).
    c
        Constants.
    width_s
        0 (default) keeps the published kink at ``sigma``; a positive width (s) uses the
        C-infinity ``1 - softplus(1 - beta0 - beta_dot t)``, error at most
        ``beta_dot width_s log 2`` at ``sigma``.
    """
    ramp = c.beta0 + c.beta_dot * t
    if width_s < 0:
        raise ValueError(f"ramp width_s = {width_s!r}; must be >= 0")
    if width_s == 0:
        return sym.if_else(t < c.sigma, ramp, 1.0 + 0.0 * t)
    return 1.0 - sym.softplus_kink(1.0 - ramp, c.beta_dot * width_s)


def lift_coefficient(alpha: Any, c: AbortLandingConstants) -> Any:
    """``C_L = C0 + C1 alpha (+ C2 (alpha - alpha_star)^2 above alpha_star)``; C1 at the join."""
    z = alpha - c.alpha_star
    return c.C0 + c.C1 * alpha + c.C2 * sym.if_else(z > 0, z * z, 0.0 * z)


def wind_rates(x: Any, h: Any, V: Any, gamma: Any, k: Any = 1.0, h_star: float = 1000.0):
    """Wind and its exact time derivative along the path (feet, seconds).

    Parameters
    ----------
    x, h
        Position and altitude, ft.
    V, gamma
        Airspeed, ft/s, and air-relative flight-path angle, rad.
    k
        Windshear intensity (-).
    h_star
        Reference altitude of ``Wh = k (h / h_star) B(x)``, ft.

    Returns
    -------
    Wx, Wh, Wx_dot, Wh_dot
        Wind components (ft/s) and ``dW/dt = dW/dx xdot + dW/dh hdot`` (ft/s^2) with
        ``xdot = V cos(gamma) + Wx``, ``hdot = V sin(gamma) + Wh``.
    """
    A, B = miele_A(x), miele_B(x)
    wx = k * A
    wh = k * (h / h_star) * B
    xdot = V * sym.cos(gamma) + wx
    hdot = V * sym.sin(gamma) + wh
    wx_dot = k * miele_dA(x) * xdot
    wh_dot = (k / h_star) * (miele_dB(x) * xdot * h + B * hdot)
    return wx, wh, wx_dot, wh_dot


def abort_landing_dynamics(
    c: AbortLandingConstants | None = None, ramp_width_s: float = 0.0
) -> ca.Function:
    """``f(x[6], u[1], p[1]) -> xdot[6]`` as an SX ``casadi.Function`` (see module docstring)."""
    c = c or AbortLandingConstants()
    X = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 1)
    p = ca.SX.sym("p", 1)
    x, h, V, gam, alpha, t = (X[i] for i in range(6))
    k = p[0]
    wx, wh, wx_dot, wh_dot = wind_rates(x, h, V, gam, k, c.h_star)
    T = power_setting(t, c, ramp_width_s) * (c.A0 + c.A1 * V + c.A2 * V * V)
    qS = 0.5 * c.rho * c.S * V * V
    D = qS * (c.B0 + c.B1 * alpha + c.B2 * alpha * alpha)
    L = qS * lift_coefficient(alpha, c)
    sg, cg = ca.sin(gam), ca.cos(gam)
    rhs = ca.vertcat(
        V * cg + wx,
        V * sg + wh,
        T / c.m * ca.cos(alpha + c.delta) - D / c.m - c.g * sg - (wx_dot * cg + wh_dot * sg),
        (T * ca.sin(alpha + c.delta) + L) / (c.m * V)
        - c.g / V * cg
        + (wx_dot * sg - wh_dot * cg) / V,
        u[0],
        1.0,
    )
    return ca.Function("abort_landing_f", [X, u, p], [rhs], ["x", "u", "p"], ["xdot"])


def abort_landing_problem(
    c: AbortLandingConstants | None = None, ramp_width_s: float = 0.0
) -> OptimalControlProblem:
    """The maximin OCP: maximize ``h_min`` subject to ``h(t) >= h_min`` (static ``v = [h_min]``).

    Boundary conditions: all six initial states fixed (``t(0) = 0``), and
    ``gamma(tf) = gamma_f`` when ``c.gamma_f`` is not ``None``.  Bounds: ``alpha <= alpha_max``,
    ``|alpha_dot| <= u_max``; the others are wide, inactive safety bounds.  Parameter
    ``p = [k]``.
    """
    c = c or AbortLandingConstants()
    f = abort_landing_dynamics(c, ramp_width_s)
    X, U = ca.SX.sym("x", 6), ca.SX.sym("u", 1)
    V, P = ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    path = ca.Function("path", [X, U, V, P], [X[1] - V[0]])  # h - h_min >= 0
    x0s, xfs = ca.SX.sym("x0", 6), ca.SX.sym("xf", 6)
    mayer = ca.Function("mayer", [x0s, xfs, V, P], [-V[0]])  # maximize h_min
    u0s, ufs = ca.SX.sym("u0", 1), ca.SX.sym("uf", 1)
    init = np.array([c.x0, c.h0, c.V0, c.gamma0, c.alpha0, 0.0])
    b = [x0s - ca.DM(init)]
    names = [f"{n}(0)" for n in STATE_NAMES]
    if c.gamma_f is not None:
        b.append(xfs[3] - c.gamma_f)
        names.append("gamma(tf)")
    boundary = ca.Function("boundary", [x0s, xfs, u0s, ufs, V, P], [ca.vertcat(*b)])
    nb = len(names)
    lo = [-1e4, 0.0, 100.0, -0.6, -c.alpha_max, -c.tf]
    hi = [2e4, 2e3, 500.0, 0.6, c.alpha_max, 2.0 * c.tf]
    return OptimalControlProblem(
        dynamics=f,
        x_bounds=Bounds.of(lo, hi, 6, "x"),
        u_bounds=Bounds.of(-c.u_max, c.u_max, 1, "u"),
        x_scale=np.array([1e3, 1e2, 1e2, 0.1, 0.1, 10.0]),
        u_scale=np.array([0.05]),
        tf=c.tf,
        v_bounds=Bounds.of(0.0, 2e3, 1, "v"),
        v_scale=np.array([100.0]),
        path=path,
        path_bounds=Bounds.of(0.0, np.inf, 1, "path"),
        mayer=mayer,
        boundary=boundary,
        boundary_bounds=Bounds.of(0.0, 0.0, nb, "boundary"),
        objective_scale=100.0,
        state_names=STATE_NAMES,
        control_names=CONTROL_NAMES,
        static_names=("h_min",),
        param_names=("k",),
        path_names=("h - h_min",),
        boundary_names=tuple(names),
    )


def ramp_mesh(n_intervals: int, tf: float, sigma: float) -> np.ndarray:
    """Interval fractions (N,) with a node exactly at ``sigma``; near-uniform elsewhere.

    The intervals before ``sigma`` and after it are each uniform, their numbers chosen
    so that both lengths are close to ``tf / N``.
    """
    n = int(n_intervals)
    if n < 2:
        raise ValueError(f"n_intervals = {n_intervals!r}; need >= 2 to place a node at sigma")
    if not 0.0 < sigma < tf:
        return np.full(n, 1.0 / n)
    n1 = min(max(1, round(sigma / tf * n)), n - 1)
    first = np.full(n1, sigma / tf / n1)
    rest = np.full(n - n1, (1.0 - sigma / tf) / (n - n1))
    return np.concatenate([first, rest])


def initial_guess(c: AbortLandingConstants | None = None, n: int = 41) -> Guess:
    """A crude guess: level flight at ``V0`` and ``alpha0`` for the whole 40 s, ``h_min = 500``."""
    c = c or AbortLandingConstants()
    t = np.linspace(0.0, c.tf, n)
    x = np.column_stack(
        [
            c.x0 + c.V0 * t,
            np.full(n, c.h0),
            np.full(n, c.V0),
            np.zeros(n),
            np.full(n, c.alpha0),
            t,
        ]
    )
    return Guess(t=t, x=x, u=np.zeros((n, 1)), v=np.array([500.0]))


def solver_options(symbolic: str = "SX", **ipopt: Any) -> SolverOptions:
    """The IPOPT settings of the benchmark (tolerances 1e-8; SX graph by default).

    ``symbolic="MX"`` uses the toolkit's mapped (and, with gcc, JIT-compiled) per-point
    model instead; extra keyword arguments are raw IPOPT options.
    """
    if symbolic not in ("SX", "MX"):
        raise ValueError(f"symbolic = {symbolic!r}; allowed 'SX', 'MX'")
    return SolverOptions(symbolic=symbolic, tol=1e-8, constr_viol_tol=1e-8, ipopt_options=ipopt)


@dataclass(frozen=True)
class AbortLandingSolution:
    """One solve of the benchmark.

    Attributes
    ----------
    h_min_ft
        Optimal maximin altitude (the epigraph variable), ft.
    status, success, iterations, solve_s
        IPOPT status, success flag, iterations and solver wall time (s).
    build_s
        Time to build the NLP and the solver, s.
    N, transcription
        Mesh intervals and transcription name.
    n_variables, n_constraints
        NLP size.
    result
        The full :class:`~ocp.solver.nlp.NLPResult` (trajectory at nodes and points).
    """

    h_min_ft: float
    status: str
    success: bool
    iterations: int
    solve_s: float
    build_s: float
    N: int
    transcription: str
    n_variables: int
    n_constraints: int
    result: NLPResult = field(repr=False)

    def summary(self) -> dict[str, Any]:
        """The JSON-able fields (no arrays)."""
        return {
            "h_min_ft": self.h_min_ft,
            "status": self.status,
            "iterations": self.iterations,
            "solve_s": self.solve_s,
            "build_s": self.build_s,
            "N": self.N,
            "transcription": self.transcription,
            "n_variables": self.n_variables,
        }


def build_nlp(
    n_intervals: int,
    transcription: str = "hermite-simpson",
    c: AbortLandingConstants | None = None,
    options: SolverOptions | None = None,
    ramp_width_s: float = 0.0,
    degree: int = 3,
) -> CollocationNLP:
    """The benchmark NLP on :func:`ramp_mesh` (node at the end of the power ramp)."""
    c = c or AbortLandingConstants()
    tr = make_transcription(transcription, n_intervals, degree=degree)
    tr = tr.with_mesh(n_intervals, ramp_mesh(n_intervals, c.tf, c.sigma))
    problem = abort_landing_problem(c, ramp_width_s)
    return CollocationNLP(problem, tr, options or solver_options())


def solve_abort_landing(
    n_intervals: int = 100,
    transcription: str = "hermite-simpson",
    c: AbortLandingConstants | None = None,
    k: float = 1.0,
    guess: Guess | None = None,
    options: SolverOptions | None = None,
    ramp_width_s: float = 0.0,
    degree: int = 3,
) -> AbortLandingSolution:
    """Build and solve the benchmark once.

    Parameters
    ----------
    n_intervals
        Mesh intervals N.
    transcription
        ``"hermite-simpson"`` (default), ``"trapezoidal"`` or ``"radau"``.
    c
        Constants (published values by default).
    k
        Windshear intensity (NLP parameter).
    guess
        Initial guess (default :func:`initial_guess`).
    options
        Solver options (default :func:`solver_options`).
    ramp_width_s
        Power-ramp smoothing width, s (0: published kink, node at ``sigma``).
    degree
        Radau degree.
    """
    c = c or AbortLandingConstants()
    if not 0.0 <= k <= 5.0:
        raise ValueError(f"windshear intensity k = {k!r}; allowed [0, 5]")
    nlp = build_nlp(n_intervals, transcription, c, options, ramp_width_s, degree)
    res = nlp.solve(np.array([k]), guess or initial_guess(c))
    return AbortLandingSolution(
        h_min_ft=float(res.v[0]),
        status=res.status,
        success=res.success,
        iterations=res.iterations,
        solve_s=res.solve_s,
        build_s=nlp.build_s,
        N=int(n_intervals),
        transcription=transcription,
        n_variables=nlp.n_z,
        n_constraints=nlp.n_g,
        result=res,
    )


def guess_from(sol: AbortLandingSolution) -> Guess:
    """A time-series guess from a previous solution (all constraint points), for a new mesh."""
    r = sol.result
    return Guess(t=r.t_points, x=r.x_points, u=r.u_points, v=r.v)


def mesh_convergence(
    transcription: str = "hermite-simpson",
    start_n: int = 50,
    max_n: int = 400,
    tol_ft: float = 0.01,
    c: AbortLandingConstants | None = None,
    k: float = 1.0,
    ramp_width_s: float = 0.0,
) -> tuple[list[AbortLandingSolution], AbortLandingSolution | None]:
    """Solve on N = start_n, 2 start_n, ... <= max_n, each warm-started from the last.

    Stops when ``h_min`` changes by less than ``tol_ft`` between two meshes.

    Returns
    -------
    runs, converged
        All solves in order, and the first one whose change from its predecessor is
        below ``tol_ft`` (``None`` if the tolerance was not met up to ``max_n``).
    """
    if start_n < 2 or max_n < start_n:
        raise ValueError(f"mesh sizes: start_n = {start_n!r}, max_n = {max_n!r}; need 2 <= start")
    if not tol_ft > 0:
        raise ValueError(f"tol_ft = {tol_ft!r}; must be > 0")
    c = c or AbortLandingConstants()
    runs: list[AbortLandingSolution] = []
    n, guess = int(start_n), None
    while n <= max_n:
        sol = solve_abort_landing(n, transcription, c, k, guess, ramp_width_s=ramp_width_s)
        runs.append(sol)
        if len(runs) > 1 and sol.success and runs[-2].success:
            if abs(sol.h_min_ft - runs[-2].h_min_ft) < tol_ft:
                return runs, sol
        guess = guess_from(sol) if sol.success else guess
        n *= 2
    return runs, None


def with_constants(**changes: Any) -> AbortLandingConstants:
    """Published constants with some replaced, e.g. ``with_constants(gamma_f=None)``."""
    return replace(AbortLandingConstants(), **changes)
