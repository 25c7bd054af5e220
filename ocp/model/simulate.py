"""Time-series simulation of the longitudinal dynamics.

Two kinds of input:

* a :class:`ControlHistory` (piecewise constant or piecewise linear in time), integrated
  interval by interval with CasADi's CVODES (BDF, adaptive step, tolerances below);
* a control law ``u = law(t, x)``, held constant over each output sample (zero-order hold,
  as a digital controller would), also with CVODES.

One integrator is built per :class:`Simulator` (the ODE written in normalized time over an
interval, with the interval length and the two end controls as parameters), so any grid
and any control history reuse it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from ocp.model.dynamics import OUTPUT_NAMES, LongitudinalDynamics
from ocp.model.trajectory import Trajectory

__all__ = ["ControlHistory", "Simulator", "simulate"]


@dataclass(frozen=True)
class ControlHistory:
    """Controls as a function of time.

    Parameters
    ----------
    t
        Knot times, s, shape (n,), increasing.
    u
        Controls at the knots, shape (n, 2): ``(delta_e rad, throttle)``.
    kind
        ``"linear"`` interpolates between knots; ``"constant"`` holds ``u[k]`` on
        ``[t[k], t[k+1])``.  Beyond the last knot the last value is held.
    """

    t: np.ndarray
    u: np.ndarray
    kind: Literal["linear", "constant"] = "linear"

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float).ravel()
        u = np.atleast_2d(np.asarray(self.u, dtype=float))
        if u.shape != (t.size, 2):
            raise ValueError(f"ControlHistory.u: shape {u.shape}, expected ({t.size}, 2)")
        if t.size < 1 or np.any(np.diff(t) <= 0):
            raise ValueError("ControlHistory.t must be a non-empty strictly increasing grid")
        if self.kind not in ("linear", "constant"):
            raise ValueError(f"ControlHistory.kind = {self.kind!r}; allowed 'linear', 'constant'")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "u", u)

    @classmethod
    def constant(cls, u: tuple[float, float] | np.ndarray) -> ControlHistory:
        """The same control for all time (the paper's fixed control)."""
        return cls(np.array([0.0]), np.atleast_2d(np.asarray(u, dtype=float)), "constant")

    @classmethod
    def from_rates(
        cls,
        t: np.ndarray,
        c: np.ndarray,
        rates: np.ndarray,
        per_interval: int = 10,
        rates_end: np.ndarray | None = None,
    ) -> ControlHistory:
        """Controls whose rates are linear in time on each interval, as a dense
        piecewise-linear history: the one conversion of an optimal-control result (the
        landing OCP's, the robust plan's, a replayed plan's) into controls.

        On interval ``k`` of length ``h`` the controls are the exact integrals
        ``c(t) = c_k + r_k s + (r'_k - r_k) s^2 / (2 h)`` (``s = t - t_k``), sampled
        ``per_interval`` times; the last node closes the history.

        Parameters
        ----------
        t
            Node times, s, shape (n,), increasing.
        c
            Controls ``(delta_e rad, throttle -)`` at the nodes, shape (n, 2).
        rates
            Control rates (rad/s, 1/s): at the nodes, shape (n, 2), so ``r'_k = r_{k+1}``;
            or, with ``rates_end``, at the start of each interval, shape (n - 1, 2).
        per_interval
            Samples per interval (>= 1).
        rates_end
            Rates at the end of each interval, shape (n - 1, 2) (``None``: continuous
            rates, ``rates[1:]``).
        """
        t = np.asarray(t, dtype=float).ravel()
        c = np.asarray(c, dtype=float)
        R = np.asarray(rates, dtype=float)
        r0, r1 = (R[:-1], R[1:]) if rates_end is None else (R, np.asarray(rates_end, float))
        if c.shape != (t.size, 2) or r0.shape != (t.size - 1, 2) or r1.shape != r0.shape:
            raise ValueError(
                f"ControlHistory.from_rates: shapes t {t.shape}, c {c.shape}, rates "
                f"{R.shape}; expected (n,), (n, 2) and (n, 2) or (n - 1, 2) with rates_end"
            )
        if per_interval < 1:
            raise ValueError(f"per_interval = {per_interval!r} must be at least 1")
        ts, us = [], []
        for k in range(t.size - 1):
            h = t[k + 1] - t[k]
            s = np.linspace(0.0, h, per_interval, endpoint=False)
            ts.append(t[k] + s)
            us.append(c[k] + np.outer(s, r0[k]) + np.outer(s**2 / (2 * h), r1[k] - r0[k]))
        ts.append(t[-1:])
        us.append(c[-1:])
        return cls(np.concatenate(ts), np.vstack(us), kind="linear")

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        """Controls at time(s) ``t``: shape (2,) or (n, 2)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        if self.kind == "linear" and self.t.size > 1:
            out = np.column_stack([np.interp(tt, self.t, self.u[:, j]) for j in range(2)])
        else:
            idx = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.t.size - 1)
            out = self.u[idx]
        return out[0] if np.ndim(t) == 0 else out


class Simulator:
    """Reusable CVODES simulator of one :class:`LongitudinalDynamics`.

    Parameters
    ----------
    dyn
        Equations of motion.
    rtol, atol
        CVODES relative and absolute tolerances.
    """

    def __init__(self, dyn: LongitudinalDynamics, rtol: float = 1e-9, atol: float = 1e-9):
        self.dyn = dyn
        self.rtol = rtol
        self.atol = atol
        x = ca.SX.sym("x", dyn.n_x)
        s = ca.SX.sym("s")  # normalized time in [0, 1]
        par = ca.SX.sym("par", 2 * dyn.n_u + 1 + dyn.n_p)  # u0, u1, dt, p
        u0 = par[0 : dyn.n_u]
        u1 = par[dyn.n_u : 2 * dyn.n_u]
        dt = par[2 * dyn.n_u]
        p = par[2 * dyn.n_u + 1 :]
        u = u0 + s * (u1 - u0)
        ode = dt * dyn.f(x, u, p)
        self._integrator = ca.integrator(
            "sim",
            "cvodes",
            {"x": x, "t": s, "p": par, "ode": ode},
            0.0,
            1.0,
            {"abstol": atol, "reltol": rtol, "max_num_steps": 100000},
        )

    def step(
        self,
        x: np.ndarray,
        u0: np.ndarray,
        u1: np.ndarray,
        dt: float,
        wind_scale: float,
        params: np.ndarray | None = None,
    ) -> np.ndarray:
        """Integrate one interval of length ``dt`` (s) with controls linear from u0 to u1
        (``params``: the dynamics' whole ``p``, overriding ``wind_scale``)."""
        par = np.concatenate([u0, u1, [dt], self.dyn.checked_params(wind_scale, params)])
        return np.asarray(self._integrator(x0=x, p=par)["xf"]).ravel()

    def run(
        self,
        x0: np.ndarray,
        t: np.ndarray,
        controls: ControlHistory | Callable[[float, np.ndarray], np.ndarray],
        wind_scale: float = 1.0,
        label: str = "",
        stop_altitude: float | None = None,
        stop_at_ground: bool = False,
        params: np.ndarray | None = None,
    ) -> Trajectory:
        """Simulate from ``x0`` over the output grid ``t``.

        Parameters
        ----------
        x0
            Initial state (7,).
        t
            Output times, s, shape (n,), increasing, ``t[0]`` is the initial time.
        controls
            A :class:`ControlHistory` (its knots inside each output interval are honoured
            by splitting the interval) or a law ``law(t, x) -> (delta_e, throttle)``
            applied with zero-order hold over each output interval.
        wind_scale
            Wind multiplier (0 = still air).
        label
            Trajectory label.
        stop_altitude
            Stop (and truncate the trajectory) at the first output time with ``h`` below
            this altitude, m; ``None`` runs to ``t[-1]``.
        stop_at_ground
            End the flight at ground contact (``h = 0``): the last sample is the contact
            point, interpolated linearly inside the output interval where ``h`` changes
            sign (its time is then not on ``t``).  Below the ground the model means
            nothing (the microburst's downdraft turns into an updraft there).
        params
            The dynamics' whole parameter vector ``p`` (wind-parameter values other than
            the model's); overrides ``wind_scale``.
        """
        t = np.asarray(t, dtype=float).ravel()
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("simulation grid t must have >= 2 strictly increasing times")
        x = np.asarray(x0, dtype=float).ravel()
        if x.size != self.dyn.n_x:
            raise ValueError(f"x0 has {x.size} entries, expected {self.dyn.n_x}")
        xs = [x]
        us = []
        contact_t: float | None = None
        is_history = isinstance(controls, ControlHistory)
        for k in range(t.size - 1):
            ta, tb = t[k], t[k + 1]
            if is_history:
                us.append(controls(ta))
                inner = controls.t[(controls.t > ta) & (controls.t < tb)]
                knots = np.concatenate([[ta], inner, [tb]])
                for a, b in zip(knots[:-1], knots[1:], strict=True):
                    ua = controls(a)
                    ub = controls(b) if controls.kind == "linear" else ua
                    x = self.step(x, ua, ub, b - a, wind_scale, params)
            else:
                uk = np.asarray(controls(ta, x), dtype=float).ravel()
                us.append(uk)
                x = self.step(x, uk, uk, tb - ta, wind_scale, params)
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"simulation diverged at t = {tb:.3f} s (state {x})")
            if stop_at_ground and x[1] <= 0.0 < xs[-1][1]:
                frac = xs[-1][1] / (xs[-1][1] - x[1])  # linear inside the output interval
                x = xs[-1] + frac * (x - xs[-1])
                x[1] = 0.0
                contact_t = ta + frac * (tb - ta)
                xs.append(x)
                break
            xs.append(x)
            if stop_altitude is not None and x[1] < stop_altitude:
                break
        n = len(xs)
        times = t[:n] if contact_t is None else np.append(t[: n - 1], contact_t)
        if is_history:
            us.append(controls(times[-1]))
        else:
            us.append(np.asarray(controls(times[-1], xs[-1]), dtype=float).ravel())
        X = np.array(xs)
        U = np.array(us)
        _, out = self.dyn.evaluate(X, U, wind_scale, params)

        Y = np.column_stack([out[k] for k in OUTPUT_NAMES])
        return Trajectory(t=times, states=X, controls=U, outputs=Y, label=label)


def simulate(
    dyn: LongitudinalDynamics,
    x0: np.ndarray,
    t: np.ndarray,
    controls: ControlHistory | Callable[[float, np.ndarray], np.ndarray],
    wind_scale: float = 1.0,
    label: str = "",
) -> Trajectory:
    """One-shot convenience wrapper around :class:`Simulator` (builds the integrator)."""
    return Simulator(dyn).run(x0, t, controls, wind_scale=wind_scale, label=label)
