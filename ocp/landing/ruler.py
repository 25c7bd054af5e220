"""One ruler for every front: an optimal plan re-flown on a fine time grid, and the
acceleration bound enforced between the collocation points.

The OCP measures acc_max at its constraint points (0.6 s apart at the default mesh) and J
by the transcription's quadrature; simulations measure both on their own grid.  Here every
optimal plan is re-flown from its initial state with its own control representation (the
elevator and throttle *rates* linear inside each mesh interval, so the elevator and the
throttle are exactly the plan's quadratic pieces) by the project's fixed-step RK4
(:mod:`ocp.model.integrator`, the one the batched simulations of the GA methods fly) on a
grid of at most ``dt`` (default 0.05 s), aligned with the mesh nodes, and J and acc_max
are evaluated on that grid (trapezoidal J, the same integrand, references and terminal
penalty as the OCP).  RK4 at 0.05 s against CVODES at 1e-9: below 5 mm of altitude on
the small scenario's plan
(``tests/ocp/landing/test_ruler_entry.py::test_rk4_ruler_matches_cvodes``).

Where the fine-grid acceleration exceeds the OCP's bound by more than ``tol`` (2 %), the
bound is backed off (``acc_scale = 1 / (1 + excess)`` times the previous scale) and the
problem re-solved, warm, until it holds (:func:`solve_on_ruler`).

Every other path constraint and state bound of the landing OCP is checked on the same grid
(:func:`path_violations`: altitude floor, angle of attack, airspeed, Mach, attitude,
power; the normalization of the GA methods' :mod:`ocp.population.scoring`), for OCP
plans and GA designs alike: a flight whose summed normalized violation on the ruler
exceeds :data:`RULER_FEASIBILITY_TOL` is infeasible, whichever method proposed it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ocp.landing.design import DESIGN_NAMES
from ocp.landing.problem import LandingOCP
from ocp.landing.solution import LandingSolution, make_solution
from ocp.landing.warm_start import WARM_MAX_ITER, solve_warm_or_cold
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.integrator import LandingRK4
from ocp.model.landing_model import declared_bounds, landing_envelope
from ocp.model.objectives import running_cost, terminal_cost
from ocp.model.trajectory import Trajectory
from ocp.solver.jit_cache import JitFunctions, build_compiled
from ocp.solver.nlp import NLPResult

__all__ = [
    "FineGrid",
    "Measurement",
    "RulerSolution",
    "solve_on_ruler",
    "design_of",
    "path_violations",
    "PATH_TERMS",
    "RULER_DT_S",
    "RULER_FEASIBILITY_TOL",
]

RULER_DT_S = 0.05  # s: the largest step of the ruler's grid
#: Largest summed normalized path violation of a feasible flight on the ruler (-): 0.1 is
#: 1 m below the altitude floor, 1 mrad of angle of attack or attitude, 0.1 m/s of
#: airspeed, 0.001 of Mach or of power, so that a plan riding a bound between its
#: collocation points by a hair stays feasible, and anything a pilot would notice does not.
RULER_FEASIBILITY_TOL = 0.1
#: The landing model's bounds of the attitude and power (the same for every aircraft).
_THETA, _Q, _POWER = (declared_bounds(n) for n in ("theta", "q", "power"))
#: The path terms of :func:`path_violations` and their scales (the violation is the largest
#: excess along the flight divided by the scale).
PATH_TERMS = {
    "altitude": "h >= h_floor, 10 m",
    "alpha": "alpha in the aircraft's and database's range, 0.01 rad",
    "airspeed": "V in [V_min, V_max], 1 m/s",
    "mach": "Mach in the database's box, 0.01",
    "attitude": (
        f"theta in [{_THETA[0]:g}, {_THETA[1]:g}] rad and q in [{_Q[0]:g}, {_Q[1]:g}] rad/s, "
        "0.01 rad (rad/s)"
    ),
    "power": f"power in [{_POWER[0]:g}, {_POWER[1]:g}], 0.01",
}


def path_violations(
    h: np.ndarray,
    alpha: np.ndarray,
    V: np.ndarray,
    mach: np.ndarray,
    theta: np.ndarray,
    q: np.ndarray,
    power: np.ndarray,
    h_floor: float,
    alpha_range: tuple[float, float],
    V_range: tuple[float, float],
    mach_range: tuple[float, float],
) -> dict[str, float]:
    """The normalized path violations of one flight (0 = within the bound), :data:`PATH_TERMS`.

    ``h`` m, ``alpha`` rad, ``V`` m/s, ``mach`` -, ``theta`` rad, ``q`` rad/s, ``power`` -,
    each shape (n,) on the flight's grid; the bounds are the landing OCP's (the state
    bounds and the path constraints of :mod:`ocp.model.landing_model`).  A non-finite sample
    counts as a violation of 1000 scales."""

    def excess(v: np.ndarray, scale: float) -> float:
        v = np.asarray(v, float)
        if v.size == 0:
            return 0.0
        worst = np.nan_to_num(v, nan=1e3 * scale, posinf=1e3 * scale, neginf=0.0).max()
        return max(float(worst), 0.0) / scale

    a_lo, a_hi = alpha_range
    theta, q, power = (np.asarray(v, float) for v in (theta, q, power))
    return {
        "altitude": excess(h_floor - np.asarray(h), 10.0),
        "alpha": excess(np.maximum(alpha - a_hi, a_lo - alpha), 0.01),
        "airspeed": excess(np.maximum(V - V_range[1], V_range[0] - V), 1.0),
        "mach": excess(np.maximum(mach - mach_range[1], mach_range[0] - mach), 0.01),
        "attitude": max(
            excess(np.maximum(theta - _THETA[1], _THETA[0] - theta), 0.01),
            excess(np.maximum(q - _Q[1], _Q[0] - q), 0.01),
        ),
        "power": excess(np.maximum(power - _POWER[1], _POWER[0] - power), 0.01),
    }


@dataclass(frozen=True)
class Measurement:
    """An optimal plan measured on the fine grid.

    Attributes
    ----------
    J, acc_max
        The objectives on the fine grid (J in m^2 s + deg^2 s, acc_max in m/s^2).
    t_acc_max_s
        When acc_max occurs, s.
    J_ocp, acc_max_ocp
        The same from the OCP (quadrature; largest acceleration at its constraint points).
    excess
        ``acc_max / acc_max_ocp - 1``: how far the acceleration between the constraint
        points exceeds the OCP's (fraction).
    bound_excess
        ``acc_max / bound - 1`` for the OCP's acceleration bound (``eps`` when finite,
        else the epigraph ``a_max``; -1 for a J-only solve, which has no bound).
    dt_s
        Largest step of the grid, s.
    trajectory
        The re-flown trajectory on the fine grid.
    violations
        Its normalized path violations (:func:`path_violations`; 0 = within the bound).
    """

    J: float
    acc_max: float
    t_acc_max_s: float
    J_ocp: float
    acc_max_ocp: float
    excess: float
    bound_excess: float
    dt_s: float
    trajectory: Trajectory
    violations: dict[str, float] = field(default_factory=dict)

    @property
    def violation(self) -> float:
        """Summed normalized path violation on the fine grid, -."""
        return float(sum(self.violations.values()))

    @property
    def feasible(self) -> bool:
        """Every path constraint holds on the fine grid (within
        :data:`RULER_FEASIBILITY_TOL`)."""
        return self.violation <= RULER_FEASIBILITY_TOL


class FineGrid:
    """The ruler: landing-OCP plans re-flown by the project's fixed-step RK4
    (:class:`ocp.model.integrator.LandingRK4`) on a grid aligned with the mesh nodes
    (build once per OCP, reuse).

    Parameters
    ----------
    ocp
        The landing OCP whose plans are measured.
    dt
        Largest step, s; each mesh interval is split into ``ceil(h / dt)`` equal steps.
    """

    def __init__(self, ocp: LandingOCP, dt: float = RULER_DT_S) -> None:
        if not 0.0 < dt <= 1.0:
            raise ValueError(f"ruler step dt = {dt!r} s outside (0, 1]")
        self.ocp, self.dt = ocp, float(dt)
        # Compiled to C when the NLP's per-point model is (in the background, like it,
        # when the NLP's options say so).
        opts = ocp.nlp.options.jit_function_options(derivatives=0)

        def build(jit: JitFunctions) -> LandingRK4:
            return LandingRK4(ocp.dyn, OUTPUT_NAMES, opts or None, make_function=jit.function)

        self._build = build
        self._rk4, self._compiling = build_compiled(build, ocp.nlp.options.jit_background)

    @property
    def rk4(self) -> LandingRK4:
        """The integrator (compiled once its background compilation has finished)."""
        if self._compiling is not None and self._compiling.done():
            self._compiling = None
            self._rk4 = self._build(JitFunctions(background=False))
        return self._rk4

    def grid(self, result: NLPResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fine times (n+1,), the plan's rates at the step starts and ends ((n, 2) each:
        linear in time inside every mesh interval, the OCP's control representation)."""
        tn, R = result.t_nodes, result.u_nodes
        ts = [np.zeros(0)]
        for k in range(tn.size - 1):
            h = tn[k + 1] - tn[k]
            m = max(1, int(np.ceil(h / self.dt - 1e-9)))
            ts.append(tn[k] + h * np.linspace(0.0, 1.0, m + 1)[:-1])
        t = np.append(np.concatenate(ts), tn[-1])
        r = np.column_stack([np.interp(t, tn, R[:, j]) for j in range(R.shape[1])])
        return t, r[:-1], r[1:]

    def fly(self, result: NLPResult) -> Trajectory:
        """The plan of ``result`` re-flown from its initial state on the fine grid."""
        t, ra, rb = self.grid(result)
        p = self.ocp.dynamics_params(result.params)
        X, Y = self.rk4.fly(result.x_nodes[:1], ra[None], rb[None], np.diff(t), p)
        X, Y = X[0], Y[0]
        return Trajectory(t=t, states=X[:, :7], controls=X[:, 7:9], outputs=Y, label="ruler")

    def measure(self, sol: LandingSolution) -> Measurement:
        """J and acc_max of ``sol``'s plan on the fine grid, against the OCP's."""
        res = sol.result
        traj = self.fly(res)
        p = self.ocp.unpack(res.params)
        spec, opt = self.ocp.objective, self.ocp.options
        if opt.entry == "paper" and opt.free_design:
            de_ref = float(res.v[self.ocp.problem.static_names.index("delta_e0")])
        else:
            de_ref = p.delta_e0
        # "held": the flight's own initial elevator (the re-flown plan starts at the OCP's).
        de_ref = spec.elevator_ref(de_ref, float(traj["delta_e"][0]))
        a0 = p.a0
        L = running_cost(traj["x"], traj["h"], traj["delta_e"], p.x0[0], p.x0[1], a0, de_ref, spec)
        J = float(np.trapezoid(L, traj.t)) + float(
            terminal_cost(traj["vx"][-1], traj["vh"][-1], a0, spec)
        )
        acc = traj["acc"]
        k = int(np.argmax(acc))
        eps = p.objective.eps
        if not p.objective.bounds_acceleration:  # J only: no acceleration bound to exceed
            bound = np.inf
        else:
            bound = eps if eps is not None else float(sol.a_max)
        return Measurement(
            J=J,
            acc_max=float(acc[k]),
            t_acc_max_s=float(traj.t[k]),
            J_ocp=float(sol.J),
            acc_max_ocp=float(sol.acc_max),
            excess=float(acc[k] / sol.acc_max - 1.0),
            bound_excess=float(acc[k] / bound - 1.0) if bound > 0 else np.inf,
            dt_s=self.dt,
            trajectory=traj,
            violations=self.violations(traj),
        )

    def violations(self, traj: Trajectory) -> dict[str, float]:
        """The normalized path violations of ``traj`` against the OCP's bounds."""
        env = landing_envelope(self.ocp.dyn.aircraft.limits, self.ocp.options)
        return path_violations(
            traj["h"],
            traj["alpha"],
            traj["V"],
            traj["mach"],
            traj["theta"],
            traj["q"],
            traj["power"],
            env.bounds("h")[0],
            env.path["alpha"],
            env.path["airspeed"],
            env.path["mach"],
        )


@dataclass(frozen=True)
class RulerSolution:
    """A solve measured on the ruler, after the back-off rounds.

    Attributes
    ----------
    solution
        The last solve.
    measurement
        Its fine-grid measurement.
    rounds
        Back-off re-solves done (0: the bound held within ``tol`` at once).
    first_excess
        ``bound_excess`` of the first solve (before any back-off).
    iterations
        IPOPT iterations of all solves (an abandoned warm start's included).
    design
        ``(alpha0 rad, mach0 -, theta0 rad, delta_e0 rad)`` of the last solve.
    warm_retried
        The warm start failed (or passed ``warm_max_iter``) and the solve was redone
        from the default guess.
    warm_abandoned
        Why (:attr:`ocp.landing.warm_start.WarmSolve.abandoned`; ``None``: not abandoned).
    """

    solution: LandingSolution
    measurement: Measurement
    rounds: int
    first_excess: float
    iterations: int
    design: tuple[float, float, float, float]
    warm_retried: bool = False
    warm_abandoned: str | None = None


def design_of(ocp: LandingOCP, res: NLPResult) -> tuple[float, float, float, float]:
    """The design of a solve: its static design variables (free design) or parameters."""
    if ocp.options.free_design:
        names = ocp.problem.static_names
        d = [res.v[names.index(n)] for n in DESIGN_NAMES]
    else:
        d = ocp.unpack(res.params).design
    return tuple(float(v) for v in d)  # type: ignore[return-value]


def solve_on_ruler(
    ocp: LandingOCP,
    params: np.ndarray,
    ruler: FineGrid,
    warm: NLPResult | None = None,
    tol: float = 0.02,
    max_rounds: int = 4,
    warm_max_iter: int | None = WARM_MAX_ITER,
    acc_floor: float | None = None,
) -> RulerSolution:
    """Solve, measure on the ruler, and back the acceleration bound off while the fine-grid
    acceleration exceeds it by more than ``tol`` (only where a bound is active), at most
    ``max_rounds`` times and while each round lowers the excess.

    A warm start that fails or has not converged in ``warm_max_iter`` iterations (``None``:
    IPOPT's limit) is redone once from the default guess
    (:func:`ocp.landing.warm_start.solve_warm_or_cold`).  A failed solve is returned as
    it is (measured from its last iterate); a failed or useless back-off round keeps the
    previous solve (its ``bound_excess`` tells by how much the bound is exceeded on the
    ruler: near the least acceleration, where the acceleration between the collocation
    points is of the size of the bound).

    ``acc_floor`` (m/s^2): the least acceleration the OCP reaches at its constraint points
    (the acc-only optimum's); a back-off round whose bound ``acc_scale eps`` would fall
    below it cannot be met and is not tried (such a round ran 580 IPOPT iterations into a
    failed restoration on the exact front's nadir)."""
    p = np.array(params, dtype=float)
    ws = solve_warm_or_cold(ocp, p, warm, warm_max_iter)
    sol = make_solution(ocp, ws.result)
    m = ruler.measure(sol)
    first, its, rounds = m.bound_excess, sol.iterations + ws.lost_iterations, 0
    lp = ocp.unpack(p)
    active = lp.objective.bounds_acceleration
    while sol.success and active and m.bound_excess > tol and rounds < max_rounds:
        scale = lp.acc_scale / (1.0 + m.bound_excess)
        eps = lp.objective.eps
        if acc_floor is not None and eps is not None and eps * scale < acc_floor:
            break
        lp = replace(lp, acc_scale=scale)
        p = ocp.pack(lp)
        res2 = ocp.solve(p, warm=sol.result)
        rounds += 1
        its += res2.iterations
        if not res2.success:
            break
        sol2 = make_solution(ocp, res2)
        m2 = ruler.measure(sol2)
        if m2.bound_excess >= m.bound_excess:
            break
        sol, m = sol2, m2
    design = design_of(ocp, sol.result)
    return RulerSolution(
        sol, m, rounds, first, its, design, warm_retried=ws.retried, warm_abandoned=ws.abandoned
    )
