"""Batched time-series simulation: a whole population of landing flights at once.

The paper's method rests on "an efficient time-series flight simulation".  Here the
augmented landing state of the OCP (the 7 flight states plus the elevator ``delta_e``, rad,
and the throttle command, -) is integrated by the project's fixed-step RK4
(:class:`ocp.model.integrator.LandingRK4`, the engine spool on its own substeps) for ``N``
flights together: one compiled step (JIT when a C compiler is there,
:mod:`ocp.solver.jit_cache`), its ``mapaccum`` over the horizon and a threaded ``map``
over the population, so one call of CasADi flies everything, with the Kriging
aerodynamics evaluated inside the compiled step.

The controls of a step are the *rates* of the elevator (rad/s) and of the throttle
command (1/s).  By default they are constant over the step: elevator and throttle are
piecewise linear, exactly what a rate-limited actuator following knots does
(:mod:`ocp.population.knots`); the fixed-control flights of the paper have zero rates.
Given the rates at the grid times (linear in between), the flight is an OCP plan's
quadratic control pieces, flown as the ruler flies them (:mod:`ocp.landing.ruler`).

The step's own first stage gives the acceleration at its start, so the outputs along the
flight (acceleration, angle of attack, airspeed, Mach) come with the integration at no
extra model evaluation.  Accuracy against CVODES at 1e-9 (``landing-opt benchmark
simulation``): docs/reference/ga_simulation.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.model import atmosphere
from ocp.model.dynamics import LongitudinalDynamics
from ocp.model.integrator import AUG_STATE_NAMES, SPOOL_SUBSTEPS, LandingRK4
from ocp.model.trim import steady_glide_residual
from ocp.solver.jit_cache import compiler_available, jit_options

__all__ = ["BatchSimulator", "BatchFlights", "EntryTrim", "BATCH_OUTPUTS", "SPOOL_SUBSTEPS"]

#: Outputs recorded along every flight (at each grid time).
BATCH_OUTPUTS = ("acc", "alpha", "V", "mach")


@dataclass(frozen=True)
class BatchFlights:
    """``N`` flights on one time grid.

    Attributes
    ----------
    t
        Grid times, s, shape (n + 1,).
    states
        Augmented states ``(x, h, vx, vh, theta, q, power, delta_e, throttle)``, shape
        (N, n + 1, 9), SI units and radians.
    outputs
        :data:`BATCH_OUTPUTS` -> array (N, n + 1): acceleration m/s^2, angle of attack rad,
        airspeed m/s, Mach -.
    """

    t: np.ndarray
    states: np.ndarray
    outputs: dict[str, np.ndarray]

    def __len__(self) -> int:
        return int(self.states.shape[0])

    def state(self, name: str) -> np.ndarray:
        """One augmented state along every flight, shape (N, n + 1)."""
        return self.states[:, :, AUG_STATE_NAMES.index(name)]


class BatchSimulator:
    """The landing flights of a population on one uniform grid (fixed-step RK4).

    Parameters
    ----------
    dyn
        Equations of motion (aircraft, wind).
    duration
        Horizon, s.
    dt
        Largest step, s; the horizon is split into ``ceil(duration / dt)`` equal steps.
    threads
        Threads of the population map (default: up to 2).
    jit
        Compile the step to C (default: when a compiler is available).
    """

    def __init__(
        self,
        dyn: LongitudinalDynamics,
        duration: float,
        dt: float = 0.2,
        threads: int | None = None,
        jit: bool | None = None,
    ) -> None:
        if not 0.0 < dt <= 5.0:
            raise ValueError(f"simulation step dt = {dt!r} s outside (0, 5]")
        if not duration > 0.0:
            raise ValueError(f"duration = {duration!r} s must be positive")
        if dyn.n_p != 1:
            raise ValueError(
                f"the batched simulation takes wind_scale only; wind_params {dyn.wind_params}"
            )
        self.dyn = dyn
        self.n_steps = max(1, int(np.ceil(duration / dt - 1e-9)))
        self.dt = float(duration) / self.n_steps
        self.t = np.linspace(0.0, float(duration), self.n_steps + 1)
        use_jit = compiler_available() if jit is None else bool(jit)
        opts = jit_options(("-O2",)) if use_jit else None
        self.rk4 = LandingRK4(dyn, BATCH_OUTPUTS, opts, threads)
        self.threads = self.rk4.threads
        self.compiled = use_jit

    def fly(
        self,
        x0: np.ndarray,
        controls: np.ndarray,
        wind_scale: float = 1.0,
        rates: np.ndarray | None = None,
    ) -> BatchFlights:
        """Fly ``N`` flights.

        Parameters
        ----------
        x0
            Initial flight states (7 entries), shape (N, 7).
        controls
            Elevator (rad) and throttle command (-) at the grid times :attr:`t`, shape
            (N, n_steps + 1, 2).
        wind_scale
            Wind multiplier (0 = still air).
        rates
            ``None``: the controls are linear between the grid times (the rates of each
            step constant).  Else the elevator (rad/s) and throttle (1/s) rates at the
            grid times, shape (N, n_steps + 1, 2), linear in between: the controls are
            their integral, quadratic in each step, and must equal ``controls`` at the
            grid times (within 1e-9).
        """
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        N = x0.shape[0]
        if x0.shape[1] != 7:
            raise ValueError(f"x0 has shape {x0.shape}, expected (N, 7)")
        controls = np.asarray(controls, dtype=float)
        shape = (N, self.n_steps + 1, 2)
        if controls.shape != shape:
            raise ValueError(f"controls have shape {controls.shape}, expected {shape}")
        if rates is None:
            ra = rb = np.diff(controls, axis=1) / self.dt
        else:
            rates = np.asarray(rates, dtype=float)
            if rates.shape != shape:
                raise ValueError(f"rates have shape {rates.shape}, expected {shape}")
            ra, rb = rates[:, :-1], rates[:, 1:]
            gap = np.abs(controls[:, 0:1] + _integral(ra, rb, self.dt) - controls)
            if gap.size and float(np.max(gap)) > 1e-9:
                raise ValueError(
                    f"controls differ from the integral of the rates by {np.max(gap):.3g}"
                )
        xa0 = np.column_stack([x0, controls[:, 0, :]])
        h = np.full(self.n_steps, self.dt)
        states, Y = self.rk4.fly(xa0, ra, rb, h, np.array([float(wind_scale)]))
        outputs = {n: Y[:, :, i] for i, n in enumerate(BATCH_OUTPUTS)}
        return BatchFlights(self.t, states, outputs)


def _integral(ra: np.ndarray, rb: np.ndarray, dt: float) -> np.ndarray:
    """The increments of the controls at the grid times for rates linear in every step
    (trapezoid: exact), shape (N, n + 1, 2) with 0 at the start."""
    inc = np.cumsum(0.5 * dt * (ra + rb), axis=1)
    return np.concatenate([np.zeros_like(inc[:, :1]), inc], axis=1)


class EntryTrim:
    """Steady flight at the entry of the approach, for many entry Mach numbers at once.

    The OCP's trimmed entry (:mod:`ocp.landing.problem`): at ``(x0, h0)`` the aircraft flies
    at Mach ``mach0`` on the air-relative path angle ``gamma`` through the local wind, with
    zero acceleration, pitch rate and spool rate.  The equations are those of the still-air
    trim, :func:`ocp.model.trim.steady_glide_residual` (unknowns angle of attack rad,
    elevator rad and throttle -, the engine power equal to it), with the airspeed
    ``mach0 * a(h0)`` and the wind scale as parameters: Newton's method from the still-air
    trim of the approach, batched by a CasADi ``rootfinder`` map.  In still air each entry
    is :func:`ocp.model.trim.trim_glide` at its airspeed.

    Parameters
    ----------
    dyn
        Equations of motion (``p = [wind_scale]`` only).
    x0, h0
        Entry position and altitude, m.
    gamma
        Air-relative flight-path angle, rad.
    guess
        Newton start ``(theta rad, delta_e rad, throttle -)``.
    """

    def __init__(
        self,
        dyn: LongitudinalDynamics,
        x0: float,
        h0: float,
        gamma: float,
        guess: tuple[float, float, float],
    ) -> None:
        if dyn.n_p != 1:
            raise ValueError(f"the entry trim takes wind_scale only; wind_params {dyn.wind_params}")
        self.dyn, self.x0, self.h0, self.gamma = dyn, float(x0), float(h0), float(gamma)
        theta, delta_e, throttle = (float(g) for g in guess)
        self.guess = np.array([theta - self.gamma, delta_e, throttle])  # alpha, de, throttle
        z = ca.SX.sym("z", 3)  # alpha, delta_e, throttle
        par = ca.SX.sym("par", 2)  # mach0, wind_scale
        state, res = self._glide(par[0], par[1], z)
        g = ca.Function("entry_residual", [z, par], [res])
        self._residual = g
        self._state_of = ca.Function("entry_state", [z, par], [ca.vertcat(state, z[1], z[2])])
        self._solve = ca.rootfinder(
            "entry_trim", "newton", g, {"error_on_fail": False, "max_iter": 50, "abstol": 1e-12}
        )
        self._maps: dict[int, tuple[ca.Function, ca.Function, ca.Function]] = {}

    def _glide(self, mach0: ca.SX, wind_scale: ca.SX, z: ca.SX) -> tuple[ca.SX, ca.SX]:
        """State (7,) and steady-glide residual (3,) at Mach ``mach0`` through the wind."""
        V0 = mach0 * atmosphere.speed_of_sound(self.h0)
        if self.dyn.wind is None:
            wind: tuple[ca.SX | float, ca.SX | float] = (0.0, 0.0)
        else:
            Wx, Wh = self.dyn.wind.wind(self.x0, self.h0)
            wind = (Wx * wind_scale, Wh * wind_scale)
        return steady_glide_residual(
            self.dyn, z, V0, self.gamma, self.h0, self.x0, p=wind_scale, wind=wind
        )

    def states(
        self, mach0: np.ndarray, wind_scale: float = 1.0, tol: float = 1e-8
    ) -> tuple[np.ndarray, np.ndarray]:
        """Augmented entry states (N, 9) and whether each trim converged (N,) (residual
        below ``tol`` in g and rad/s^2, throttle within [0, 1])."""
        mach0 = np.atleast_1d(np.asarray(mach0, dtype=float))
        N = mach0.size
        if N not in self._maps:
            self._maps[N] = (self._solve.map(N), self._residual.map(N), self._state_of.map(N))
        solve, resid, state = self._maps[N]
        P = np.vstack([mach0, np.full(N, float(wind_scale))])
        Z = np.asarray(solve(np.tile(self.guess[:, None], (1, N)), P))
        r = np.abs(np.asarray(resid(Z, P))).max(axis=0)
        ok = np.isfinite(r) & (r < tol) & (Z[2] >= 0.0) & (Z[2] <= 1.0)
        X = np.asarray(state(Z, P)).T
        return X, ok
