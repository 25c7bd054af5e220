"""Throughput and accuracy of the batched time-series simulation
(``landing-opt benchmark simulation``).

``simulations`` flights of the scenario's approach (the full horizon), each from a random
design of the ``ga-control`` problem (seeded: entry Mach in the design box, elevator and
throttle knots uniform in their ranges), are flown together by
:class:`ocp.population.simulator.BatchSimulator`; the median wall time over ``repeats`` calls
gives the throughput.  A few of them (``reference``) are flown again by CVODES (BDF,
tolerances 1e-9, :class:`ocp.model.simulate.Simulator`) under the same piecewise-linear
controls, and the largest altitude difference up to the ground contact (where the model
ends) is reported.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from moo.evaluations.simulated import ControlGAEvaluator
from moo.evaluations.tasks import ProblemSpec
from ocp.landing.design import design_box_from_config
from ocp.model.integrator import SPOOL_SUBSTEPS
from ocp.model.simulate import ControlHistory, Simulator
from ocp.scenario import Scenario

__all__ = ["SimulationBenchmark", "benchmark_simulation", "SIMULATION_JSON_KEYS"]

SIMULATION_JSON_KEYS = ("simulations", "simulations_per_s", "max_dh_vs_cvodes_m", "dt_s", "method")


@dataclass(frozen=True)
class SimulationBenchmark:
    """What ``landing-opt benchmark simulation --json`` prints.

    Attributes
    ----------
    simulations
        Flights per batch.
    simulations_per_s
        Flights per second of wall time (median of the repeats).
    max_dh_vs_cvodes_m
        Largest altitude difference to CVODES over the reference flights, m.
    dt_s
        Step, s.
    method
        Integrator and evaluation.
    duration_s, steps, threads, repeats, median_s, reference_flights, cores, crashed
        Horizon (s), steps per flight, threads of the map, timed calls, their median wall
        time (s), flights compared with CVODES, cores of the machine, flights that reached
        the ground.
    """

    simulations: int
    simulations_per_s: float
    max_dh_vs_cvodes_m: float
    dt_s: float
    method: str
    duration_s: float
    steps: int
    threads: int
    repeats: int
    median_s: float
    reference_flights: int
    cores: int
    crashed: int

    def to_json(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def benchmark_simulation(
    scenario: Scenario,
    simulations: int = 400,
    dt: float = 0.5,
    repeats: int = 3,
    reference: int = 6,
    seed: int = 0,
) -> SimulationBenchmark:
    """Fly ``simulations`` random ``ga-control`` designs at once, ``repeats`` times."""
    for name, v, lo in (("simulations", simulations, 1), ("repeats", repeats, 1)):
        if v < lo:
            raise ValueError(f"--{name} {v}: need an integer >= {lo}")
    if not 0.0 < dt <= 2.0:
        raise ValueError(f"--dt {dt}: outside (0, 2] s")
    box = design_box_from_config(scenario.raw.get("design"))
    spec = ProblemSpec("ga-control", dict(scenario.raw), scenario.source, box, ga_dt_s=dt)
    ev = ControlGAEvaluator(spec)
    prob = ev.problem
    rng = np.random.default_rng(seed)
    lo, hi = spec.lower, spec.upper
    X = lo + rng.random((simulations, lo.size)) * (hi - lo)
    x0, U, valid, _, _ = ev.flights(prob, X)
    prob.sim.fly(x0, U, spec.wind_scale)  # builds the map for this population size
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fl = prob.sim.fly(x0, U, spec.wind_scale)
        times.append(time.perf_counter() - t0)
    med = float(np.median(times))
    h = fl.state("h")
    crashed = int(np.sum(~np.all(h > 0.0, axis=1)))
    cv = Simulator(ev.dyn)
    t = prob.t
    dh = 0.0
    n_ref = 0
    for i in np.nonzero(valid)[0][:reference]:
        ref = cv.run(
            x0[i],
            t,
            ControlHistory(t, U[i]),
            wind_scale=spec.wind_scale,
            stop_at_ground=True,
        )
        n = ref.t.size
        keep = (ref["h"] > 0.0) & (h[i, :n] > 0.0)
        dh = max(dh, float(np.max(np.abs(ref["h"][keep] - h[i, :n][keep]))))
        n_ref += 1
    return SimulationBenchmark(
        simulations=simulations,
        simulations_per_s=simulations / med,
        max_dh_vs_cvodes_m=dh,
        dt_s=prob.sim.dt,
        method=(
            f"batched fixed-step RK4 (engine spool on {SPOOL_SUBSTEPS} RK4 substeps), CasADi "
            f"map over {prob.sim.threads} threads, "
            f"{'compiled' if prob.sim.compiled else 'interpreted'} step with the scenario's "
            "aerodynamic model"
        ),
        duration_s=float(t[-1]),
        steps=prob.sim.n_steps,
        threads=prob.sim.threads,
        repeats=repeats,
        median_s=med,
        reference_flights=n_ref,
        cores=os.cpu_count() or 1,
        crashed=crashed,
    )
