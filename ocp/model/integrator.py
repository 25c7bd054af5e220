"""Fixed-step RK4 of the landing dynamics: one step, a horizon, a population.

Every fixed-step flight of the project is integrated here: the ruler's re-flight of OCP
plans (:mod:`ocp.landing.ruler`), the batched population simulation of the genetic
algorithms (:mod:`ocp.population.simulator`), the robust plan's flown guess
(:mod:`ocp.guidance.robust_plan`) and the engine command of the JSBSim replay
(:mod:`ocp.validate.replay`).  CVODES (:mod:`ocp.model.simulate`) is the variable-step
reference they are checked against.

State and controls of the landing step (augmented, as the OCP)::

    x = [x, h, vx, vh, theta, q, power, delta_e, throttle]   (m, m/s, rad, rad/s, -)
    r = [d delta_e/dt (rad/s), d throttle/dt (1/s)]

The rates are linear in time inside a step, from ``ra`` at its start to ``rb`` at its
end: constant rates (``ra = rb``) fly piecewise-linear controls (the GA's knots, the
paper's fixed controls), linear rates fly the OCP's quadratic control pieces exactly.

The engine's spool is stiff (eigenvalue about -20 1/s at the approach, the smoothed rate
limit), the rest of the aircraft is not (|lambda| < 1.1 1/s): classical RK4 on the whole
state is unstable beyond about 0.14 s.  The power level is therefore integrated on its
own by RK4 on :data:`SPOOL_SUBSTEPS` substeps of every step (its rate depends only on
power, throttle command and altitude, :func:`ocp.model.dynamics.spool_rate`; the
altitude inside the step is ``h + vh s``), and its values at the half and the full step
enter the stages of the step.  That is one scheme for every step size, 4th order in the
step for the airframe.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ocp.model.dynamics import OUTPUT_NAMES, LongitudinalDynamics, spool_rate
from ocp.model.landing_model import AUG_STATE_NAMES

__all__ = [
    "AUG_STATE_NAMES",
    "SPOOL_SUBSTEPS",
    "LandingRK4",
    "rk4",
    "rk4_function",
    "spool_function",
    "spool_history",
]

#: RK4 substeps of the engine spool inside one step (even: the half step is a substep end).
SPOOL_SUBSTEPS = 8

#: The most flights :meth:`LandingRK4.fly` sends to CasADi in one call; more are flown in
#: chunks of this many.  The memory of a call grows with its flights (the re-measurement of
#: a GA front of 11 000 designs on the 0.05 s ruler took 14 GB in one call), its speed per
#: flight does not past a few hundred.
MAX_FLIGHTS_PER_CALL = 512

#: The mapped flight functions :class:`LandingRK4` keeps, the most recently used sizes.
MAPPED_KEPT = 8

Stage = Callable[[float, Any], Any]


def rk4(f: Stage, y: Any, h: Any) -> tuple[Any, Any]:
    """One classical RK4 step of ``dy/dt = f(c, y)``, ``c`` the stage's fraction of the
    step (0, 1/2, 1), on numbers or CasADi symbols.

    Returns the state after the step and the derivative at its start (``f(0, y)``).
    """
    k1 = f(0.0, y)
    k2 = f(0.5, y + 0.5 * h * k1)
    k3 = f(0.5, y + 0.5 * h * k2)
    k4 = f(1.0, y + h * k3)
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), k1


def rk4_function(f: ca.Function, name: str = "rk4") -> ca.Function:
    """The RK4 step of ``dx/dt = f(x, r, p)`` with the input ``r`` linear in time.

    ``f`` takes ``(x (n_x), r (n_r), p (n_p))``; the step is the Function
    ``(x, ra, rb, h, p) -> (x_next, xdot at the start)`` for ``r`` going from ``ra`` to
    ``rb`` over the step of ``h`` (s).  Plain RK4 on the whole state: for dynamics without
    a stiff part, or a step well inside RK4's stability limit.
    """
    x = ca.SX.sym("x", f.size1_in(0))
    ra, rb = ca.SX.sym("ra", f.size1_in(1)), ca.SX.sym("rb", f.size1_in(1))
    h, p = ca.SX.sym("h"), ca.SX.sym("p", f.size1_in(2))
    xn, k1 = rk4(lambda c, z: f(z, ra + c * (rb - ra), p), x, h)
    return ca.Function(
        name, [x, ra, rb, h, p], [xn, k1], ["x", "ra", "rb", "h", "p"], ["x_next", "xdot"]
    )


def spool_function(thrust: object) -> ca.Function:
    """``(power, throttle, h) -> d(power)/dt`` (1/s) of a thrust model's spool
    (:func:`ocp.model.dynamics.spool_rate`)."""
    pw, thr, alt = ca.SX.sym("power"), ca.SX.sym("throttle"), ca.SX.sym("h")
    return ca.Function("spool", [pw, thr, alt], [spool_rate(thrust, pw, thr, alt)])


def spool_history(
    thrust: object, power0: float, t: np.ndarray, throttle: np.ndarray, h: np.ndarray
) -> np.ndarray:
    """The spooled power (-) along the grid ``t`` (s), from ``power0``, by RK4 on every
    interval of the grid with the throttle command (-) and the altitude (m) linear
    between their grid values (the engine alone: the airframe is given)."""
    t, thr, alt = (np.asarray(a, float).ravel() for a in (t, throttle, h))
    if not (t.size == thr.size == alt.size and t.size >= 2):
        raise ValueError(f"spool_history: t, throttle, h sizes {t.size}, {thr.size}, {alt.size}")
    rate = spool_function(thrust)
    p, ta, tb, ha, hb, dt = (ca.SX.sym(n) for n in ("p", "ta", "tb", "ha", "hb", "dt"))
    pn, _ = rk4(lambda c, v: rate(v, ta + c * (tb - ta), ha + c * (hb - ha)), p, dt)
    step = ca.Function("spool_rk4", [p, ta, tb, ha, hb, dt], [pn])
    n = t.size - 1
    run = step.mapaccum("spool", n, [0], [0])
    P = run(
        float(power0),
        thr[:-1][None],
        thr[1:][None],
        alt[:-1][None],
        alt[1:][None],
        np.diff(t)[None],
    )
    return np.concatenate([[float(power0)], np.asarray(P).ravel()])


def _kept(cache: OrderedDict, key: Any, make: Callable[[], ca.Function]) -> ca.Function:
    """``cache[key]``, made by ``make`` when missing, the most recently used of at most
    :data:`MAPPED_KEPT` entries."""
    if key in cache:
        cache.move_to_end(key)
    else:
        cache[key] = make()
        while len(cache) > MAPPED_KEPT:
            cache.popitem(last=False)
    return cache[key]


class LandingRK4:
    """Fixed-step RK4 of the augmented landing state (build once, fly many).

    Parameters
    ----------
    dyn
        Equations of motion (aircraft, wind, wind parameters).
    outputs
        Outputs of :data:`ocp.model.dynamics.OUTPUT_NAMES` recorded at every grid time.
    options
        CasADi Function options of the step (e.g. JIT compilation to C,
        :func:`ocp.solver.jit_cache.jit_options`); ``None``: the SX virtual machine.
    threads
        Threads of the population map (default: up to 2).
    make_function
        ``(name, inputs, outputs, name_in, name_out, options) -> Function`` making the step
        (default ``casadi.Function``; a JIT cache may make it uncompiled while it compiles,
        :class:`ocp.solver.jit_cache.JitFunctions`).

    The step is the Function ``(x (9), ra (2), rb (2), h, p (n_p)) -> (x_next (9), y)``
    with ``y`` the outputs at the step's start (its first stage's model evaluation), ``h``
    the step (s, an input: one compiled step serves every grid) and ``p`` the dynamics'
    parameter vector ``[wind_scale, *wind_params]``.
    """

    def __init__(
        self,
        dyn: LongitudinalDynamics,
        outputs: Sequence[str] = OUTPUT_NAMES,
        options: Mapping[str, Any] | None = None,
        threads: int | None = None,
        make_function: Callable[..., ca.Function] | None = None,
    ) -> None:
        bad = [n for n in outputs if n not in OUTPUT_NAMES]
        if bad:
            raise ValueError(f"outputs {bad} not among {OUTPUT_NAMES}")
        self.dyn, self.output_names = dyn, tuple(outputs)
        self.threads = int(threads or min(2, os.cpu_count() or 1))
        opts = dict(options or {})
        self.compiled = bool(opts.get("jit", False))
        self._make = make_function or ca.Function
        self.step, self.out = self._build(opts)
        self._runs: OrderedDict[tuple[int, int], ca.Function] = OrderedDict()
        self._finals: OrderedDict[int, ca.Function] = OrderedDict()

    def _build(self, opts: dict[str, Any]) -> tuple[ca.Function, ca.Function]:
        dyn = self.dyn
        x = ca.SX.sym("x", 9)
        ra, rb = ca.SX.sym("ra", 2), ca.SX.sym("rb", 2)
        h = ca.SX.sym("h")
        p = ca.SX.sym("p", dyn.n_p)
        rate = spool_function(dyn.aircraft.thrust)

        def throttle(s: ca.SX) -> ca.SX:  # the command at time s into the step
            return x[8] + ra[1] * s + (rb[1] - ra[1]) * s**2 / (2.0 * h)

        m = SPOOL_SUBSTEPS
        hs = h / m
        p_s, powers = x[6], []
        for i in range(m):
            s0 = i * hs

            def g(c: float, pv: ca.SX, s0: ca.SX = s0) -> ca.SX:
                s = s0 + c * hs
                return rate(pv, throttle(s), x[1] + s * x[3])

            p_s, _ = rk4(g, p_s, hs)
            powers.append(p_s)
        power_at = {0.5: powers[m // 2 - 1], 1.0: powers[-1]}

        def f(c: float, z: ca.SX) -> ca.SX:
            if c > 0.0:  # the spool's own value at this stage
                z = ca.vertcat(z[:6], power_at[c], z[7:9])
            r = ra + c * (rb - ra)
            return ca.vertcat(dyn.f(z[:7], z[7:9], p), r)

        xn, _ = rk4(f, x, h)
        xn = ca.vertcat(xn[:6], power_at[1.0], xn[7:9])
        y = dyn.outputs(x[:7], x[7:9], p)
        sel = ca.vertcat(*(y[OUTPUT_NAMES.index(n)] for n in self.output_names))
        names_in = ["x", "ra", "rb", "h", "p"]
        step = self._make(
            "landing_rk4", [x, ra, rb, h, p], ca.cse([xn, sel]), names_in, ["x_next", "y"], opts
        )
        out = ca.Function("landing_out", [x, p], [ca.cse(sel)])
        return step, out

    def _population(self, n: int, N: int) -> tuple[ca.Function, ca.Function]:
        """The mapped flight of ``N`` flights of ``n`` steps and the mapped output at their
        ends, kept for the last :data:`MAPPED_KEPT` sizes: CasADi keeps a mapped
        function's work memory (about ``N n`` steps' values) as long as the function, and
        a GA's re-measurement asks for hundreds of sizes, which held gigabytes."""
        key = (n, N)

        def fly() -> ca.Function:
            run = self.step.mapaccum("fly", n, [0], [0])
            if N > 1:
                par = self.threads > 1
                run = run.map(N, "thread", self.threads) if par else run.map(N)
            return run

        return _kept(self._runs, key, fly), _kept(self._finals, N, lambda: self.out.map(N))

    def fly(
        self, x0: np.ndarray, ra: np.ndarray, rb: np.ndarray, h: np.ndarray, p: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Fly ``N`` flights on one grid in one call.

        Parameters
        ----------
        x0
            Augmented initial states, shape (N, 9).
        ra, rb
            Elevator (rad/s) and throttle (1/s) rates at the start and the end of every
            step, shape (N, n, 2).
        h
            The steps, s, shape (n,).
        p
            The dynamics' parameter vector ``[wind_scale, *wind_params]`` (n_p,).

        Returns
        -------
        states, outputs
            Shapes (N, n + 1, 9) and (N, n + 1, len(outputs)), at the grid times.
        """
        x0 = np.atleast_2d(np.asarray(x0, float))
        N = x0.shape[0]
        h = np.asarray(h, float).ravel()
        n = h.size
        ra, rb = np.asarray(ra, float), np.asarray(rb, float)
        if x0.shape[1] != 9 or ra.shape != (N, n, 2) or rb.shape != (N, n, 2):
            raise ValueError(
                f"x0 {x0.shape}, ra {ra.shape}, rb {rb.shape}: expected ({N}, 9), ({N}, {n}, 2)"
            )
        p = np.asarray(p, float).ravel()
        if p.size != self.dyn.n_p:
            raise ValueError(f"p has {p.size} entries, expected {self.dyn.n_p}")
        if N > MAX_FLIGHTS_PER_CALL:  # in chunks: bounded memory, the same flights
            parts = [
                self.fly(
                    x0[k : k + MAX_FLIGHTS_PER_CALL],
                    ra[k : k + MAX_FLIGHTS_PER_CALL],
                    rb[k : k + MAX_FLIGHTS_PER_CALL],
                    h,
                    p,
                )
                for k in range(0, N, MAX_FLIGHTS_PER_CALL)
            ]
            return (np.concatenate([a for a, _ in parts]), np.concatenate([b for _, b in parts]))
        run, final = self._population(n, N)

        def cols(r: np.ndarray) -> np.ndarray:
            return r.transpose(2, 0, 1).reshape(2, N * n)

        X, Y = run(x0.T, cols(ra), cols(rb), h[None, :], p)
        n_y = len(self.output_names)
        X = np.asarray(X).reshape(9, N, n).transpose(1, 2, 0)
        Y = np.asarray(Y).reshape(n_y, N, n).transpose(1, 2, 0)
        yf = np.asarray(final(X[:, -1, :].T, p)).reshape(n_y, N).T
        states = np.concatenate([x0[:, None, :], X], axis=1)
        return states, np.concatenate([Y, yf[:, None, :]], axis=1)
