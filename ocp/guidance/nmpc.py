"""NMPC guidance: a receding-horizon landing OCP re-solved from the measured state.

At every sample (``sample_s``, 0.1 s) the controller solves, from the state JSBSim
measures and the controls it applied last, an OCP over ``horizon_s`` (20 s) of the
project's 3-DoF model (the controller's own aerodynamics, e.g. the Kriging database:
the mismatch with JSBSim's 6-DoF 737 is part of the test), in the wind it *estimates*
(:class:`~ocp.guidance.estimator.WindEstimator`; no knowledge of the microburst's
position, size or strength).  The estimate enters as NLP parameters of a
:class:`ControllerWind`: held (``wind_mode = "hold"``) or extrapolated linearly along
track from its rate (``"extrapolate"``: ``dW/dx = (dW/dt) / vx``, saturating softly
after ``reach``).  Cost (per second, scaled)::

    ((h - h_cmd(x)) / 1 m)^2 + 0.5 ((vh - vh_path) / 1 m/s)^2 + ((V - V_cmd) / 2 m/s)^2
      + w_e (rate_delta_e / 0.05 rad/s)^2 + 0.1 (rate_throttle / 0.5 1/s)^2
      + 1e3 (softplus_0.01(alpha - (alpha_stall - margin)) / 0.01 rad)^2
      + 1e3 (softplus_1(V_ref - 5 kt - V) / 1 m/s)^2

``h_cmd`` is the glide path (a smooth maximum of width 1 m with ``path_floor_m`` = 0:
with the classic laws' 15 m floor the 20 s preview flared before the threshold and
crossed it high in still air). ``V_cmd = V_ref + max(-Wx0, 0)``: the approach
speed plus the estimated headwind, the energy reserve the ground-speed law keeps (Zhao
and Bryson; ``ground_speed_reference``: with ``V_cmd = V_ref`` the controller bled the
headwind's airspeed and stalled in the tailwind of the 1.5x default microburst), never
below V_ref in a tailwind (``tailwind_speed_margin_mps`` = 0: a 5 kt allowance put most
unstabilized Monte Carlo arrivals just under the stabilized window's V_ref - 5 kt).
The headwind additive is not capped by default: airline practice caps it (about 15 kt),
but a 10 kt cap (``headwind_speed_cap_mps``) stalled the controller in the 1.5x default
microburst, with Hermite-Simpson and trapezoidal collocation alike. Alpha near stall
is penalized (:func:`stall_penalty`; a hard bound would make the NLP infeasible from a
measured state already beyond it) from ``alpha_stall - margin``: the *plant's* stall
angle (the flown JSBSim aircraft's CLmax angle, :func:`plant_stall_alpha_rad`, 13.2 deg
for the 737) less ``stall_margin_rad``, not the controller model's approach limit; the
penalty's wall makes the optimizer give up height before the margin to stall.  Airspeed
below ``V_ref - speed_floor_mps`` (5 kt, the lower edge of the stabilized approach's
speed window) is penalized as the stall is (:func:`speed_floor_penalty`): the energy
reserve against the shear that the held-wind prediction cannot see.  In the core of a
severe burst the prediction holds the downdraft for the whole horizon; without the floor
the controller pitched up steeply to hold the glide path, bled its airspeed, and stalled
in the tailwind that followed while its predicted alpha stayed near the penalty's onset
(the model's alpha, from the filtered wind estimate, lagged the vane's in the decaying
downdraft): the tailwind takes airspeed directly, and the alpha penalty sees it only
once it has.  A heavier stall penalty or a wider margin did not change that.  With the
floor the controller still pitches up in the core (the floor holds the *predicted*
airspeed; the unseen tailwind takes more), but it stops pulling as the airspeed falls
through the floor, lowers the nose earlier, and alpha peaks just past the stall for
less than a second: the flight survives, marginally (``speed_floor_mps``).  The
predicted height and sink rate are not bounded below (``descent_bounds`` False): with
the measured-start envelope's h >= -50 m and vh >= -60 m/s a downdraft held over the
horizon makes the NLP infeasible, and in that burst sample after sample hit the
iteration cap with its start constraint violated and kept a stale plan.  A prediction
below the ground only costs.  The
airspeed in [30, 150] m/s, the elevator and throttle within their ranges and rate
limits.  The controller's engine model spools with a switch widened to its 1 s mesh
(:func:`controller_aircraft`, ``spool_width`` 0.1): with the plant's 0.02 switch the
spool is a 0.03-0.1 s lag that the trapezoidal defects cannot follow, and under
turbulence and noisy air data every throttle movement left IPOPT at the iteration cap
with violated power defects (many samples kept the previous plan).  Solved
by IPOPT (trapezoidal collocation,
``intervals`` = 20 of 1 s, at most ``max_iter`` = 25 iterations: Hermite-Simpson on the
same mesh evaluates the model at twice the points and took about twice the time per
solve; on 10 intervals of 2 s it was as fast but hit the iteration cap often in the 1.5x
microburst and stalled; a capped result with constraint violation below 1e-2 counts as a
plan), warm-started (primal and dual) from the latest iterate, converged or not
(warm-starting from the last converged solution, made from an older measured state, let
the solver spiral into repeated failures); the plan's elevator and throttle go to JSBSim
until the next sample. A solve that fails leaves the previous plan in force (counted in
``fallbacks``). The real-time budget is the iteration cap, which keeps flights
reproducible; solves over ``budget_ms`` of wall time are counted (``late``), and
``benchmarks/bench_nmpc.py`` measures the times.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Self

import casadi as ca
import numpy as np

from ocp.config import UNIT_TO_SI
from ocp.guidance.estimator import ESTIMATOR_MODES, WindEstimator
from ocp.guidance.flight import ApproachStart, Flight, sensed_replay
from ocp.guidance.laws import ApproachReference
from ocp.guidance.nmpc_model import (
    ControllerWind,
    controller_aircraft,
    plant_stall_alpha_rad,
    softplus,
    speed_floor_penalty,
    stall_penalty,
)
from ocp.guidance.sensing import SensorDraw
from ocp.model.aircraft import Aircraft
from ocp.model.dynamics import STATE_NAMES, LongitudinalDynamics
from ocp.model.landing_model import (
    AUG_STATE_NAMES,
    MEASURED_START,
    MEASURED_START_FREE_DESCENT,
    N_AUG,
    N_FLIGHT,
    RATE_NAMES,
    augmented_rhs,
    landing_envelope,
    path_values,
)
from ocp.solver.collocation import HermiteSimpson, Trapezoidal
from ocp.solver.nlp import CollocationNLP, Guess, NLPResult
from ocp.solver.options import SolverOptions
from ocp.solver.problem import Bounds, OptimalControlProblem
from ocp.validate.replay import Measurement

__all__ = [
    "ControllerWind",
    "NMPC",
    "NMPCLaw",
    "NMPCParams",
    "NMPCSettings",
    "NMPC_SOLVERS",
    "RTI_QP_SOLVERS",
    "controller_aircraft",
    "fly_nmpc",
    "plant_stall_alpha_rad",
    "speed_floor_penalty",
    "stall_penalty",
]

#: Metres per second per knot.
KT = UNIT_TO_SI["kt"][1]
#: A capped (not converged) solve counts as a plan below this constraint violation.
USABLE_VIOLATION = 1e-2
#: How each sample's NLP is solved (``NMPCSettings.solver``).
NMPC_SOLVERS = ("ipopt", "rti")
#: The QP solvers of the real-time iteration: OSQP (ADMM, on the NLP as transcribed) and
#: HPIPM (a Riccati-based interior point, on the stage layout of the same NLP).
RTI_QP_SOLVERS = ("osqp", "hpipm")
#: The controller wind's parameters, in the order of the NLP parameter vector.
WIND_PARAMS = ("Wx0", "Wh0", "dWx_dx", "dWh_dx", "x_ref")
#: Names of the NLP parameters (the landing OCP's names for the start, then the wind's).
NMPC_PARAM_NAMES = (*(f"{n}0" for n in STATE_NAMES), "delta_e0", "throttle0", *WIND_PARAMS)
#: Collocation of the NMPC's horizon (``NMPCSettings.transcription``).
NMPC_TRANSCRIPTIONS = {"trapezoidal": Trapezoidal, "hermite-simpson": HermiteSimpson}


@dataclass(frozen=True)
class NMPCParams:
    """The NLP parameters of one NMPC sample, by name (the landing OCP's names for the
    start, :class:`ocp.landing.problem.LandingParams`); :meth:`pack` and :meth:`unpack`
    are the only places that know the vector's layout (:data:`NMPC_PARAM_NAMES`).

    Attributes
    ----------
    x0
        The measured state ``(x m, h m, vx m/s, vh m/s, theta rad, q rad/s, power -)``.
    delta_e0, throttle0
        The controls applied last: elevator (rad) and throttle (-).
    Wx0, Wh0, dWx_dx, dWh_dx, x_ref
        The controller's wind (:class:`ControllerWind`): the estimate (m/s) at ``x_ref``
        (m) and its along-track gradients (1/s).
    """

    x0: tuple[float, float, float, float, float, float, float]
    delta_e0: float
    throttle0: float
    Wx0: float = 0.0
    Wh0: float = 0.0
    dWx_dx: float = 0.0
    dWh_dx: float = 0.0
    x_ref: float = 0.0

    def __post_init__(self) -> None:
        x0 = tuple(float(v) for v in np.asarray(self.x0, dtype=float).ravel())
        if len(x0) != len(STATE_NAMES):
            raise ValueError(f"x0 has {len(x0)} entries, expected {len(STATE_NAMES)}")
        object.__setattr__(self, "x0", x0)
        for name in ("delta_e0", "throttle0", *WIND_PARAMS):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def start(self) -> np.ndarray:
        """The augmented initial state ``[7 states, delta_e, throttle]`` (9,)."""
        return np.array([*self.x0, self.delta_e0, self.throttle0])

    def pack(self) -> np.ndarray:
        """The NLP's parameter vector (:data:`NMPC_PARAM_NAMES`)."""
        return np.array([*self.start, *(getattr(self, n) for n in WIND_PARAMS)])

    @classmethod
    def unpack(cls, params: np.ndarray) -> Self:
        """The parameters in the NLP's vector ``params``."""
        p = np.asarray(params, dtype=float).ravel()
        if p.size != len(NMPC_PARAM_NAMES):
            raise ValueError(f"params has {p.size} entries, expected {len(NMPC_PARAM_NAMES)}")
        named = dict(zip(NMPC_PARAM_NAMES, p, strict=True))
        x0 = tuple(named[f"{n}0"] for n in STATE_NAMES)
        rest = ("delta_e0", "throttle0", *WIND_PARAMS)
        return cls(x0=x0, **{n: named[n] for n in rest})  # type: ignore[arg-type]

    @staticmethod
    def symbols(p: ca.SX) -> dict[str, ca.SX]:
        """The entries of a symbolic parameter vector ``p`` by name."""
        return {n: p[i] for i, n in enumerate(NMPC_PARAM_NAMES)}


@dataclass(frozen=True)
class NMPCSettings:
    """Settings of the NMPC controller (see the module docstring).

    Attributes
    ----------
    horizon_s, intervals, transcription
        Prediction horizon (s), its collocation intervals, and the collocation
        (``"trapezoidal"`` or ``"hermite-simpson"``, NMPC_TRANSCRIPTIONS).
    sample_s
        Re-solve period, s.
    wind_mode
        ``"hold"`` or ``"extrapolate"`` (ESTIMATOR_MODES).
    budget_ms
        Wall-time budget of a solve: slower solves are counted (``late``), not dropped,
        so that a flight does not depend on the machine's load.
    max_iter
        IPOPT iterations per solve: the deterministic budget; a solve that does not
        converge within it (and is not nearly feasible) keeps the previous plan.
    jit
        Compile the per-point model (as the landing OCP does).
    solver
        ``"ipopt"``: a full solve per sample, capped at ``max_iter`` IPOPT iterations;
        ``"rti"``: a real-time iteration, one SQP step (CasADi ``sqpmethod``, QP by
        ``rti_qp``) per sample from the latest iterate (the first sample is solved by
        IPOPT from the trim).
    rti_qp
        The real-time iteration's QP solver (:data:`RTI_QP_SOLVERS`): ``"osqp"`` or
        ``"hpipm"`` (structure-exploiting, on the stage layout of the NLP).
    ground_speed_reference
        Airspeed reference ``V_ref - Wx0`` (the approach speed plus the estimated
        headwind, as the ground-speed law holds), never below ``V_ref -
        tailwind_speed_margin_mps`` (0) and, with a cap, never above ``V_ref +
        headwind_speed_cap_mps`` (``None``: no cap); ``False``: ``V_ref``.
    height_scale_m
        Height error that costs as much as 2 m/s of airspeed error, m.  J of the JSBSim
        flight is mostly the squared distance to the glide path, so the controller must
        hold the path tightly: on Monte Carlo draws and the 1.5x default microburst a
        smaller scale gave a smaller J, in smooth air and under real sensing (there with
        a lighter ``elevator_rate_weight``).  The cost of a large
        height error grows without bound, so in a severe downdraft the speed floor
        (``speed_floor_mps``), not the tracking weights, keeps the energy.
    path_floor_m
        The commanded height follows the glide path down to this height, m (a smooth
        maximum of width 1 m).  At 15 m (the classic laws' floor) the 20 s preview made
        the controller flare before the threshold and cross it high in still air.
    elevator_rate_weight
        Weight of the elevator rate's cost ``(rate_delta_e / 0.05 rad/s)^2``, per second.
        At 10 (the smooth-air setting) the controller let turbulence push it further off
        the glide path than the ground-speed law; at 1 it moves the elevator as much as
        that law does and holds the path about as well.
    spool_width
        Width of the controller model's engine spool switch (:func:`controller_aircraft`;
        ``None``: the plant model's 0.02).
    alpha_stall_rad
        The plant's stall angle the stall penalty is taken from, rad; ``None``: the flown
        JSBSim aircraft's own (:func:`plant_stall_alpha_rad`, 13.2 deg for the 737).
    stall_margin_rad, stall_width_rad, stall_weight
        The stall penalty (:func:`stall_penalty`) starts at ``alpha_stall_rad -
        stall_margin_rad`` (rad) with smoothing width ``stall_width_rad`` (rad) and weight
        ``stall_weight`` (per second, against 1 per m^2 of height error).  The margin is
        the plant's, not the controller model's approach limit: it must cover the gusts
        of the turbulence and the vane's bias, which the controller's prediction lacks.
    speed_floor_mps, speed_floor_width_mps, speed_floor_weight
        The airspeed floor's penalty (:func:`speed_floor_penalty`) starts
        ``speed_floor_mps`` below ``V_ref`` (5 kt: the stabilized approach's lower speed
        edge; ``None``: no floor), with smoothing width ``speed_floor_width_mps`` and
        weight ``speed_floor_weight`` (per second).  On Monte Carlo draws under real
        sensing a severe burst stalled the controller without it; with the default floor
        and width it flies that burst out.  The outcome is marginal: a narrower width
        touched the ground, a floor further below V_ref stalled; the width is felt a few
        m/s above the floor, so the controller flies a held tailwind a little above V_ref
        and crosses the threshold slightly faster.
    descent_bounds
        Keep the measured-start envelope's lower bounds on the predicted height (-50 m)
        and sink rate (-60 m/s vh).  Off by default: a downdraft held over the horizon
        drives the prediction through them, and the NLP, infeasible, hit the iteration
        cap with its start constraint violated on every sample of a severe burst's core
        (far more fallbacks than without the bounds).
    """

    horizon_s: float = 20.0
    intervals: int = 20
    transcription: str = "trapezoidal"
    sample_s: float = 0.1
    wind_mode: str = "hold"
    budget_ms: float = 100.0
    max_iter: int = 25
    jit: bool = True
    solver: str = "ipopt"
    rti_qp: str = "osqp"
    path_floor_m: float = 0.0
    height_scale_m: float = 0.5
    ground_speed_reference: bool = True
    tailwind_speed_margin_mps: float = 0.0
    headwind_speed_cap_mps: float | None = None
    elevator_rate_weight: float = 1.0
    spool_width: float | None = 0.1
    alpha_stall_rad: float | None = None
    stall_margin_rad: float = 0.03
    stall_width_rad: float = 0.01
    stall_weight: float = 1e3
    speed_floor_mps: float | None = 5.0 * KT
    speed_floor_width_mps: float = 1.0
    speed_floor_weight: float = 1e3
    descent_bounds: bool = False

    def __post_init__(self) -> None:
        if self.wind_mode not in ESTIMATOR_MODES:
            raise ValueError(f"wind_mode = {self.wind_mode!r}: allowed {ESTIMATOR_MODES}")
        if self.solver not in NMPC_SOLVERS:
            raise ValueError(f"NMPCSettings.solver = {self.solver!r}: allowed {NMPC_SOLVERS}")
        if self.rti_qp not in RTI_QP_SOLVERS:
            raise ValueError(f"NMPCSettings.rti_qp = {self.rti_qp!r}: allowed {RTI_QP_SOLVERS}")
        for name, lo in (("horizon_s", 1.0), ("sample_s", 0.01), ("budget_ms", 1.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= lo):
                raise ValueError(f"NMPCSettings.{name} = {v!r}: must be >= {lo}")
        if not (isinstance(self.intervals, int) and 2 <= self.intervals <= 500):
            raise ValueError(f"NMPCSettings.intervals = {self.intervals!r}: allowed 2..500")
        if self.transcription not in NMPC_TRANSCRIPTIONS:
            raise ValueError(
                f"NMPCSettings.transcription = {self.transcription!r}: allowed "
                f"{tuple(NMPC_TRANSCRIPTIONS)}"
            )
        positive = {
            "stall_width_rad": self.stall_width_rad,
            "stall_weight": self.stall_weight,
            "elevator_rate_weight": self.elevator_rate_weight,
            "speed_floor_width_mps": self.speed_floor_width_mps,
            "speed_floor_weight": self.speed_floor_weight,
        }
        if self.spool_width is not None:
            positive["spool_width"] = self.spool_width
        if self.alpha_stall_rad is not None:
            positive["alpha_stall_rad"] = self.alpha_stall_rad
        for name, v in positive.items():
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"NMPCSettings.{name} = {v!r}: must be > 0")
        if not (math.isfinite(self.stall_margin_rad) and 0.0 <= self.stall_margin_rad < 0.2):
            raise ValueError(
                f"NMPCSettings.stall_margin_rad = {self.stall_margin_rad!r}: allowed [0, 0.2)"
            )
        speeds = {"tailwind_speed_margin_mps": self.tailwind_speed_margin_mps}
        if self.speed_floor_mps is not None:
            speeds["speed_floor_mps"] = self.speed_floor_mps
        if self.headwind_speed_cap_mps is not None:
            speeds["headwind_speed_cap_mps"] = self.headwind_speed_cap_mps
        for name, v in speeds.items():
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"NMPCSettings.{name} = {v!r}: must be >= 0")


class NMPC:
    """The receding-horizon NLP, built once for an aircraft and an approach.

    ``solve(parameters, guess)``: the parameters (:class:`NMPCParams` packed) are the
    measured state, the controls applied last and the controller wind's.
    """

    def __init__(self, aircraft: Aircraft, ref: ApproachReference, settings: NMPCSettings):
        self.settings, self.ref = settings, ref
        t0 = time.perf_counter()
        model = controller_aircraft(aircraft, settings.spool_width)
        dyn = LongitudinalDynamics(model, ControllerWind(), wind_params=WIND_PARAMS)
        self.nlp = CollocationNLP(
            self._problem(dyn, aircraft, ref, settings),
            NMPC_TRANSCRIPTIONS[settings.transcription](settings.intervals),
            SolverOptions(symbolic="MX", jit=settings.jit, max_iter=settings.max_iter, tol=1e-6),
            stage_layout=settings.solver == "rti" and settings.rti_qp == "hpipm",
        )
        self.build_s = time.perf_counter() - t0

    @staticmethod
    def alpha_limit_rad(s: NMPCSettings) -> float:
        """Where the stall penalty starts, rad: the plant's stall angle (``alpha_stall_rad``
        or :func:`plant_stall_alpha_rad`) less ``stall_margin_rad``."""
        stall = plant_stall_alpha_rad() if s.alpha_stall_rad is None else s.alpha_stall_rad
        return stall - s.stall_margin_rad

    @staticmethod
    def _problem(
        dyn: LongitudinalDynamics, ac: Aircraft, ref: ApproachReference, s: NMPCSettings
    ) -> OptimalControlProblem:
        lim = ac.limits
        # the measured start may lie beyond the plans' envelope: its named, wider variant
        env = landing_envelope(
            lim, None, MEASURED_START if s.descent_bounds else MEASURED_START_FREE_DESCENT
        )
        xa, r = ca.SX.sym("xa", N_AUG), ca.SX.sym("rates", len(RATE_NAMES))
        p = ca.SX.sym("p", len(NMPC_PARAM_NAMES))
        P = NMPCParams.symbols(p)
        v = ca.SX.sym("v", 0)
        x, u = xa[:N_FLIGHT], xa[N_FLIGHT:N_AUG]
        pd = ca.vertcat(1.0, *(P[n] for n in WIND_PARAMS))
        f = ca.Function("f", [xa, r, p], [augmented_rhs(dyn, xa, r, pd)])
        y = path_values(dyn.outputs(x, u, pd))
        alpha, V = y["alpha"], y["airspeed"]
        tg = math.tan(ref.glide_slope_rad)
        h_gp = ref.h0 - (x[0] - ref.x0) * tg
        # airspeed reference: with ``ground_speed_reference`` the approach speed plus the
        # estimated headwind (the ground-speed law's energy reserve), within
        # [-tailwind margin, +headwind cap]; else the approach speed
        Wx0 = P["Wx0"]
        V_cmd = ref.V_ref_mps
        if s.ground_speed_reference:
            additive = ca.fmax(-Wx0, -s.tailwind_speed_margin_mps)
            if s.headwind_speed_cap_mps is not None:
                additive = ca.fmin(additive, s.headwind_speed_cap_mps)
            V_cmd = ref.V_ref_mps + additive
        floor = s.path_floor_m
        h_cmd = floor + softplus(h_gp - floor)  # smooth max(h_gp, floor), width 1 m
        # alpha near the plant's stall is penalized, not forbidden (stall_penalty)
        cost = (
            ((x[1] - h_cmd) / s.height_scale_m) ** 2
            + 0.5 * (x[3] + x[2] * tg) ** 2
            + ((V - V_cmd) / 2.0) ** 2
            + s.elevator_rate_weight * (r[0] / 0.05) ** 2
            + 0.1 * (r[1] / 0.5) ** 2
            + stall_penalty(alpha, NMPC.alpha_limit_rad(s), s.stall_width_rad, s.stall_weight)
        )
        if s.speed_floor_mps is not None:  # the energy reserve: airspeed below the floor
            V_floor = ref.V_ref_mps - s.speed_floor_mps
            cost = cost + speed_floor_penalty(
                V, V_floor, s.speed_floor_width_mps, s.speed_floor_weight
            )
        n_u = len(RATE_NAMES)
        x0, xf = ca.SX.sym("x0", N_AUG), ca.SX.sym("xf", N_AUG)
        u0, uf = ca.SX.sym("u0", n_u), ca.SX.sym("uf", n_u)
        start = [P[f"{n}0"] for n in STATE_NAMES] + [P["delta_e0"], P["throttle0"]]
        path_names = tuple(env.path)  # the airspeed
        p_lo, p_hi = env.path_bounds(path_names)
        return OptimalControlProblem(
            dynamics=f,
            x_bounds=Bounds.of(env.x_lower, env.x_upper, N_AUG, "x"),
            u_bounds=Bounds.of(env.u_lower, env.u_upper, n_u, "rates"),
            x_scale=env.x_scale,
            u_scale=env.u_scale,
            tf=s.horizon_s,
            path=ca.Function("path", [xa, r, v, p], [ca.vertcat(*(y[n] for n in path_names))]),
            path_bounds=Bounds.of(p_lo, p_hi, len(path_names), "p"),
            lagrange=ca.Function("L", [xa, r, v, p], [cost]),
            boundary=ca.Function("b", [x0, xf, u0, uf, v, p], [x0 - ca.vertcat(*start)]),
            boundary_bounds=Bounds.of(0.0, 0.0, N_AUG, "start"),
            objective_scale=100.0,
            state_names=AUG_STATE_NAMES,
            control_names=RATE_NAMES,
            param_names=NMPC_PARAM_NAMES,
            path_names=path_names,
        )

    def solve(self, params: np.ndarray, guess: NLPResult | None) -> NLPResult:
        """One sample's solve: cold by IPOPT (constant guess at the start) without
        ``guess``; else warm from it, by IPOPT or one SQP step (``settings.solver``)."""
        if guess is None:
            x0 = NMPCParams.unpack(params).start
            g = Guess(np.array([0.0]), x0[None, :], np.zeros((1, 2)), np.zeros(0))
            return self.nlp.solve(params, g)
        if self.settings.solver == "rti":
            return self.nlp.solve_sqp(params, guess, 1, qpsol=self.settings.rti_qp)
        return self.nlp.solve(params, guess, warm_start=True)


@dataclass
class NMPCLaw:
    """The NMPC as a JSBSim control law; after a flight: ``solve_ms`` (every solve),
    ``iterations``, ``fallbacks`` (samples that kept the previous plan: the solve failed
    or hit ``max_iter`` far from feasible), ``statuses`` of those, and ``late`` (solves
    over ``budget_ms`` of wall time).

    ``latency`` False: a plan is flown from the sample whose state it was solved from (a
    controller that computes in no time).  True: it takes effect ``max(solve time,
    sample_s)`` after that sample (the computation's delay, at least the one sample of a
    controller that applies its result at the next sampling instant); until then the
    previous plan is flown and no new solve starts (the computer is busy).  Either way a
    plan's time axis starts at its measurement."""

    nmpc: NMPC
    latency: bool = False
    estimator: WindEstimator = field(default_factory=WindEstimator)
    solve_ms: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    fallbacks: int = 0
    late: int = 0
    statuses: dict[str, int] = field(default_factory=dict)
    triggered_at_s: float | None = None

    def __post_init__(self) -> None:
        ref = self.nmpc.ref
        self._u = np.array([ref.delta_e0_rad, ref.throttle0])
        self._plan: NLPResult | None = None
        self._warm: NLPResult | None = None
        self._t_plan = 0.0
        self._next_t = 0.0
        self._pending: tuple[NLPResult, float, float] | None = None  # plan, t_meas, t_on

    def _params(self, m: Measurement) -> np.ndarray:
        e = self.estimator.estimate
        s = self.nmpc.settings
        vx = max(m.vx, 10.0)
        grad = (e.dWx_dt / vx, e.dWh_dt / vx) if s.wind_mode == "extrapolate" else (0.0, 0.0)
        grad = tuple(float(np.clip(g, -1.0, 1.0)) for g in grad)
        return NMPCParams(
            x0=(m.x, m.h, m.vx, m.vh, m.theta, m.q, m.power),
            delta_e0=self._u[0],
            throttle0=self._u[1],
            Wx0=e.Wx,
            Wh0=e.Wh,
            dWx_dx=grad[0],
            dWh_dx=grad[1],
            x_ref=m.x,
        ).pack()

    def __call__(self, t: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        self.estimator.update(m)
        if self._pending is not None and t >= self._pending[2] - 1e-9:
            # before this sample's solve: a plan due now is flown, not replaced unflown
            self._plan, self._t_plan, _ = self._pending
            self._pending = None
        if t >= self._next_t - 1e-9 and self._pending is None:  # (busy until it is due)
            self._next_t = t + self.nmpc.settings.sample_s
            t0 = time.perf_counter()
            res = self.nmpc.solve(self._params(m), self._warm)
            ms = 1e3 * (time.perf_counter() - t0)
            self.solve_ms.append(ms)
            self.iterations.append(res.iterations)
            usable = res.success or (
                res.status == "Maximum_Iterations_Exceeded" and res.max_violation < USABLE_VIOLATION
            )
            self.late += ms > self.nmpc.settings.budget_ms
            if np.all(np.isfinite(res.z)):
                self._warm = res  # the latest iterate, converged or not
            if usable:
                if self.latency:
                    delay = max(1e-3 * ms, self.nmpc.settings.sample_s)
                    self._pending = (res, t, t + delay)
                else:
                    self._plan, self._t_plan = res, t
            else:
                self.fallbacks += 1
                self.statuses[res.status] = self.statuses.get(res.status, 0) + 1
        if self._plan is None:
            return float(self._u[0]), float(self._u[1])
        s = t - self._t_plan
        tn, xn = self._plan.t_nodes, self._plan.x_nodes
        self._u = np.array([np.interp(s, tn, xn[:, 7]), np.interp(s, tn, xn[:, 8])])
        return float(self._u[0]), float(self._u[1])


def fly_nmpc(
    nmpc: NMPC,
    start: ApproachStart,
    wind: Any,
    wind_scale: float = 1.0,
    margin_s: float = 15.0,
    sensors: SensorDraw | None = None,
    latency: bool = False,
) -> Flight:
    """Fly the NMPC law through ``wind`` in JSBSim from the trimmed approach; ``sensors``:
    see :func:`~ocp.guidance.flight.sensed_replay`; ``latency``: each plan takes effect
    after its measured solve time, at the earliest one sample later (:class:`NMPCLaw`)."""
    law = NMPCLaw(nmpc, latency=latency)
    return sensed_replay(start.plan, start, wind, law, wind_scale, margin_s, sensors)
