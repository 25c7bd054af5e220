"""Elevator and throttle histories from a few knots: the control encoding of the GA with
the OCP's freedom (``ga-control``).

``K`` knots per control at times ``t_k = k T / K`` (``k = 1..K``, snapped to the
simulation grid), with the entry controls at ``t_0 = 0``; between knots the command is
linear.  The actuator follows it at no more than the OCP's rate limits (the elevator's
rad/s, the throttle's 1/s) and within the OCP's ranges (the aircraft's limits intersected
with the aerodynamic database's box): a knot the rate limit cannot reach in time is reached
later, as a rate-limited actuator would, so every decoded history is flyable and no rate
or range constraint is left to the optimizer.

Encodings of the ``2 K`` variables (each in a fixed normalized box, so the optimizer's
bounds do not depend on the aircraft):

* ``"values"``: ``z in [0, 1]`` is the knot's position in the control's range;
* ``"increments"``: ``z in [-1, 1]`` is the change from the previous knot as a fraction of
  the largest change the rate limit allows between the two knots (clipped to the range).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["KnotControls", "ENCODINGS"]

ENCODINGS = ("values", "increments")


@dataclass(frozen=True)
class KnotControls:
    """Decode ``2 K`` knot variables into control histories on a time grid.

    Attributes
    ----------
    n_knots
        Knots per control ``K`` (>= 1).
    encoding
        ``"values"`` or ``"increments"`` (module docstring).
    delta_e_range
        Elevator range, rad.
    throttle_range
        Throttle command range, -.
    delta_e_rate_max
        Elevator rate limit, rad/s.
    throttle_rate_max
        Throttle rate limit, 1/s.
    """

    n_knots: int
    encoding: Literal["values", "increments"]
    delta_e_range: tuple[float, float]
    throttle_range: tuple[float, float]
    delta_e_rate_max: float
    throttle_rate_max: float

    def __post_init__(self) -> None:
        if self.n_knots < 1:
            raise ValueError(f"n_knots = {self.n_knots!r} must be at least 1")
        if self.encoding not in ENCODINGS:
            raise ValueError(
                f"encoding {self.encoding!r} not allowed; allowed {', '.join(ENCODINGS)}"
            )
        for name, (lo, hi) in (("delta_e", self.delta_e_range), ("throttle", self.throttle_range)):
            if not lo < hi:
                raise ValueError(f"{name} range {(lo, hi)!r}: need lo < hi")

    @property
    def n_vars(self) -> int:
        """Number of encoded variables (elevator knots, then throttle knots)."""
        return 2 * self.n_knots

    @property
    def lower(self) -> np.ndarray:
        return np.full(self.n_vars, 0.0 if self.encoding == "values" else -1.0)

    @property
    def upper(self) -> np.ndarray:
        return np.ones(self.n_vars)

    def names(self) -> tuple[str, ...]:
        """Variable names: ``de_k1..de_kK``, ``thr_k1..thr_kK``."""
        k = range(1, self.n_knots + 1)
        return (*(f"de_k{i}" for i in k), *(f"thr_k{i}" for i in k))

    def knot_indices(self, t: np.ndarray) -> np.ndarray:
        """Grid indices of the knots ``0, t_1, ..., t_K`` on the grid ``t`` (strictly
        increasing; needs at least ``K`` steps)."""
        n = t.size - 1
        if n < self.n_knots:
            raise ValueError(f"{n} simulation steps cannot hold {self.n_knots} knots")
        idx = np.round(np.linspace(0.0, n, self.n_knots + 1)).astype(int)
        return idx

    def histories(self, z: np.ndarray, u0: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Flown elevator (rad) and throttle (-) at the grid times, shape (N, n + 1, 2).

        Parameters
        ----------
        z
            Encoded variables, shape (N, 2 K), inside :attr:`lower`/:attr:`upper`.
        u0
            Controls at ``t = 0`` (the entry), shape (N, 2).
        t
            The simulation grid, s, shape (n + 1,), equally spaced.
        """
        z = np.atleast_2d(np.asarray(z, dtype=float))
        u0 = np.atleast_2d(np.asarray(u0, dtype=float))
        N, K = z.shape[0], self.n_knots
        if z.shape[1] != self.n_vars:
            raise ValueError(f"z has {z.shape[1]} columns, expected {self.n_vars}")
        idx = self.knot_indices(t)
        dt = float(t[1] - t[0])
        ranges = (self.delta_e_range, self.throttle_range)
        rate_max = (self.delta_e_rate_max, self.throttle_rate_max)
        out = np.empty((N, t.size, 2))
        for c in range(2):
            lo, hi = ranges[c]
            zc = np.clip(z[:, c * K : (c + 1) * K], self.lower[0], 1.0)
            targets = np.empty((N, K))
            prev = np.clip(u0[:, c], lo, hi)
            for k in range(K):
                if self.encoding == "values":
                    targets[:, k] = lo + zc[:, k] * (hi - lo)
                else:
                    span = min(rate_max[c] * (t[idx[k + 1]] - t[idx[k]]), hi - lo)
                    targets[:, k] = np.clip(prev + zc[:, k] * span, lo, hi)
                    prev = targets[:, k]
            # The command: linear between the knots; the actuator: rate limited.
            tk = t[idx]
            cmd = np.empty((N, t.size))
            for i in range(N):
                cmd[i] = np.interp(t, tk, np.concatenate([[u0[i, c]], targets[i]]))
            flown = np.empty_like(cmd)
            flown[:, 0] = np.clip(u0[:, c], lo, hi)
            step = rate_max[c] * dt
            for j in range(1, t.size):
                flown[:, j] = flown[:, j - 1] + np.clip(cmd[:, j] - flown[:, j - 1], -step, step)
            out[:, :, c] = np.clip(flown, lo, hi)
        return out
