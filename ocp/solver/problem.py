"""A generic optimal control problem, independent of any discretization.

The problem holds physics, bounds and objective; a transcription (``ocp.solver.collocation``)
holds the discretization; :class:`ocp.solver.nlp.CollocationNLP` combines them into one NLP that
is built once and re-solved with new parameter values.

All callables are ``casadi.Function`` objects with these signatures (column vectors)::

    dynamics(x[n_x], u[n_u], p[n_p])                 -> xdot[n_x]
    path(x, u, v[n_v], p)                             -> c[n_c]      c_lb <= c <= c_ub
    lagrange(x, u, v, p)                              -> L           (running cost)
    mayer(x0, xf, v, p)                               -> phi         (end-point cost)
    boundary(x0, xf, u0, uf, v, p)                    -> b[n_b]      b_lb <= b <= b_ub
    interior(x_k, v, p)                               -> c[n_i]      c_lb <= c <= c_ub
                                     at the node k nearest interior_fraction * tf

``v`` are static decision variables (epigraph variables, a free final time, ...);
``p`` are parameters, fixed during a solve and changed between solves without rebuilding.
The final time is either a number or the name of a static variable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

__all__ = ["OptimalControlProblem", "Bounds"]


@dataclass(frozen=True)
class Bounds:
    """Lower and upper bounds of a vector (``-inf``/``inf`` for none)."""

    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def of(cls, lower, upper, n: int, what: str) -> Bounds:
        """Validated bounds of length ``n``; scalars broadcast."""
        lo = np.broadcast_to(np.asarray(lower, dtype=float), (n,)).copy()
        hi = np.broadcast_to(np.asarray(upper, dtype=float), (n,)).copy()
        bad = np.nonzero(lo > hi)[0]
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"{what}[{i}]: lower bound {lo[i]} above upper bound {hi[i]}")
        return cls(lo, hi)


def _names(names, n: int, prefix: str) -> tuple[str, ...]:
    if names is None:
        return tuple(f"{prefix}{i}" for i in range(n))
    names = tuple(names)
    if len(names) != n:
        raise ValueError(f"{prefix} names: {len(names)} given, expected {n}")
    return names


@dataclass(frozen=True)
class OptimalControlProblem:
    """A continuous-time optimal control problem on ``[0, tf]``.

    Parameters
    ----------
    dynamics
        ``f(x, u, p) -> xdot``.
    x_bounds, u_bounds, v_bounds
        Bounds of states, controls and static variables.
    x_scale, u_scale, v_scale
        Nominal magnitudes: the NLP works with ``value / scale``, and defects are divided
        by the state scale.  Positive.
    tf
        Final time, s (a number), or the name of the static variable that is ``tf``.
    path, path_bounds
        Path constraints, enforced at every constraint point of the transcription.
    lagrange, mayer
        Running and end-point costs (either may be ``None``).
    boundary, boundary_bounds
        End-point constraints.
    interior, interior_bounds, interior_fraction
        Interior-point constraints on the state of one mesh node: the node nearest
        ``interior_fraction * tf`` (a gate the trajectory passes, e.g. the end of an entry
        segment).
    objective_scale
        The objective is divided by this before IPOPT sees it.
    state_names, control_names, static_names, param_names, path_names, boundary_names,
    interior_names
        Names used in results and in constraint-violation reports.
    """

    dynamics: ca.Function
    x_bounds: Bounds
    u_bounds: Bounds
    x_scale: np.ndarray
    u_scale: np.ndarray
    tf: float | str
    v_bounds: Bounds | None = None
    v_scale: np.ndarray | None = None
    path: ca.Function | None = None
    path_bounds: Bounds | None = None
    lagrange: ca.Function | None = None
    mayer: ca.Function | None = None
    boundary: ca.Function | None = None
    boundary_bounds: Bounds | None = None
    interior: ca.Function | None = None
    interior_bounds: Bounds | None = None
    interior_fraction: float = 0.0
    objective_scale: float = 1.0
    state_names: tuple[str, ...] | None = None
    control_names: tuple[str, ...] | None = None
    static_names: tuple[str, ...] | None = None
    param_names: tuple[str, ...] | None = None
    path_names: tuple[str, ...] | None = None
    boundary_names: tuple[str, ...] | None = None
    interior_names: tuple[str, ...] | None = None
    n_x: int = field(init=False)
    n_u: int = field(init=False)
    n_p: int = field(init=False)
    n_v: int = field(init=False)

    def __post_init__(self) -> None:
        f = self.dynamics
        if f.n_in() != 3 or f.n_out() != 1:
            raise ValueError("dynamics must be a casadi.Function f(x, u, p) -> xdot")
        n_x, n_u, n_p = (f.size1_in(i) for i in range(3))
        if f.size1_out(0) != n_x:
            raise ValueError(f"dynamics returns {f.size1_out(0)} values for {n_x} states")
        object.__setattr__(self, "n_x", n_x)
        object.__setattr__(self, "n_u", n_u)
        object.__setattr__(self, "n_p", n_p)
        n_v = 0 if self.v_bounds is None else self.v_bounds.lower.size
        object.__setattr__(self, "n_v", n_v)
        for what, b, n in (("x_bounds", self.x_bounds, n_x), ("u_bounds", self.u_bounds, n_u)):
            if b.lower.size != n:
                raise ValueError(f"{what}: {b.lower.size} entries, expected {n}")
        for what, s, n in (("x_scale", self.x_scale, n_x), ("u_scale", self.u_scale, n_u)):
            s = np.asarray(s, dtype=float)
            if s.shape != (n,) or np.any(s <= 0):
                raise ValueError(f"{what}: need {n} positive numbers, got {s}")
        if n_v:
            vs = np.ones(n_v) if self.v_scale is None else np.asarray(self.v_scale, dtype=float)
            if vs.shape != (n_v,) or np.any(vs <= 0):
                raise ValueError(f"v_scale: need {n_v} positive numbers")
            object.__setattr__(self, "v_scale", vs)
        else:
            object.__setattr__(self, "v_scale", np.ones(0))
        object.__setattr__(self, "state_names", _names(self.state_names, n_x, "x"))
        object.__setattr__(self, "control_names", _names(self.control_names, n_u, "u"))
        object.__setattr__(self, "static_names", _names(self.static_names, n_v, "v"))
        object.__setattr__(self, "param_names", _names(self.param_names, n_p, "p"))
        if isinstance(self.tf, str):
            if self.tf not in self.static_names:
                raise ValueError(f"tf = {self.tf!r} is not a static variable name")
        elif not float(self.tf) > 0:
            raise ValueError(f"tf = {self.tf!r} must be positive")
        if self.path is not None:
            n_c = self.path.size1_out(0)
            if self.path_bounds is None or self.path_bounds.lower.size != n_c:
                raise ValueError(f"path_bounds must have {n_c} entries")
            object.__setattr__(self, "path_names", _names(self.path_names, n_c, "path"))
        if self.boundary is not None:
            n_b = self.boundary.size1_out(0)
            if self.boundary_bounds is None or self.boundary_bounds.lower.size != n_b:
                raise ValueError(f"boundary_bounds must have {n_b} entries")
            object.__setattr__(self, "boundary_names", _names(self.boundary_names, n_b, "boundary"))
        if self.interior is not None:
            n_i = self.interior.size1_out(0)
            if self.interior_bounds is None or self.interior_bounds.lower.size != n_i:
                raise ValueError(f"interior_bounds must have {n_i} entries")
            if not 0.0 <= float(self.interior_fraction) <= 1.0:
                raise ValueError(f"interior_fraction = {self.interior_fraction!r} outside [0, 1]")
            object.__setattr__(self, "interior_names", _names(self.interior_names, n_i, "interior"))

    @property
    def free_final_time(self) -> bool:
        """True when ``tf`` is a static decision variable."""
        return isinstance(self.tf, str)
