"""The landing problem evaluated on batches of simulated flights: the same entry, the same
J and acc_max, the same bounds and path constraints as the OCP (:mod:`ocp.landing.problem`),
measured on the flights of :class:`ocp.population.simulator.BatchSimulator`.

Constraint violations are normalized and summed (0 = feasible), one term per OCP
constraint group, each the largest excess along the flight divided by a scale::

    altitude      h >= h_floor                            10 m
    alpha         alpha in the aircraft's and database's  0.01 rad
    airspeed      V in [V_min, V_max]                     1 m/s
    mach          Mach in the database's box              0.01
    attitude      theta, q within their bounds            0.01 rad (rad/s)
    power         power within its bounds                 0.01
    gate          (trimmed entry) alpha, theta, delta_e at entry_s inside the design box
    ground        contact before the end of the horizon: the fraction not flown

The bounds are those of the landing model's declaration
(:func:`ocp.model.landing_model.landing_envelope`: theta within 0.6 rad, q within 1 rad/s,
power in [0, 1]).  The elevator and throttle ranges and rate limits hold by construction
of the control histories (:mod:`ocp.population.knots`); a trimmed entry that has no steady
solution (no converged trim, throttle outside [0, 1]) is infeasible with violation 10.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ocp.landing.config import ocp_config, with_aero_box
from ocp.landing.design import DesignBox
from ocp.landing.problem import LandingOptions
from ocp.landing.recipe import FlightSetup
from ocp.model.dynamics import state_from_paper_variables
from ocp.model.landing_model import LandingEnvelope, landing_envelope
from ocp.model.objectives import running_cost, terminal_cost
from ocp.population.simulator import BatchFlights, BatchSimulator, EntryTrim

__all__ = ["BatchLanding", "FlightScores", "VIOLATION_TERMS", "NO_TRIM_VIOLATION"]

VIOLATION_TERMS = ("altitude", "alpha", "airspeed", "mach", "attitude", "power", "gate", "ground")
NO_TRIM_VIOLATION = 10.0


@dataclass(frozen=True)
class FlightScores:
    """J, acc_max and the constraint violations of ``N`` flights.

    Attributes
    ----------
    J, acc_max
        Objectives of the flown part (J m^2 s + deg^2 s, acc_max m/s^2), shape (N,); J
        against the scenario's elevator reference (``[objective] elevator_reference``).
    J_held
        The paper's J (m^2 s + deg^2 s): against each flight's own initial elevator
        ``delta_e(0)``, shape (N,) (``J`` itself with ``elevator_reference = "held"``).
    violation
        Sum of the normalized violations, shape (N,) (0 = feasible).
    terms
        :data:`VIOLATION_TERMS` -> normalized violation, shape (N,) each.
    crashed, contact_time_s, contact_x_m
        Ground contact (h = 0) before the end, its time (s) and position (m) (NaN if none).
    h_min
        Lowest altitude of the flown part, m.
    t_acc_max_s
        When acc_max occurs, s.
    gate
        ``(alpha rad, theta rad, delta_e rad)`` at the gate (NaN without one), shape (N, 3).
    """

    J: np.ndarray
    J_held: np.ndarray
    acc_max: np.ndarray
    violation: np.ndarray
    terms: dict[str, np.ndarray]
    crashed: np.ndarray
    contact_time_s: np.ndarray
    contact_x_m: np.ndarray
    h_min: np.ndarray
    t_acc_max_s: np.ndarray
    gate: np.ndarray

    def worst(self, i: int) -> str:
        """Name of the largest violation term of flight ``i`` ("" when feasible)."""
        vals = {k: float(v[i]) for k, v in self.terms.items()}
        k = max(vals, key=vals.__getitem__)
        return k if vals[k] > 0.0 else ""


class BatchLanding:
    """The scenario's landing problem for batches of flights (no NLP is built).

    Parameters
    ----------
    flight
        The scenario's flight model.
    dt
        Step of the simulation, s.
    box
        The design box (gate bounds of a trimmed entry).
    """

    def __init__(self, flight: FlightSetup, dt: float, box: DesignBox) -> None:
        sc = flight.scenario
        cfg = ocp_config(sc)
        self.flight, self.box = flight, box
        self.options: LandingOptions = with_aero_box(cfg.options, flight.aircraft)
        self.approach = sc.approach
        self.spec = sc.objective
        self.sim = BatchSimulator(flight.dyn, self.approach.duration, dt)
        opt = self.options
        #: The OCP's bounds (the landing model's plan envelope).
        self.envelope: LandingEnvelope = landing_envelope(flight.aircraft.limits, opt)
        env = self.envelope
        self.alpha_range = env.path["alpha"]
        self.delta_e_range = env.bounds("delta_e")
        self.throttle_range = env.bounds("throttle")
        self.delta_e_rate_max = env.bounds("delta_e_rate")[1]
        self.throttle_rate_max = env.bounds("throttle_rate")[1]
        ap, tr = self.approach, flight.trim
        self.entry_trim = EntryTrim(
            flight.dyn, ap.x0, ap.h0, -ap.glide_slope, (tr.theta, tr.delta_e, tr.throttle)
        )
        self.gate_index = (
            int(np.argmin(np.abs(self.sim.t - opt.entry_s))) if opt.entry == "trimmed" else None
        )

    @property
    def t(self) -> np.ndarray:
        return self.sim.t

    def with_dt(self, dt: float) -> BatchLanding:
        """The same problem on another simulation step (the ruler: 0.05 s)."""
        return BatchLanding(self.flight, dt, self.box)

    # ---------------------------------------------------------------- entry
    def trimmed_entry(
        self, mach0: np.ndarray, wind_scale: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flight states (N, 7), entry controls (N, 2) and whether the trim exists (N,)."""
        X, ok = self.entry_trim.states(mach0, wind_scale)
        return X[:, :7], X[:, 7:9], ok

    def paper_entry(
        self, designs: np.ndarray, wind_scale: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The paper's initial states from ``(alpha0, mach0, theta0, delta_e0)`` (N, 4), the
        engine at the trim throttle: states (N, 7), controls (N, 2), valid (N,)."""
        ap, thr = self.approach, self.flight.trim.throttle
        X = np.zeros((designs.shape[0], 7))
        ok = np.ones(designs.shape[0], bool)
        for i, (a, m, th, _) in enumerate(designs):
            try:
                X[i] = state_from_paper_variables(
                    a,
                    m,
                    th,
                    ap.h0,
                    x0=ap.x0,
                    power0=thr,
                    wind=self.flight.wind,
                    wind_scale=wind_scale,
                )
            except ValueError:
                ok[i] = False
                X[i] = self.flight.trim.state
        U = np.column_stack([designs[:, 3], np.full(designs.shape[0], thr)])
        return X, U, ok

    def elevator_reference(self, initial_de: np.ndarray) -> np.ndarray:
        """J's reference elevator (rad) of flights starting at the elevators ``initial_de``
        (N,), as the OCP: with ``[objective] elevator_reference = "held"`` the flights' own
        initial elevators; with ``"trim"`` the trimmed approach's elevator (trimmed entry)
        or the design's initial elevator (the paper's entry)."""
        de0 = np.asarray(initial_de, float)
        if self.spec.held or self.options.entry == "paper":
            return de0
        return np.full(np.shape(de0), self.flight.trim.delta_e)

    # ---------------------------------------------------------------- scores
    def scores(
        self, fl: BatchFlights, de_ref: np.ndarray, alpha0: np.ndarray | None = None
    ) -> FlightScores:
        """J, acc_max and violations of the flights ``fl`` (J's reference elevator
        ``de_ref`` (N,), rad; ``alpha0`` (N,) for a reference angle ``alpha0``)."""
        t = fl.t
        N = len(fl)
        ap, spec = self.approach, self.spec
        h = fl.state("h")
        below = ~(h > 0.0)  # NaN counts as below
        below[:, 0] = False
        crashed = below.any(axis=1)
        k_hit = np.where(crashed, np.argmax(below, axis=1), t.size - 1)
        contact_t = np.full(N, np.nan)
        contact_x = np.full(N, np.nan)
        x_pos = fl.state("x")
        for i in np.nonzero(crashed)[0]:
            k = k_hit[i]
            frac = h[i, k - 1] / (h[i, k - 1] - h[i, k]) if np.isfinite(h[i, k]) else 0.0
            contact_t[i] = t[k - 1] + frac * (t[k] - t[k - 1])
            contact_x[i] = x_pos[i, k - 1] + frac * (x_pos[i, k] - x_pos[i, k - 1])
        # Flown samples: up to the last one above ground.
        flown = np.arange(t.size)[None, :] < np.where(crashed, k_hit, t.size)[:, None]
        a0 = (
            np.full(N, spec.angle(0.0))
            if spec.reference_angle is not None
            else np.asarray(alpha0 if alpha0 is not None else fl.outputs["alpha"][:, 0], float)
        )
        last = np.where(crashed, k_hit - 1, t.size - 1)
        rows = np.arange(N)
        de = fl.state("delta_e")
        phi = terminal_cost(fl.state("vx")[rows, last], fl.state("vh")[rows, last], a0, spec)

        def cost(ref: np.ndarray) -> np.ndarray:
            """J of the flown part against the reference elevators ``ref`` (N,), rad."""
            L = running_cost(x_pos, h, de, ap.x0, ap.h0, a0[:, None], ref[:, None], spec)
            return np.trapezoid(np.where(flown, L, 0.0), t, axis=1) + phi

        J = cost(np.asarray(de_ref, float))
        J_held = J if spec.held else cost(de[:, 0])
        acc = np.where(flown, fl.outputs["acc"], -np.inf)
        k_acc = np.argmax(acc, axis=1)
        acc_max = acc[rows, k_acc]

        def excess(v: np.ndarray) -> np.ndarray:
            v = np.where(flown, v, -np.inf)
            return np.maximum(np.nan_to_num(v.max(axis=1), nan=1e3, neginf=0.0), 0.0)

        al, V, ma = fl.outputs["alpha"], fl.outputs["V"], fl.outputs["mach"]
        env = self.envelope

        def outside(v: np.ndarray, bounds: tuple[float, float]) -> np.ndarray:
            """How far ``v`` lies outside ``(lower, upper)`` (negative inside)."""
            return np.maximum(v - bounds[1], bounds[0] - v)

        terms = {
            "altitude": excess(env.bounds("h")[0] - h) / 10.0,
            "alpha": excess(outside(al, env.path["alpha"])) / 0.01,
            "airspeed": excess(outside(V, env.path["airspeed"])) / 1.0,
            "mach": excess(outside(ma, env.path["mach"])) / 0.01,
            "attitude": np.maximum(
                excess(outside(fl.state("theta"), env.bounds("theta"))),
                excess(outside(fl.state("q"), env.bounds("q"))),
            )
            / 0.01,
            "power": excess(outside(fl.state("power"), env.bounds("power"))) / 0.01,
            "gate": np.zeros(N),
            "ground": np.where(crashed, 1.0 - (contact_t - t[0]) / (t[-1] - t[0]), 0.0),
        }
        gate = np.full((N, 3), np.nan)
        if self.gate_index is not None:
            g = self.gate_index
            gate = np.column_stack([al[:, g], fl.state("theta")[:, g], fl.state("delta_e")[:, g]])
            lo, hi = self.box.lower_array, self.box.upper_array
            cols = (0, 2, 3)  # alpha0, theta0, delta_e0 of the design box
            gv = np.zeros(N)
            for j, c in enumerate(cols):
                gv = gv + np.maximum(np.maximum(gate[:, j] - hi[c], lo[c] - gate[:, j]), 0.0)
            terms["gate"] = np.where(crashed & (k_hit <= g), 1.0, gv / 0.01)
        violation = np.sum([v for v in terms.values()], axis=0)
        return FlightScores(
            J=np.where(np.isfinite(J), J, np.nan),
            J_held=np.where(np.isfinite(J_held), J_held, np.nan),
            acc_max=acc_max,
            violation=violation,
            terms=terms,
            crashed=crashed,
            contact_time_s=contact_t,
            contact_x_m=contact_x,
            h_min=np.min(np.where(flown, h, np.inf), axis=1),
            t_acc_max_s=t[k_acc],
            gate=gate,
        )
