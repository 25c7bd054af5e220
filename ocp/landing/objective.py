"""What a landing solve minimizes: one :class:`Objective` behind every way of choosing it.

The landing NLP minimizes ``w J / J_ref + (1 - w) a_max / acc_ref`` subject to
``a_max <= eps`` (:mod:`ocp.landing.problem`).  An :class:`Objective` is that pair, the
weight ``w`` of J in [0, 1] and the optional acceleration bound ``eps`` (m/s^2), built by
name rather than by a pair of numbers whose meaning depends on each other:

* :meth:`Objective.j_only` (``w = 1``, no bound), :meth:`Objective.acc_only` (``w = 0``),
  :meth:`Objective.weighted` (``0 <= w <= 1``), :meth:`Objective.bound` (J only within
  ``acc_max <= eps``);
* the public spellings map onto them: the scenario's ``[ocp] mode`` (with ``w``/``eps``,
  :meth:`Objective.from_mode`), the atlas's ``--objective J|acc_max|eps=VALUE``
  (:meth:`Objective.parse`) and the NSGA-II fifth design variable ``fifth = "w" | "eps"``
  (:meth:`Objective.from_fifth`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ocp.config import ConfigError

__all__ = ["EPS_OFF", "FIFTH_VARIABLES", "MODES", "Objective"]

EPS_OFF = 1e3  # m/s^2: an epsilon this large never binds (the NLP's "no bound")
#: The scenario's ``[ocp] mode`` values.
MODES = ("J", "acc", "weighted", "epsilon")
#: What the NSGA-II fifth design variable can be: the weight w or the bound eps.
FIFTH_VARIABLES = ("w", "eps")


@dataclass(frozen=True)
class Objective:
    """The objective of one landing solve.

    Attributes
    ----------
    w
        Weight of ``J / J_ref`` against ``acc_max / acc_ref``, in [0, 1] (1: J only,
        0: acc_max only).
    eps
        Bound on the acceleration magnitude, m/s^2 (``acc_max <= eps``); ``None``: no
        bound.  A bound of :data:`EPS_OFF` or more never binds and is stored as ``None``.
    """

    w: float = 1.0
    eps: float | None = None

    def __post_init__(self) -> None:
        w = float(self.w)
        if not 0.0 <= w <= 1.0:
            raise ValueError(f"weight w = {self.w!r} outside [0, 1]")
        object.__setattr__(self, "w", w)
        if self.eps is not None:
            eps = float(self.eps)
            if not eps > 0:
                raise ValueError(f"eps = {self.eps!r} m/s^2 must be positive")
            object.__setattr__(self, "eps", None if eps >= EPS_OFF else eps)

    # -- constructors ------------------------------------------------------------------
    @classmethod
    def j_only(cls) -> Objective:
        """Minimize J alone (``w = 1``, no acceleration bound)."""
        return cls(1.0, None)

    @classmethod
    def acc_only(cls) -> Objective:
        """Minimize acc_max alone (``w = 0``)."""
        return cls(0.0, None)

    @classmethod
    def weighted(cls, w: float) -> Objective:
        """Minimize ``w J / J_ref + (1 - w) acc_max / acc_ref``, ``w`` in [0, 1]."""
        return cls(float(w), None)

    @classmethod
    def bound(cls, eps: float) -> Objective:
        """Minimize J subject to ``acc_max <= eps`` (m/s^2, positive): the
        epsilon-constraint."""
        if eps is None:
            raise ValueError("eps = None m/s^2 must be positive")
        return cls(1.0, float(eps))

    # -- the public spellings ----------------------------------------------------------
    @classmethod
    def from_mode(cls, mode: str, w: float, eps: float) -> Objective:
        """The scenario's ``[ocp] mode`` (``"J"``, ``"acc"``, ``"weighted"`` with weight
        ``w``, ``"epsilon"`` with bound ``eps`` m/s^2)."""
        if mode == "J":
            return cls.j_only()
        if mode == "acc":
            return cls.acc_only()
        if mode == "weighted":
            return cls.weighted(w)
        if mode == "epsilon":
            return cls.bound(eps)
        raise ValueError(f"ocp.mode = {mode!r}: allowed {', '.join(MODES)}")

    @classmethod
    def parse(cls, text: str) -> Objective:
        """The atlas's ``--objective``: ``"J"``, ``"acc_max"`` or ``"eps=VALUE"`` (VALUE a
        positive bound in m/s^2); anything else is a one-line ``ConfigError``."""
        t = str(text).strip()
        if t == "J":
            return cls.j_only()
        if t == "acc_max":
            return cls.acc_only()
        name, eq, val = t.partition("=")
        if name.strip() == "eps" and eq:
            try:
                eps = float(val)
            except ValueError:
                eps = math.nan
            if math.isfinite(eps) and eps > 0.0:
                return cls.bound(eps)
            raise ConfigError(f"--objective {text!r}: eps must be a positive number of m/s^2")
        raise ConfigError(f"--objective {text!r}: allowed J, acc_max or eps=VALUE (m/s^2)")

    @classmethod
    def from_fifth(cls, fifth: str, value: float) -> Objective:
        """The NSGA-II fifth design variable ``value``: the weight w (``fifth = "w"``) or
        the acceleration bound eps in m/s^2 (``fifth = "eps"``)."""
        if fifth == "w":
            return cls.weighted(value)
        if fifth == "eps":
            return cls.bound(value)
        raise ValueError(f"fifth = {fifth!r} not allowed; allowed 'w', 'eps'")

    # -- properties --------------------------------------------------------------------
    @property
    def eps_value(self) -> float:
        """The bound as the NLP takes it, m/s^2 (:data:`EPS_OFF` for no bound)."""
        return EPS_OFF if self.eps is None else self.eps

    @property
    def bounds_acceleration(self) -> bool:
        """Whether the solve bounds the acceleration: a finite ``eps`` or a weight on
        acc_max (``w < 1``, whose epigraph ``a_max`` bounds it)."""
        return self.eps is not None or self.w < 1.0
