"""The NLP parameters of the landing problems by name: :class:`LandingParams` for the
landing OCP (:mod:`ocp.landing.problem`) and :class:`RobustParams` for the robust
multi-scenario plan (:mod:`ocp.guidance.robust_plan`).

Each problem's NLP takes its parameters as one flat vector ``p`` (changed between solves
without rebuilding); ``pack`` and ``unpack`` here are the only code that knows where each
parameter sits in it, and ``symbols`` names the entries of the symbolic ``p`` the NLP's
functions are built from.  Everything else reads and changes the parameters by name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Self

import casadi as ca
import numpy as np

from ocp.landing.objective import Objective
from ocp.model.dynamics import STATE_NAMES

__all__ = ["DESIGN_PARAMS", "LandingParams", "PARAM_NAMES", "ROBUST_PARAM_NAMES", "RobustParams"]


PARAM_NAMES = (
    *(f"{n}0" for n in STATE_NAMES),
    "delta_e0",
    "throttle0",
    "wind_scale",
    "w",
    "eps",
    "a0",
    "J_ref",
    "acc_ref",
    "design_alpha0",
    "design_mach0",
    "design_theta0",
    "design_delta_e0",
    "acc_scale",
    "entry_gamma",
)
DESIGN_PARAMS = ("design_alpha0", "design_mach0", "design_theta0", "design_delta_e0")
_ENTRY_STATE = PARAM_NAMES[: len(STATE_NAMES)]  # x0, h0, vx0, vh0, theta0, q0, power0
_SLOT = {n: i for i, n in enumerate(PARAM_NAMES)}


@dataclass(frozen=True)
class LandingParams:
    """The NLP parameters of one landing solve, by name (SI units, radians).

    The NLP takes them as one vector ``p`` (:data:`PARAM_NAMES`, then the wind
    parameters); :meth:`pack` and :meth:`unpack` are the only places that know its
    layout (:mod:`ocp.landing.problem` says what each parameter does in the NLP).

    Attributes
    ----------
    x0
        Initial flight state ``(x m, h m, vx m/s, vh m/s, theta rad, q rad/s, power -)``
        ("paper" entry); the entry point and the guess ("trimmed").
    delta_e0, throttle0
        Initial elevator (rad) and throttle (-) ("paper"); J's elevator reference and the
        guess ("trimmed").
    wind_scale
        Wind multiplier (0 = still air).
    objective
        Weight ``w`` of J against acc_max and the bound ``eps`` (m/s^2).
    a0
        Reference path angle of J, rad (descending positive).
    J_ref, acc_ref
        Normalizations of J (-) and acc_max (m/s^2) in the weighted objective.
    design
        ``(alpha0 rad, mach0 -, theta0 rad, delta_e0 rad)``; with ``free_design`` the
        initial guess of the design variables.
    acc_scale
        Back-off of the acceleration bounds, in (0, 1] (1 = none).
    entry_gamma
        Air-relative path angle of a trimmed entry, rad (negative descends).
    wind
        Values of the dynamics' ``wind_params`` (e.g. ``KW`` m/s, ``X1`` m, ``XL`` m).
    """

    x0: tuple[float, float, float, float, float, float, float]
    delta_e0: float
    throttle0: float
    wind_scale: float
    objective: Objective
    a0: float
    J_ref: float
    acc_ref: float
    design: tuple[float, float, float, float]
    acc_scale: float = 1.0
    entry_gamma: float = 0.0
    wind: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        x0 = tuple(float(v) for v in np.asarray(self.x0, dtype=float).ravel())
        if len(x0) != len(STATE_NAMES):
            raise ValueError(f"x0 has {len(x0)} entries, expected {len(STATE_NAMES)}")
        design = tuple(float(v) for v in np.asarray(self.design, dtype=float).ravel())
        if len(design) != len(DESIGN_PARAMS):
            raise ValueError(f"design has {len(design)} entries, expected {len(DESIGN_PARAMS)}")
        if not 0.0 < self.acc_scale <= 1.0:
            raise ValueError(f"acc_scale = {self.acc_scale!r} outside (0, 1]")
        object.__setattr__(self, "x0", x0)
        object.__setattr__(self, "design", design)
        object.__setattr__(self, "wind", {k: float(v) for k, v in self.wind.items()})
        for name in ("delta_e0", "throttle0", "wind_scale", "a0", "J_ref", "acc_ref"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "acc_scale", float(self.acc_scale))
        object.__setattr__(self, "entry_gamma", float(self.entry_gamma))

    def pack(self, wind_params: tuple[str, ...] = ()) -> np.ndarray:
        """The NLP's parameter vector: :data:`PARAM_NAMES`, then the values of
        ``wind_params`` (the dynamics' wind parameters, in their order)."""
        if set(self.wind) != set(wind_params):
            raise ValueError(
                f"wind values {sorted(self.wind)} do not match the wind parameters {wind_params}"
            )
        named = {
            **dict(zip(_ENTRY_STATE, self.x0, strict=True)),
            "delta_e0": self.delta_e0,
            "throttle0": self.throttle0,
            "wind_scale": self.wind_scale,
            "w": self.objective.w,
            "eps": self.objective.eps_value,
            "a0": self.a0,
            "J_ref": self.J_ref,
            "acc_ref": self.acc_ref,
            **dict(zip(DESIGN_PARAMS, self.design, strict=True)),
            "acc_scale": self.acc_scale,
            "entry_gamma": self.entry_gamma,
        }
        return np.array([named[n] for n in PARAM_NAMES] + [self.wind[k] for k in wind_params])

    @classmethod
    def unpack(cls, params: np.ndarray, wind_params: tuple[str, ...] = ()) -> Self:
        """The parameters in the NLP's vector ``params`` (:meth:`pack`'s layout)."""
        p = np.asarray(params, dtype=float).ravel()
        n = len(PARAM_NAMES)
        if p.size != n + len(wind_params):
            raise ValueError(f"params has {p.size} entries, expected {n + len(wind_params)}")
        return cls(
            x0=tuple(p[_SLOT[k]] for k in _ENTRY_STATE),  # type: ignore[arg-type]
            delta_e0=p[_SLOT["delta_e0"]],
            throttle0=p[_SLOT["throttle0"]],
            wind_scale=p[_SLOT["wind_scale"]],
            objective=Objective(p[_SLOT["w"]], p[_SLOT["eps"]]),
            a0=p[_SLOT["a0"]],
            J_ref=p[_SLOT["J_ref"]],
            acc_ref=p[_SLOT["acc_ref"]],
            design=tuple(p[_SLOT[k]] for k in DESIGN_PARAMS),  # type: ignore[arg-type]
            acc_scale=p[_SLOT["acc_scale"]],
            entry_gamma=p[_SLOT["entry_gamma"]],
            wind={k: p[n + i] for i, k in enumerate(wind_params)},
        )

    @staticmethod
    def symbols(p: ca.SX, wind_params: tuple[str, ...] = ()) -> dict[str, ca.SX]:
        """The entries of a symbolic parameter vector ``p`` by name (:data:`PARAM_NAMES`,
        then ``wind_params``), for building the NLP's functions."""
        return {n: p[i] for i, n in enumerate(PARAM_NAMES + tuple(wind_params))}

    @staticmethod
    def replace_symbol(p: ca.SX, name: str, value: ca.SX, wind_params: tuple[str, ...]) -> ca.SX:
        """``p`` with the entry ``name`` (a wind parameter or one of :data:`PARAM_NAMES`)
        replaced by the expression ``value``: a parameter turned into a decision
        variable (:mod:`ocp.landing.boundary`)."""
        i = (PARAM_NAMES + tuple(wind_params)).index(name)
        return ca.vertcat(p[:i], value, p[i + 1 :])


#: NLP parameters of the robust plan: the common start (7 states, elevator rad, throttle),
#: the weight of J, the reference angle a0 (rad, descending positive), J_ref, acc_ref.
ROBUST_PARAM_NAMES = (
    *(f"{n}0" for n in STATE_NAMES),
    "delta_e0",
    "throttle0",
    "w",
    "a0",
    "J_ref",
    "acc_ref",
)


@dataclass(frozen=True)
class RobustParams:
    """The NLP parameters of the robust plan, by name (the landing OCP's names,
    :class:`ocp.landing.problem.LandingParams`); :meth:`pack` and :meth:`unpack` are the
    only places that know the vector's layout (:data:`ROBUST_PARAM_NAMES`).

    Attributes
    ----------
    x0
        The common start ``(x m, h m, vx m/s, vh m/s, theta rad, q rad/s, power -)``.
    delta_e0, throttle0
        The start's elevator (rad; J's elevator reference) and throttle (-).
    w
        Weight of J against acc_max, in [0, 1].
    a0
        Reference path angle of J, rad (descending positive).
    J_ref, acc_ref
        Normalizations of J (-) and acc_max (m/s^2).
    """

    x0: tuple[float, float, float, float, float, float, float]
    delta_e0: float
    throttle0: float
    w: float
    a0: float
    J_ref: float
    acc_ref: float

    def __post_init__(self) -> None:
        x0 = tuple(float(v) for v in np.asarray(self.x0, dtype=float).ravel())
        if len(x0) != len(STATE_NAMES):
            raise ValueError(f"x0 has {len(x0)} entries, expected {len(STATE_NAMES)}")
        if not 0.0 <= self.w <= 1.0:
            raise ValueError(f"weight w = {self.w!r} outside [0, 1]")
        object.__setattr__(self, "x0", x0)
        for name in ("delta_e0", "throttle0", "w", "a0", "J_ref", "acc_ref"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def start(self) -> np.ndarray:
        """``[7 states, delta_e, throttle]`` (9,)."""
        return np.array([*self.x0, self.delta_e0, self.throttle0])

    def pack(self) -> np.ndarray:
        """The NLP's parameter vector (:data:`ROBUST_PARAM_NAMES`)."""
        named = {**dict(zip(_ENTRY_STATE, self.x0, strict=True)), **self._scalars()}
        return np.array([named[n] for n in ROBUST_PARAM_NAMES])

    def _scalars(self) -> dict[str, float]:
        return {n: getattr(self, n) for n in ROBUST_PARAM_NAMES if n not in _ENTRY_STATE}

    @classmethod
    def unpack(cls, params: np.ndarray) -> Self:
        """The parameters in the NLP's vector ``params``."""
        p = np.asarray(params, dtype=float).ravel()
        if p.size != len(ROBUST_PARAM_NAMES):
            raise ValueError(f"params has {p.size} entries, expected {len(ROBUST_PARAM_NAMES)}")
        named = dict(zip(ROBUST_PARAM_NAMES, p, strict=True))
        x0 = tuple(named.pop(n) for n in _ENTRY_STATE)
        return cls(x0=x0, **named)  # type: ignore[arg-type]

    @staticmethod
    def symbols(p: ca.SX) -> dict[str, ca.SX]:
        """The entries of a symbolic parameter vector ``p`` by name."""
        return {n: p[i] for i, n in enumerate(ROBUST_PARAM_NAMES)}
