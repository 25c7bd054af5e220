"""The result of a landing OCP solve: named trajectories, objectives, status, and the
re-simulation check of the optimal controls.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ocp.landing.problem import LandingOCP
from ocp.landing.warm_start import WarmReport
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.simulate import ControlHistory, Simulator
from ocp.model.trajectory import Trajectory
from ocp.plots.trajectories import plot_trajectories
from ocp.solver.nlp import NLPResult, Violation

if TYPE_CHECKING:
    from ocp.landing.solved_setup import SolvedSetup as LandingSetup

__all__ = [
    "AccelerationCheck",
    "LandingSolution",
    "acceleration_check",
    "control_history",
    "make_solution",
    "resimulate",
    "save_solution",
    "SOLUTION_FILE",
]


#: The file of a run folder holding its solution as a warm start (:func:`save_solution`).
SOLUTION_FILE = "solution.npz"

#: Written into every solution file; a file without it was not written here.
SOLUTION_FORMAT = "landing-opt solution 1"


@dataclass(frozen=True)
class LandingSolution:
    """One solve of the landing OCP.

    Attributes
    ----------
    status, success, iterations, solve_s
        IPOPT's status, success flag, iteration count and solver wall time (s).
    J
        The paper's trajectory cost on the collocated trajectory (transcription quadrature).
    acc_max
        Largest acceleration magnitude over the constraint points, m/s^2.
    a_max
        The epigraph variable at the solution, m/s^2 (equals ``acc_max`` when it binds;
        in a J-only solve, ``w = 1``, its rows are lifted and it rests at 0).
    trajectory
        States, controls and outputs at all constraint points (nodes and interior points).
    max_violation
        Largest constraint violation.
    violations
        The largest violations, named.
    result
        The raw NLP result (for warm starts).
    warm
        How the warm start went, for a solve asked to start warm
        (``LandingSetup.solve(warm=...)``); ``None`` for a solve from the default guess.

    A solution from :meth:`ocp.landing.recipe.LandingSetup.solve` knows the setup that
    made it, so :meth:`resimulate` and :meth:`plot` need no arguments; the link is not
    pickled and :func:`dataclasses.replace` drops it.
    """

    status: str
    success: bool
    iterations: int
    solve_s: float
    J: float
    acc_max: float
    a_max: float
    trajectory: Trajectory
    max_violation: float
    violations: tuple[Violation, ...]
    result: NLPResult
    warm: WarmReport | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_setup", None)  # the OCP's compiled functions stay in this process
        return state

    def _landing_setup(self) -> LandingSetup:
        setup = self.__dict__.get("_setup")
        if setup is None:
            raise ValueError(
                "this solution does not know its OCP (it did not come from "
                "LandingSetup.solve); call ocp.landing.solution.resimulate(ocp, solution)"
            )
        return setup

    def resimulate(self, ocp: LandingOCP | None = None) -> Resimulation:
        """Fly the optimal control history with CVODES from the solution's initial state
        (:func:`resimulate`); the largest altitude (m) and airspeed (m/s) differences to
        the collocated trajectory tell how well the mesh resolves the flight."""
        return resimulate(ocp or self._landing_setup().ocp, self)

    def plot(self, path: str | Path, resimulated: bool = True, title: str = "") -> Path:
        """The optimal trajectory (and, with ``resimulated``, its CVODES re-flight) on the
        trajectory panels with the scenario's glide path and the microburst's region
        shaded (:func:`ocp.plots.trajectories.plot_trajectories`); ``path`` is a .png or
        .svg file.  Returns the path written."""
        setup = self._landing_setup()
        ap = setup.flight.scenario.approach
        trajectories = [self.trajectory]
        if resimulated:
            trajectories.append(self.resimulate().trajectory)
        return plot_trajectories(
            trajectories,
            path,
            glide_path=(ap.x0, ap.h0, ap.glide_slope),
            wind_region=setup.flight.wind.region(),
            title=title,
        )

    def save(self, path: str | Path) -> Path:
        """Write the solution as a warm start (:func:`save_solution`):
        ``path`` is a ``.npz`` file or a folder that gets ``solution.npz``.  Returns the
        file written."""
        return save_solution(path, self._landing_setup().ocp, self)

    def summary(self) -> dict:
        """JSON-friendly summary."""
        return {
            "status": self.status,
            "success": self.success,
            "J": self.J,
            "acc_max": self.acc_max,
            "iterations": self.iterations,
            "solve_s": self.solve_s,
            "max_violation": self.max_violation,
            "violations": [
                {"name": v.name, "value": v.value, "t": v.t} for v in self.violations[:5]
            ],
        }


def make_solution(
    ocp: LandingOCP, result: NLPResult, warm: WarmReport | None = None
) -> LandingSolution:
    """Unpack an NLP result into a :class:`LandingSolution` (``warm``: how its warm start
    went, when it was asked to start warm)."""
    X = result.x_points
    t = result.t_points
    states, controls = X[:, :7], X[:, 7:9]
    _, out = ocp.dyn.evaluate(states, controls, params=ocp.dynamics_params(result.params))
    Y = np.column_stack([out[k] for k in OUTPUT_NAMES])
    traj = Trajectory(t=t, states=states, controls=controls, outputs=Y, label="optimal")
    J = result.integrals.get("J_integral", np.nan) + float(
        ocp.terminal_J(result.x_nodes[-1], result.params)
    )
    return LandingSolution(
        status=result.status,
        success=result.success,
        iterations=result.iterations,
        solve_s=result.solve_s,
        J=float(J),
        acc_max=float(np.max(out["acc"])),
        a_max=float(result.v[0]),
        trajectory=traj,
        max_violation=result.max_violation,
        violations=result.violations,
        result=result,
        warm=warm,
    )


def save_solution(path: str | Path, ocp: LandingOCP, solution: LandingSolution) -> Path:
    """Write ``solution`` of ``ocp`` to ``path`` (a ``.npz`` file, or a folder that gets
    :data:`SOLUTION_FILE`) as a warm start: the NLP's scaled primal point and multipliers,
    the parameters and the transcription and mesh (read back by
    :func:`ocp.landing.saved.load_solution`).  Returns the file written."""
    p = Path(path)
    if p.suffix != ".npz":
        p = p / SOLUTION_FILE
    p.parent.mkdir(parents=True, exist_ok=True)
    tr = ocp.transcription
    assert tr is not None
    res = solution.result
    tmp = p.with_name(p.name + ".tmp.npz")
    np.savez(
        tmp,
        format=np.array(SOLUTION_FORMAT),
        z=res.z,
        lam_x=res.lam_x,
        lam_g=res.lam_g,
        params=np.asarray(res.params, dtype=float),
        param_names=np.array(ocp.param_names),
        method=np.array(tr.name),
        degree=np.array(int(getattr(tr, "degree", 3))),
        mesh=np.asarray(tr.mesh, dtype=float),
        n_g=np.array(ocp.nlp.n_g),
        status=np.array(solution.status),
        iterations=np.array(solution.iterations),
        J=np.array(solution.J),
        acc_max=np.array(solution.acc_max),
    )
    tmp.replace(p)
    return p


def control_history(result: NLPResult, per_interval: int = 10, first: int = 7) -> ControlHistory:
    """The optimal elevator and throttle of an NLP result as a dense piecewise-linear
    history (:meth:`ControlHistory.from_rates`).

    The controls are the states ``first, first + 1`` of the result (the landing OCP's
    augmented state: 7; the robust plan's shared controls after its K scenarios) and the
    rates its controls, linear in time within each mesh interval (the OCP's control
    representation), so ``delta_e`` and ``throttle`` are exact quadratic integrals,
    sampled ``per_interval`` times.
    """
    return ControlHistory.from_rates(
        result.t_nodes, result.x_nodes[:, first : first + 2], result.u_nodes, per_interval
    )


@dataclass(frozen=True)
class Resimulation:
    """Re-simulated optimal controls vs the collocated trajectory."""

    trajectory: Trajectory
    max_dh_m: float
    max_dV_mps: float


def resimulate(ocp: LandingOCP, sol: LandingSolution, sim: Simulator | None = None) -> Resimulation:
    """Fly the optimal control history with CVODES and compare at the constraint points."""
    res = sol.result
    sim = sim or Simulator(ocp.dyn)
    pdyn = ocp.dynamics_params(res.params)
    t = sol.trajectory.t
    traj = sim.run(res.x_nodes[0, :7], t, control_history(res), label="re-simulated", params=pdyn)
    n = len(traj)
    dh = np.abs(traj["h"] - sol.trajectory["h"][:n])
    dV = np.abs(traj["V"] - sol.trajectory["V"][:n])
    return Resimulation(traj, float(dh.max()), float(dV.max()))


@dataclass(frozen=True)
class AccelerationCheck:
    """The OCP's acc_max against the acceleration flown between its constraint points.

    Attributes
    ----------
    acc_max_ocp
        The epigraph bound of the solution (at the constraint points), m/s^2.
    acc_max_fine
        Largest acceleration of the re-simulated flight on a grid of ``dt_s``, m/s^2.
    t_at_s
        When the fine-grid maximum occurs, s.
    excess
        ``acc_max_fine / acc_max_ocp - 1`` (fraction; negative: the bound holds).
    dt_s
        Re-simulation grid step, s.
    """

    acc_max_ocp: float
    acc_max_fine: float
    t_at_s: float
    excess: float
    dt_s: float


def acceleration_check(
    ocp: LandingOCP, sol: LandingSolution, dt: float = 0.01, sim: Simulator | None = None
) -> AccelerationCheck:
    """Re-simulate ``sol``'s controls on a ``dt`` grid (s) and compare the acceleration
    between the collocation points with the OCP's acc_max."""
    res = sol.result
    sim = sim or Simulator(ocp.dyn)
    pdyn = ocp.dynamics_params(res.params)
    t = np.arange(0.0, float(sol.trajectory.t[-1]) + 0.5 * dt, dt)
    traj = sim.run(res.x_nodes[0, :7], t, control_history(res), params=pdyn)
    k = int(np.argmax(traj["acc"]))
    fine = float(traj["acc"][k])
    return AccelerationCheck(sol.acc_max, fine, float(traj.t[k]), fine / sol.acc_max - 1.0, dt)
