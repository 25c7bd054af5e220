"""Batched time-series simulation: a whole population of landing flights at once.

The paper's method rests on "an efficient time-series flight simulation".  Here the
augmented landing state of the OCP (the 7 flight states plus the elevator ``delta_e``, rad,
and the throttle command, -) is integrated by fixed-step RK4 for ``N`` flights together:
one compiled step (JIT when a C compiler is there, :mod:`ocp.solver.jit_cache`), its
``mapaccum`` over the horizon and a threaded ``map`` over the population, so one call of
CasADi flies everything, with the Kriging aerodynamics evaluated inside the compiled step.

The controls of a step are the *rates* of the elevator (rad/s) and of the throttle
command (1/s), constant over the step: elevator and throttle are piecewise linear, exactly
what a rate-limited actuator following knots does (:mod:`ocp.landing.knots`).  The
fixed-control flights of the paper have zero rates.

The step's own first stage gives the acceleration at its start, so the outputs along the
flight (acceleration, angle of attack, airspeed, Mach) come with the integration at no
extra model evaluation.  Accuracy against CVODES at 1e-9 (``landing-opt benchmark
simulation``): docs/comparison.md.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.model import atmosphere
from ocp.model.dynamics import OUTPUT_NAMES, LongitudinalDynamics
from ocp.solver.jit_cache import compiler_available, jit_options

__all__ = ["BatchSimulator", "BatchFlights", "EntryTrim", "BATCH_OUTPUTS", "SPOOL_SUBSTEPS"]

#: Outputs recorded along every flight (at each grid time).
BATCH_OUTPUTS = ("acc", "alpha", "V", "mach")
#: RK4 substeps of the engine spool inside one step (even).
SPOOL_SUBSTEPS = 8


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
        names = ("x", "h", "vx", "vh", "theta", "q", "power", "delta_e", "throttle")
        return self.states[:, :, names.index(name)]


class BatchSimulator:
    """Fixed-step RK4 of the augmented landing state for many flights at once.

    Parameters
    ----------
    dyn
        Equations of motion (aircraft, wind).
    duration
        Horizon, s.
    dt
        Largest step, s; the horizon is split into ``ceil(duration / dt)`` equal steps.
    threads
        Threads of the population map (default: up to 2, the cores of this machine).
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
        self.threads = int(threads or min(2, os.cpu_count() or 1))
        use_jit = compiler_available() if jit is None else bool(jit)
        self.compiled = use_jit
        self._step, self._out = self._build(use_jit)
        self._fly: dict[int, ca.Function] = {}
        self._final: dict[int, ca.Function] = {}

    def _build(self, use_jit: bool) -> tuple[ca.Function, ca.Function]:
        dyn = self.dyn
        x = ca.SX.sym("x", 9)
        r = ca.SX.sym("r", 2)
        ws = ca.SX.sym("ws")
        h = ca.SX.sym("h")  # the step, s: an input, so one compiled step serves every dt

        def f(z: ca.SX) -> ca.SX:
            return ca.vertcat(dyn.f(z[:7], z[7:9], ws), r)

        # The engine's spool is stiff (eigenvalue about -20 1/s at the approach: the
        # smoothed rate limit), the rest of the aircraft is not (|lambda| < 1.1 1/s): the
        # power level is integrated on its own by RK4 on ``SPOOL_SUBSTEPS`` substeps (its
        # rate depends only on power, throttle command and altitude, no aerodynamics), and
        # its values at the half and full step enter the stages of the step.
        pw, thr, alt = ca.SX.sym("pw"), ca.SX.sym("thr"), ca.SX.sym("alt")
        probe = ca.vertcat(0.0, alt, 70.0, 0.0, 0.0, 0.0, pw)
        rate = ca.Function("spool", [pw, thr, alt], [dyn.f(probe, ca.vertcat(0.0, thr), ws)[6]])
        m = SPOOL_SUBSTEPS
        hs = h / m
        p_s, vals = x[6], []
        for i in range(m):
            s0 = i * hs

            def g(pv, sv):  # noqa: ANN001, ANN202
                return rate(pv, x[8] + sv * r[1], x[1] + sv * x[3])

            a1 = g(p_s, s0)
            a2 = g(p_s + 0.5 * hs * a1, s0 + 0.5 * hs)
            a3 = g(p_s + 0.5 * hs * a2, s0 + 0.5 * hs)
            a4 = g(p_s + hs * a3, s0 + hs)
            p_s = p_s + hs / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            vals.append(p_s)
        p_half, p_end = vals[m // 2 - 1], vals[-1]

        def with_power(z: ca.SX, pv: ca.SX) -> ca.SX:
            return ca.vertcat(z[:6], pv, z[7:9])

        k1 = f(x)
        k2 = f(with_power(x + 0.5 * h * k1, p_half))
        k3 = f(with_power(x + 0.5 * h * k2, p_half))
        k4 = f(with_power(x + h * k3, p_end))
        xn = with_power(x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), p_end)
        y = dyn.outputs(x[:7], x[7:9], ws)
        sel = ca.vertcat(*(y[OUTPUT_NAMES.index(n)] for n in BATCH_OUTPUTS))
        opts = jit_options(("-O2",)) if use_jit else {}
        step = ca.Function("batch_rk4", [x, r, ws, h], ca.cse([xn, sel]), opts)
        out = ca.Function("batch_out", [x, ws], [ca.cse(sel)])
        return step, out

    def _functions(self, n: int) -> tuple[ca.Function, ca.Function]:
        if n not in self._fly:
            run = self._step.mapaccum("fly", self.n_steps, [0], [0])
            par = "thread" if self.threads > 1 and n > 1 else "serial"
            self._fly[n] = run.map(n, par, self.threads) if par == "thread" else run.map(n)
            self._final[n] = self._out.map(n)
        return self._fly[n], self._final[n]

    def fly(self, x0: np.ndarray, controls: np.ndarray, wind_scale: float = 1.0) -> BatchFlights:
        """Fly ``N`` flights.

        Parameters
        ----------
        x0
            Initial flight states (7 entries), shape (N, 7).
        controls
            Elevator (rad) and throttle command (-) at the grid times :attr:`t`, shape
            (N, n_steps + 1, 2); linear in between (the rates of each step are constant).
        wind_scale
            Wind multiplier (0 = still air).
        """
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        N = x0.shape[0]
        if x0.shape[1] != 7:
            raise ValueError(f"x0 has shape {x0.shape}, expected (N, 7)")
        controls = np.asarray(controls, dtype=float)
        if controls.shape != (N, self.n_steps + 1, 2):
            raise ValueError(
                f"controls have shape {controls.shape}, expected ({N}, {self.n_steps + 1}, 2)"
            )
        fly, final = self._functions(N)
        rates = np.diff(controls, axis=1) / self.dt
        R = rates.transpose(2, 0, 1).reshape(2, N * self.n_steps)
        xa0 = np.column_stack([x0, controls[:, 0, :]])
        X, Y = fly(xa0.T, R, float(wind_scale), self.dt)
        X = np.asarray(X).reshape(9, N, self.n_steps).transpose(1, 2, 0)
        Y = np.asarray(Y).reshape(len(BATCH_OUTPUTS), N, self.n_steps).transpose(1, 2, 0)
        yf = np.asarray(final(X[:, -1, :].T, float(wind_scale))).T  # (N, n_out)
        states = np.concatenate([xa0[:, None, :], X], axis=1)
        Yall = np.concatenate([Y, yf[:, None, :]], axis=1)
        outputs = {n: Yall[:, :, i] for i, n in enumerate(BATCH_OUTPUTS)}
        return BatchFlights(self.t, states, outputs)


class EntryTrim:
    """Steady flight at the entry of the approach, for many entry Mach numbers at once.

    The OCP's trimmed entry (:mod:`ocp.landing.problem`): at ``(x0, h0)`` the aircraft flies
    at Mach ``mach0`` on the air-relative path angle ``gamma`` through the local wind, with
    zero acceleration, pitch rate and spool rate.  Unknowns: pitch attitude (rad), elevator
    (rad) and throttle (-, the engine power equal to it); Newton's method from the
    still-air trim of the approach, batched by a CasADi ``rootfinder`` map.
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
        self.guess = np.asarray(guess, dtype=float)
        z = ca.SX.sym("z", 3)  # theta, delta_e, throttle
        par = ca.SX.sym("par", 2)  # mach0, wind_scale
        state = self._state(par[0], par[1], z)
        xdot = dyn.f(state[:7], state[7:9], par[1])
        res = ca.vertcat(xdot[2] / dyn.g0, xdot[3] / dyn.g0, xdot[5])
        g = ca.Function("entry_residual", [z, par], [res])
        self._residual = g
        self._solve = ca.rootfinder(
            "entry_trim", "newton", g, {"error_on_fail": False, "max_iter": 50, "abstol": 1e-12}
        )
        self._maps: dict[int, tuple[ca.Function, ca.Function]] = {}

    def _state(self, mach0, wind_scale, z):  # noqa: ANN001, ANN202
        V0 = mach0 * atmosphere.speed_of_sound(self.h0)
        if self.dyn.wind is None:
            Wx, Wh = 0.0, 0.0
        else:
            Wx, Wh = self.dyn.wind.wind(self.x0, self.h0)
            Wx, Wh = Wx * wind_scale, Wh * wind_scale
        vx = V0 * np.cos(self.gamma) + Wx
        vh = V0 * np.sin(self.gamma) + Wh
        return ca.vertcat(self.x0, self.h0, vx, vh, z[0], 0.0, z[2], z[1], z[2])

    def states(
        self, mach0: np.ndarray, wind_scale: float = 1.0, tol: float = 1e-8
    ) -> tuple[np.ndarray, np.ndarray]:
        """Augmented entry states (N, 9) and whether each trim converged (N,) (residual
        below ``tol`` in g and rad/s^2, throttle within [0, 1])."""
        mach0 = np.atleast_1d(np.asarray(mach0, dtype=float))
        N = mach0.size
        if N not in self._maps:
            self._maps[N] = (self._solve.map(N), self._residual.map(N))
        solve, resid = self._maps[N]
        P = np.vstack([mach0, np.full(N, float(wind_scale))])
        Z = np.asarray(solve(np.tile(self.guess[:, None], (1, N)), P))
        r = np.abs(np.asarray(resid(Z, P))).max(axis=0)
        ok = np.isfinite(r) & (r < tol) & (Z[2] >= 0.0) & (Z[2] <= 1.0)
        X = np.vstack(
            [
                np.asarray(self._state(m, wind_scale, z)).ravel()
                for m, z in zip(mach0, Z.T, strict=True)
            ]
        )
        return X, ok
