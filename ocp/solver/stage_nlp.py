"""The collocation NLP in the stage layout (``ocp.solver.stage_layout``), solved by FATROP
or by CasADi's SQP with a structure-exploiting QP solver (HPIPM).

:class:`~ocp.solver.nlp.CollocationNLP` builds this next to its own NLP when
``SolverOptions.nlp = "fatrop"``: the same per-point model mapped over the stages'
points (nodes, interior points and the intervals' end copies), the same assembly
(``ocp.solver.nlp_assembly`` with :class:`~ocp.solver.nlp_assembly.Staged`), the rows
reordered stage by stage with the gap rows in front of each stage.  A solve takes and
gives the NLP's own vectors (start, bounds, solution, multipliers), so results, warm
starts and saved solutions do not depend on the solver.

FATROP's statistics differ from IPOPT's: its return flag is mapped to the IPOPT status
of the same meaning (:data:`FATROP_STATUS`), so the rest of the toolkit reads one set of
names (``"Solve_Succeeded"``, ``"Maximum_Iterations_Exceeded"``, ...).  FATROP takes no
multipliers as a start: a start from a previous result is primal only (with the barrier
start ``SolverOptions.warm_mu_init``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from ocp.solver.collocation import Transcription
from ocp.solver.nlp_assembly import Staged, assemble_nlp
from ocp.solver.options import SolverOptions, sqpmethod_key, sqpmethod_options
from ocp.solver.problem import OptimalControlProblem
from ocp.solver.stage_layout import StageLayout, final_boundary_rows, row_stages
from ocp.solver.structured import PointModel, build_structured_derivatives

__all__ = ["FATROP_STATUS", "STAGE_QP_SOLVERS", "StageNLP", "fatrop_status"]

#: The QP solvers of ``sqpmethod`` that read the QP stage by stage (CasADi detects the
#: stages from the sparsity of the stage layout's constraint Jacobian).
STAGE_QP_SOLVERS = ("hpipm",)

#: FATROP's return flags (``stats()["fatrop"]["return_flag"]``) as IPOPT's statuses.
FATROP_STATUS = {
    0: "Solve_Succeeded",
    1: "Maximum_Iterations_Exceeded",
    2: "Solved_To_Acceptable_Level",
    3: "Infeasible_Problem_Detected",
    4: "Restoration_Failed",  # FATROP: line search failed
    5: "Error_In_Step_Computation",
    6: "Unknown_Error",
}


def fatrop_status(stats: dict[str, Any]) -> str:
    """The IPOPT-named status of a FATROP solve's ``stats()``."""
    flag = stats.get("fatrop", {}).get("return_flag")
    if flag is None:
        return str(stats.get("return_status", "unknown"))
    return FATROP_STATUS.get(int(flag), f"Fatrop_Return_Flag_{int(flag)}")


class StageNLP:
    """The stage-ordered NLP of a collocation NLP and its FATROP solvers.

    Parameters
    ----------
    problem, transcription
        The optimal control problem and its transcription.
    point
        The per-point model ``(x, u, v, p) -> (xdot, [c], [L])`` of the NLP.
    interior_node
        Node of the interior condition.
    labels, equality
        The NLP's row labels (``ocp.solver.nlp_assembly``) and which rows are equalities
        (``lbg == ubg`` as built).
    options
        Solver options (graph type, limits).
    point_model, make_function
        The point model in SX and the maker of its compiled derivative functions
        (``ocp.solver.structured``: with ``structured_derivatives`` and an MX graph,
        FATROP gets the constraint Jacobian and the Lagrangian's gradient and Hessian
        assembled from the point derivatives instead of CasADi's AD of the stage graph).
    fatrop
        Whether FATROP solves it (else only the SQP of :meth:`solve_sqp`: no structured
        derivatives are built).

    Attributes
    ----------
    layout
        The index maps (:class:`~ocp.solver.stage_layout.StageLayout`).
    n_w, n_gs
        Sizes of the stage vector and of the stage constraint vector.
    """

    def __init__(
        self,
        problem: OptimalControlProblem,
        transcription: Transcription,
        point: ca.Function,
        interior_node: int,
        labels: list[tuple[str, int, int]],
        equality: np.ndarray,
        options: SolverOptions,
        point_model: PointModel,
        make_function: Callable[..., ca.Function],
        fatrop: bool = True,
    ) -> None:
        pr, tr = problem, transcription
        N, ni = tr.n_intervals, tr.n_interior_states
        final = final_boundary_rows(pr)
        stages = row_stages(labels, N, ni, final)
        lay = self.layout = StageLayout.build((N, pr.n_x, pr.n_u, pr.n_v, ni), stages)
        self.options = options
        sym = ca.MX if options.symbolic == "MX" else ca.SX
        w, P = sym.sym("w", lay.n_w), sym.sym("p", pr.n_p)
        xs, us = ca.DM(np.asarray(pr.x_scale, float)), ca.DM(np.asarray(pr.u_scale, float))
        vs = np.asarray(pr.v_scale, dtype=float)

        def states(name: str):
            return ca.diag(xs) @ lay.block(w, name)

        X, XI, XE = states("x"), states("xi"), states("x_end")
        U, U1 = ca.diag(us) @ lay.block(w, "u"), ca.diag(us) @ lay.block(w, "u_next")
        V = lay.block(w, "v")
        if pr.n_v:
            V = V * ca.repmat(ca.DM(vs), 1, N + 1)
        tf = V[pr.static_names.index(pr.tf), :] if pr.free_final_time else float(pr.tf)
        if ni:
            tau = np.asarray(tr.tau, dtype=float)
            U0, dU = U[:, :N], U1 - U[:, :N]
            UI = ca.reshape(ca.vertcat(*[U0 + t * dU for t in tau]), pr.n_u, N * ni)
            VI = ca.reshape(ca.repmat(V[:, :N], ni, 1), pr.n_v, N * ni)
        else:
            UI, VI = sym(pr.n_u, 0), sym(pr.n_v, 0)
        M = N + 1 + N * ni  # the NLP's points; then the N end copies
        XP, UP, VP = ca.horzcat(X, XI, XE), ca.horzcat(U, UI, U1), ca.horzcat(V, VI, V[:, :N])
        res = point.map(M + N)(XP, UP, VP, ca.repmat(P, 1, M + N))
        out = {name: r[:, :M] for name, r in zip(point.name_out(), res, strict=True)}
        staged = Staged(x_end=XE, f_end=res[0][:, M:], final_rows=final)
        variables = (X, U, XI, V, P, tf)
        J, g, *_ = assemble_nlp(pr, tr, interior_node, variables, out, staged)
        if pr.lagrange is not None:  # the objective from the running cost alone (as the NLP)
            cost = pr.lagrange.map(M)(XP[:, :M], UP[:, :M], VP[:, :M], ca.repmat(P, 1, M))
            J = assemble_nlp(pr, tr, interior_node, variables, {**out, "L": cost}, staged)[0]
        gs = lay.constraints(w, g)
        self._nlp = {"x": w, "p": P, "f": J / pr.objective_scale, "g": gs}
        self._equality = [bool(e) for e in lay.rows(equality, True)]
        self.n_w, self.n_gs = lay.n_w, int(gs.size1())
        self._solvers: dict[tuple[int, float | None, bytes], ca.Function] = {}
        self._sqp: dict[tuple[str, int, str], ca.Function] = {}
        self._structured = None
        if fatrop and options.structured_derivatives and options.symbolic == "MX":
            offsets = np.cumsum([0, *(point.size1_out(i) for i in range(point.n_out()))])

            def outer(Fs: ca.MX) -> tuple[ca.MX, ca.MX]:  # the stage NLP from point outputs
                rows = dict(zip(point.name_out(), ca.vertsplit(Fs, offsets.tolist()), strict=True))
                cols = {name: r[:, :M] for name, r in rows.items()}
                ends = Staged(x_end=XE, f_end=rows["xdot"][:, M:], final_rows=final)
                Jo, go, *_ = assemble_nlp(pr, tr, interior_node, variables, cols, ends)
                return Jo / pr.objective_scale, lay.constraints(w, go)

            self._structured = build_structured_derivatives(
                point_model,
                w,
                P,
                ca.vertcat(XP, UP, VP),
                outer,
                options.jit_function_options(0),
                make_function,
                solver="fatrop",
            )

    def solver(
        self, pattern: bytes, max_iter: int | None = None, mu_init: float | None = None
    ) -> ca.Function:
        """FATROP on the stage NLP for rows whose bounds make the ``pattern``
        (:meth:`pattern`), with iteration limit ``max_iter`` (default the options') and
        barrier start ``mu_init`` (default FATROP's); one kept per setting.

        One instance per pattern: CasADi's FATROP interface rebuilds its solver when the
        rows' split into equalities, inequalities and free rows changes between solves,
        and the rebuilt solver runs with FATROP's default options, not the given ones (a
        weighted solve after a J-only one, whose lifted rows differ, ran at FATROP's
        default tolerance and took more than twice the iterations of the same solve on
        a fresh instance; ``tests/ocp/solver/test_fatrop.py``)."""
        key = (int(self.options.max_iter if max_iter is None else max_iter), mu_init, pattern)
        if key not in self._solvers:
            opts = self.options.fatrop_casadi(key[0], key[1])
            opts.update(structure_detection="auto", equality=self._equality)
            if self._structured is not None:
                opts.update(self._structured.nlpsol_options())
            self._solvers[key] = ca.nlpsol("fatrop", "fatrop", self._nlp, opts)
        return self._solvers[key]

    @staticmethod
    def pattern(lbg: np.ndarray, ubg: np.ndarray) -> bytes:
        """The rows' split by their bounds (equality, free, other), as a key."""
        lbg, ubg = np.asarray(lbg, float), np.asarray(ubg, float)
        free = np.isneginf(lbg) & np.isposinf(ubg)
        return np.packbits(np.concatenate([lbg == ubg, free])).tobytes()

    def solve(
        self,
        args: dict[str, Any],
        max_iter: int | None = None,
        mu_init: float | None = None,
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Solve with ``args`` in the NLP's own layout (``x0``, ``p``, ``lbx``, ``ubx``,
        ``lbg``, ``ubg``), iteration limit ``max_iter`` and barrier start ``mu_init``
        (:meth:`solver`); returns the solution (``x``, ``f``, ``lam_x``, ``lam_g``) in that
        layout and the solver's statistics with the IPOPT-named ``return_status``."""
        solver = self.solver(self.pattern(args["lbg"], args["ubg"]), max_iter, mu_init)
        sol = solver(**self._stage_args(args))
        stats = dict(solver.stats())
        stats["return_status"] = fatrop_status(stats)
        return self._nlp_solution(sol), stats

    def _stage_args(self, args: dict[str, Any]) -> dict[str, Any]:
        """The solver arguments in the stage layout of ``args`` in the NLP's layout."""
        lay = self.layout
        return {
            "x0": lay.from_z(args["x0"]),
            "p": args["p"],
            "lbx": lay.from_z(args["lbx"]),
            "ubx": lay.from_z(args["ubx"]),
            "lbg": lay.rows(args["lbg"], 0.0),
            "ubg": lay.rows(args["ubg"], 0.0),
        }

    def _nlp_solution(self, sol: dict[str, Any]) -> dict[str, Any]:
        """A stage solution (``x``, ``f``, ``lam_x``, ``lam_g``) in the NLP's layout."""
        lay = self.layout
        return {
            "x": ca.DM(lay.to_z(np.asarray(sol["x"]))),
            "f": sol["f"],
            "lam_x": ca.DM(lay.lam_x_to_z(np.asarray(sol["lam_x"]))),
            "lam_g": ca.DM(lay.lam_g_to_nlp(np.asarray(sol["lam_g"]))),
        }

    def solve_sqp(
        self,
        args: dict[str, Any],
        qpsol: str,
        iterations: int,
        qpsol_options: dict[str, Any] | None = None,
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """``iterations`` steps of CasADi's ``sqpmethod`` on the stage NLP, each QP solved
        by ``qpsol`` (``ocp.solver.options.sqpmethod_options``), from ``args`` in the
        NLP's own layout (``x0``, ``lam_x0``, ``lam_g0``, ``p``, bounds); the solution and
        statistics as :meth:`solve` gives them.  The start's multipliers go to the
        originals (each copy and gap row starts at 0: :meth:`StageLayout.lam_x_to_z` sums
        the copies, and the gap rows are linear)."""
        lay = self.layout
        key = sqpmethod_key(qpsol, iterations, qpsol_options)
        if key not in self._sqp:
            opts = sqpmethod_options(qpsol, iterations, qpsol_options)
            self._sqp[key] = ca.nlpsol("sqp_stage", "sqpmethod", self._nlp, opts)
        solver = self._sqp[key]
        lam_w = np.zeros(lay.n_w)
        lam_w[lay.z_from_w] = np.asarray(args["lam_x0"], float).ravel()
        lam_g = lay.rows(np.asarray(args["lam_g0"], float).ravel(), 0.0)
        sol = solver(**self._stage_args(args), lam_x0=lam_w, lam_g0=lam_g)
        return self._nlp_solution(sol), dict(solver.stats())
