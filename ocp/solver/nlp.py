"""Transcribe an :class:`~ocp.solver.problem.OptimalControlProblem` into one NLP and solve it
with IPOPT (or FATROP, ``SolverOptions.nlp``), rebuilding nothing between solves.

The NLP is built once.  One per-point function (dynamics, path constraints and running
costs, with common subexpressions eliminated) is mapped over every mesh point; by default
the graph is MX with that function JIT-compiled (``ocp.solver.jit_cache``), or SX with
everything inlined (``SolverOptions.symbolic``).  Decision variables are scaled by the
problem's nominal magnitudes.  Parameters (initial state, weights, epsilon, wind
intensity, ...) are NLP parameters: :meth:`CollocationNLP.solve` changes them and
re-solves, optionally warm-started (primal and dual) from a previous result.

Layout of the (scaled) decision vector: node states ``X`` (n_x, N+1), node controls ``U``
(n_u, N+1), interior collocation states ``XI`` (n_x, N * n_interior) (Hermite-Simpson
midpoints, Radau interior points), static variables ``V`` (n_v); each matrix stored
column-major.  With FATROP the NLP is solved in its stage layout
(``ocp.solver.stage_nlp``), whose vectors map to and from these exactly: results are the
same objects whichever solver made them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np

from ocp.solver.collocation import Transcription
from ocp.solver.jit_cache import JitFunctions, build_compiled
from ocp.solver.nlp_assembly import assemble_nlp
from ocp.solver.options import SolverOptions, sqpmethod_key, sqpmethod_options
from ocp.solver.problem import OptimalControlProblem
from ocp.solver.result import Guess, NLPResult, SolveProfile, SolveTimes, Violation
from ocp.solver.stage_nlp import STAGE_QP_SOLVERS, StageNLP
from ocp.solver.structured import PointModel, build_structured_derivatives
from ocp.solver.threads import limit_solver_blas_threads

__all__ = [
    "SolverOptions",
    "Guess",
    "NLPResult",
    "SolveProfile",
    "SolveTimes",
    "Violation",
    "CollocationNLP",
]


_SUCCESS = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}


#: Options that silence CasADi's QP solvers inside ``sqpmethod``.
class CollocationNLP:
    """The NLP of ``problem`` transcribed by ``transcription``; build once, solve often.

    Parameters
    ----------
    problem
        The optimal control problem.
    transcription
        A transcription object (``HermiteSimpson(50)``, ``Radau(30, degree=3)``, ...).
    options
        Solver options (``options.nlp``: IPOPT, or FATROP on the stage layout; a problem
        the stage layout cannot hold is a
        :class:`~ocp.solver.stage_layout.StageError`).
    integrals
        Integrands reported with each result (``NLPResult.integrals``).
    lifted_rows
        ``params -> indices of g`` whose bounds are lifted to (-inf, inf) for a solve with
        those parameters: constraints that cannot matter to that solve (the landing OCP's
        acceleration epigraph when its objective ignores it).  Violations are measured
        against the bounds of the solve (:meth:`g_bounds`).
    stage_layout
        Also build the stage-ordered NLP (:attr:`stage`) with IPOPT as the NLP solver:
        the structure-exploiting QPs of :meth:`solve_sqp` solve in it (FATROP always
        builds it).

    Attributes
    ----------
    build_s
        Wall time to build the NLP and create the IPOPT solver, s (FATROP's solvers are
        made at the first solve of each row pattern, ``ocp.solver.stage_nlp``).
    n_z, n_g
        Numbers of decision variables (length of z) and constraints.
    stage
        The stage-ordered NLP FATROP and the structure-exploiting QPs solve
        (:class:`~ocp.solver.stage_nlp.StageNLP`), ``None`` with IPOPT unless
        ``stage_layout``.
    """

    def __init__(
        self,
        problem: OptimalControlProblem,
        transcription: Transcription,
        options: SolverOptions | None = None,
        integrals: dict[str, ca.Function] | None = None,
        lifted_rows: Callable[[np.ndarray], np.ndarray] | None = None,
        stage_layout: bool = False,
    ) -> None:
        t0 = time.perf_counter()
        self._stage_layout = bool(stage_layout)
        self._integrand_fns = dict(integrals or {})
        self._lifted_rows = lifted_rows
        self.problem = problem
        self.transcription = transcription
        self.options = options or SolverOptions()
        _, self._compiling = build_compiled(self._build, self.options.jit_background)
        self._make_solvers()
        self.build_s = time.perf_counter() - t0

    def _make_solvers(self) -> None:
        """The cold solver (IPOPT, or FATROP on the stage layout); the others are made
        (and kept) when first asked for."""
        if self.options.nlp == "fatrop":  # made per row pattern at the first solve
            self._solver_cold = None
        else:
            self._solver_cold = ca.nlpsol("cold", "ipopt", self._nlp, self._ipopt_options(False))
            limit_solver_blas_threads()  # loaded with the first IPOPT solver
        self._solver_warm: dict[tuple[float, str, int], ca.Function] = {}
        self._solver_capped: dict[int, ca.Function] = {}  # cold settings, another max_iter
        self._solver_sqp: dict[tuple[str, int, str], ca.Function] = {}

    @property
    def compiling(self) -> bool:
        """The per-point model still runs in CasADi's virtual machine while its compiled
        code is built (``SolverOptions.jit_background``)."""
        return self._compiling is not None and not self._compiling.done()

    def finish_compilation(self) -> None:
        """Wait for the background compilation of the model, if one runs (its objects are
        then in the cache for later processes; this NLP switches at its next solve)."""
        if self._compiling is not None:
            self._compiling.wait()

    def _use_compiled(self) -> None:
        """Once the background compilation has finished, build the NLP again with the
        compiled functions (their objects now cached; the same values, faster calls)."""
        if self._compiling is None or not self._compiling.done():
            return
        self._compiling = None
        self._build(JitFunctions(background=False))
        self._make_solvers()

    def _ipopt_options(self, warm: bool, options: SolverOptions | None = None) -> dict[str, Any]:
        """nlpsol options for IPOPT: the solver options and, when built, the assembled
        constraint Jacobian and Lagrangian Hessian (``ocp.solver.structured``)."""
        opts = (options or self.options).to_casadi(warm)
        if self._structured is not None:
            opts.update(self._structured.nlpsol_options())
        return opts

    def _primal_start_solver(self, max_iter: int | None) -> ca.Function:
        """IPOPT with the cold settings and the iteration limit ``max_iter`` (kept)."""
        if max_iter is None or int(max_iter) == int(self.options.max_iter):
            return self._solver_cold
        n = int(max_iter)
        if n not in self._solver_capped:
            opts = self._ipopt_options(False, replace(self.options, max_iter=n))
            self._solver_capped[n] = ca.nlpsol("cold_capped", "ipopt", self._nlp, opts)
        return self._solver_capped[n]

    def rows(self, kind: str, name: str) -> np.ndarray:
        """Indices of g of the constraint ``name`` of ``kind`` (``"path"``, ``"boundary"``,
        ``"interior"``), at every point where it is imposed."""
        names = {
            "path": self.problem.path_names,
            "boundary": self.problem.boundary_names,
            "interior": self.problem.interior_names,
        }[kind]
        j = tuple(names).index(name)
        return np.array([i for i, lab in enumerate(self._labels) if lab[:2] == (kind, j)], int)

    def g_bounds(self, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The constraint bounds ``(lbg, ubg)`` of a solve with ``params`` (the built
        bounds, with the rows ``lifted_rows(params)`` unbounded)."""
        if self._lifted_rows is None:
            return self._lbg, self._ubg
        rows = self._lifted_rows(np.asarray(params, dtype=float).ravel())
        if len(rows) == 0:
            return self._lbg, self._ubg
        lbg, ubg = self._lbg.copy(), self._ubg.copy()
        lbg[rows], ubg[rows] = -np.inf, np.inf
        return lbg, ubg

    @property
    def point_function(self) -> ca.Function:
        """The per-point model ``(x, u, v, p) -> (xdot, [c], [L])`` (compiled with JIT when
        the options say so), for re-flying plans at the same cost per evaluation."""
        return self._point

    @property
    def interior_node(self) -> int:
        """Index of the mesh node of the problem's interior constraint (the node nearest
        ``interior_fraction * tf``)."""
        frac = np.concatenate([[0.0], np.cumsum(self.transcription.mesh)])
        return int(np.argmin(np.abs(frac - float(self.problem.interior_fraction))))

    # ------------------------------------------------------------------------------------
    def _sym(self, name: str, n: int, m: int = 1):
        return (ca.MX if self.options.symbolic == "MX" else ca.SX).sym(name, n, m)

    def _point_function(self, jit: JitFunctions) -> ca.Function:
        """Dynamics, path constraints and running costs of one point, in one SX function.

        Evaluated exactly once at every mesh point (nodes and interior points), so shared
        subexpressions of the three (the aerodynamics, typically) are computed once
        (common-subexpression elimination), and with ``SolverOptions.jit`` the whole
        per-point model is compiled to C (cached on disk by a hash of its code).
        """
        pr = self.problem
        x = ca.SX.sym("x", pr.n_x)
        u = ca.SX.sym("u", pr.n_u)
        v = ca.SX.sym("v", pr.n_v)
        p = ca.SX.sym("p", pr.n_p)
        outs = [pr.dynamics(x, u, p)]
        names = ["xdot"]
        if pr.path is not None:
            outs.append(pr.path(x, u, v, p))
            names.append("c")
        integrands = ([pr.lagrange] if pr.lagrange is not None else []) + list(
            self._integrand_fns.values()
        )
        if integrands:
            outs.append(ca.vertcat(*[fn(x, u, v, p) for fn in integrands]))
            names.append("L")
        sizes = [int(o.size1()) for o in outs]
        flat = ca.cse(ca.vertcat(*outs)) if hasattr(ca, "cse") else ca.vertcat(*outs)
        self._point_model = PointModel(x, u, v, p, flat)
        parts = ca.vertsplit(flat, np.cumsum([0, *sizes]).tolist())
        opts = self.options.jit_function_options()
        return jit.function("point", [x, u, v, p], parts, ["x", "u", "v", "p"], names, opts)

    def _build(self, jit: JitFunctions) -> None:
        pr, tr = self.problem, self.transcription
        N = tr.n_intervals
        nx, nu, nv, n_p = pr.n_x, pr.n_u, pr.n_v, pr.n_p
        ni = tr.n_interior_states
        xs = np.asarray(pr.x_scale, dtype=float)
        us = np.asarray(pr.u_scale, dtype=float)
        vs = np.asarray(pr.v_scale, dtype=float)

        Xz = self._sym("X", nx, N + 1)
        Uz = self._sym("U", nu, N + 1)
        XIz = self._sym("XI", nx, N * ni)
        Vz = self._sym("V", nv)
        P = self._sym("p", n_p)
        X = ca.diag(ca.DM(xs)) @ Xz
        U = ca.diag(ca.DM(us)) @ Uz
        XI = ca.diag(ca.DM(xs)) @ XIz if ni else XIz
        V = Vz * ca.DM(vs) if nv else Vz

        if pr.free_final_time:
            tf = V[pr.static_names.index(pr.tf)]
        else:
            tf = float(pr.tf)
        mesh = tr.mesh
        t_frac_nodes = np.concatenate([[0.0], np.cumsum(mesh)])
        t_frac_nodes[-1] = 1.0
        tau = np.asarray(tr.tau, dtype=float)

        # All points: the N+1 nodes, then the N*ni interior points (interval-major).
        if ni:
            # interior controls interpolate linearly (interval-major columns: the rows of
            # the stacked per-fraction blocks, reshaped); one operation per fraction, not
            # per interval (the same values as U_k + t (U_k+1 - U_k) column by column)
            U0, dU = U[:, :N], U[:, 1:] - U[:, :N]
            UI = ca.reshape(ca.vertcat(*[U0 + t * dU for t in tau]), nu, N * ni)
            XP, UP = ca.horzcat(X, XI), ca.horzcat(U, UI)
            frac_inner = (t_frac_nodes[:-1, None] + mesh[:, None] * tau[None, :]).ravel()
        else:
            XP, UP = X, U
            frac_inner = np.zeros(0)
        M = N + 1 + N * ni
        point = self._point_function(jit)
        self._point = point
        self._c_frac = np.concatenate([t_frac_nodes, frac_inner])
        res = point.map(M)(XP, UP, ca.repmat(V, 1, M), ca.repmat(P, 1, M))
        out = dict(zip(point.name_out(), res, strict=True))
        variables = (X, U, XI, V, P, tf)
        J, g, integrals, lbg, ubg, labels = assemble_nlp(pr, tr, self.interior_node, variables, out)
        if pr.lagrange is not None:
            # The same objective from the running cost alone: IPOPT evaluates f (and its
            # gradient) at every trial point, and through the mapped point model each
            # evaluation would compute the dynamics and path constraints too.
            cost = pr.lagrange.map(M)(XP, UP, ca.repmat(V, 1, M), ca.repmat(P, 1, M))
            J = assemble_nlp(pr, tr, self.interior_node, variables, {**out, "L": cost})[0]
        z = ca.vertcat(ca.vec(Xz), ca.vec(Uz), ca.vec(XIz), Vz)
        self._structured = None
        fatrop = self.options.nlp == "fatrop"
        if self.options.structured_derivatives and self.options.symbolic == "MX" and not fatrop:
            offsets = np.cumsum([0, *(point.size1_out(i) for i in range(point.n_out()))])

            def outer(Fs: ca.MX) -> tuple[ca.MX, ca.MX]:  # the NLP from given point outputs
                rows = dict(zip(point.name_out(), ca.vertsplit(Fs, offsets.tolist()), strict=True))
                Jo, go, *_ = assemble_nlp(pr, tr, self.interior_node, variables, rows)
                return Jo / pr.objective_scale, go

            W = ca.vertcat(XP, UP, ca.repmat(V, 1, M))
            opts = self.options.jit_function_options(0)
            self._structured = build_structured_derivatives(
                self._point_model, z, P, W, outer, opts, jit.function
            )
        self._nlp = {"x": z, "p": P, "f": J / pr.objective_scale, "g": g}
        self._lbg = np.concatenate(lbg)
        self._ubg = np.concatenate(ubg)
        self._labels = labels
        self.stage = None
        if fatrop or self._stage_layout:
            equality = self._lbg == self._ubg
            self.stage = StageNLP(
                pr,
                tr,
                point,
                self.interior_node,
                labels,
                equality,
                self.options,
                self._point_model,
                jit.function,
                fatrop=fatrop,
            )
        self._points_fn = ca.Function("points", [z, P], [XP, UP, tf])
        self._g_fn = ca.Function("g", [z, P], [g])
        self._integrals_fn = ca.Function(
            "integrals", [z, P], [ca.vertcat(*integrals) if integrals else ca.DM.zeros(0, 1)]
        )
        self.n_z = int(z.size1())
        self.n_g = int(g.size1())
        self._sizes = (nx * (N + 1), nu * (N + 1), nx * N * ni, nv)

        # Variable bounds (scaled).
        xlb, xub = pr.x_bounds.lower / xs, pr.x_bounds.upper / xs
        ulb, uub = pr.u_bounds.lower / us, pr.u_bounds.upper / us
        parts_lb = [np.tile(xlb, N + 1), np.tile(ulb, N + 1), np.tile(xlb, N * ni)]
        parts_ub = [np.tile(xub, N + 1), np.tile(uub, N + 1), np.tile(xub, N * ni)]
        if nv:
            parts_lb.append(pr.v_bounds.lower / vs)
            parts_ub.append(pr.v_bounds.upper / vs)
        self._lbz = np.concatenate(parts_lb)
        self._ubz = np.concatenate(parts_ub)

    # ------------------------------------------------------------------------------------
    def _unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        pr, N = self.problem, self.transcription.n_intervals
        a, b, c, _ = self._sizes
        X = z[:a].reshape(N + 1, pr.n_x) * pr.x_scale
        U = z[a : a + b].reshape(N + 1, pr.n_u) * pr.u_scale
        XI = z[a + b : a + b + c].reshape(-1, pr.n_x) * pr.x_scale
        V = z[a + b + c :] * pr.v_scale
        return X, U, XI, V

    def pack_guess(self, guess: Guess, tf_guess: float | None = None) -> np.ndarray:
        """Scaled decision vector from a time-series guess."""
        pr, tr = self.problem, self.transcription
        ni = tr.n_interior_states
        v = np.asarray(guess.v, dtype=float).ravel()
        if v.size != pr.n_v:
            raise ValueError(f"guess.v has {v.size} entries, expected {pr.n_v}")
        if pr.free_final_time:
            tf = float(v[pr.static_names.index(pr.tf)]) if tf_guess is None else tf_guess
        else:
            tf = float(pr.tf)
        t_nodes = tf * np.concatenate([[0.0], np.cumsum(tr.mesh)])
        xn, un = guess.at(t_nodes)
        parts = [(xn / pr.x_scale).ravel(), (un / pr.u_scale).ravel()]
        if ni:
            tau = np.asarray(tr.tau, dtype=float)
            t_in = (t_nodes[:-1, None] + np.outer(tf * tr.mesh, np.ones(ni)) * tau).ravel()
            xi, _ = guess.at(t_in)
            parts.append((xi / pr.x_scale).ravel())
        parts.append(v / pr.v_scale)
        return np.clip(np.concatenate(parts), self._lbz, self._ubz)

    def solve(
        self,
        params: np.ndarray,
        guess: Guess | NLPResult,
        warm_start: bool = True,
        warm_barrier: tuple[float, str] | None = None,
        max_iter: int | None = None,
    ) -> NLPResult:
        """Solve for the parameter vector ``params``.

        Parameters
        ----------
        params
            NLP parameters, shape (n_p,).
        guess
            A :class:`Guess`, or a previous :class:`NLPResult` (primal start; with
            ``warm_start`` also its multipliers and IPOPT's warm-start settings).
        warm_start
            Use the multipliers of a previous result (FATROP takes none: its barrier
            starts at ``mu_init`` of ``warm_barrier`` instead).
        warm_barrier
            ``(mu_init, mu_strategy)`` of this warm solve; default the options'
            ``(warm_mu_init, warm_mu_strategy)``.  One solver instance is kept per setting.
        max_iter
            The iteration limit of a start from a previous result (default the
            options'; a :class:`Guess` keeps theirs): a continuation gives up on it.
        """
        p = np.asarray(params, dtype=float).ravel()
        if p.size != self.problem.n_p:
            raise ValueError(f"params has {p.size} entries, expected {self.problem.n_p}")
        self._use_compiled()
        args: dict[str, Any] = {"p": p, "lbx": self._lbz, "ubx": self._ubz}
        args["lbg"], args["ubg"] = self.g_bounds(p)
        if isinstance(guess, NLPResult) and guess.z.size != self.n_z:
            raise ValueError("previous result comes from an NLP of another size")
        if self.options.nlp == "fatrop":
            return self._solve_stage(args, guess, warm_start, warm_barrier, max_iter)
        if isinstance(guess, NLPResult):
            args["x0"] = guess.z
            if warm_start:
                args["lam_x0"], args["lam_g0"] = guess.lam_x, guess.lam_g
                mu = warm_barrier or (self.options.warm_mu_init, self.options.warm_mu_strategy)
                key = (*mu, int(max_iter or self.options.max_iter))
                if key not in self._solver_warm:
                    opts = replace(
                        self.options, warm_mu_init=key[0], warm_mu_strategy=key[1], max_iter=key[2]
                    )
                    self._solver_warm[key] = ca.nlpsol(
                        "warm", "ipopt", self._nlp, self._ipopt_options(True, opts)
                    )
                solver = self._solver_warm[key]
            else:
                solver = self._primal_start_solver(max_iter)
        else:
            args["x0"] = self.pack_guess(guess)
            solver = self._solver_cold
        t0 = time.perf_counter()
        try:
            sol = solver(**args)
            stats = solver.stats()
        except RuntimeError as exc:  # NaN in the model, evaluation errors
            return self._failed(p, args["x0"], f"Error: {exc}".splitlines()[0], t0)
        wall = time.perf_counter() - t0
        return self._result(sol, stats, p, wall)

    def _solve_stage(
        self,
        args: dict[str, Any],
        guess: Guess | NLPResult,
        warm_start: bool,
        warm_barrier: tuple[float, str] | None,
        max_iter: int | None,
    ) -> NLPResult:
        """:meth:`solve` by FATROP on the stage layout: from a previous result a primal
        start (FATROP takes no multipliers) with the warm barrier start ``mu_init``."""
        mu, limit = None, None
        if isinstance(guess, NLPResult):
            args["x0"] = guess.z
            limit = max_iter
            if warm_start:
                mu = (warm_barrier or (self.options.warm_mu_init,))[0]
        else:
            args["x0"] = self.pack_guess(guess)
        t0 = time.perf_counter()
        try:
            sol, stats = self.stage.solve(args, limit, mu)
        except RuntimeError as exc:  # NaN in the model, evaluation errors
            return self._failed(args["p"], args["x0"], f"Error: {exc}".splitlines()[0], t0)
        return self._result(sol, stats, args["p"], time.perf_counter() - t0)

    def solve_sqp(
        self,
        params: np.ndarray,
        guess: NLPResult,
        iterations: int = 1,
        qpsol: str = "qrqp",
        qpsol_options: dict[str, Any] | None = None,
        stage: bool | None = None,
    ) -> NLPResult:
        """``iterations`` steps of CasADi's ``sqpmethod`` from the primal-dual point
        ``guess`` (a real-time iteration for ``iterations = 1``): each step one QP of the
        exact-Hessian Lagrangian (regularized to convexity) solved by ``qpsol``
        (``qrqp``, ``qpoases``, ``osqp``, ...), with no line search.  The result's status
        is the SQP's (``"Maximum_Iterations_Exceeded"`` after the steps unless it
        converged); its ``max_violation`` says how good the point is.  One solver is kept
        per ``(qpsol, iterations, qpsol_options)``.  On the NMPC's NLP qrqp returned the
        start unchanged (its QP failed silently) and qpOASES took far longer a step than
        OSQP.  ``stage``:
        solve in the stage layout (``stage_layout=True``; ``None``: for the QP solvers
        that read stage by stage, :data:`STAGE_QP_SOLVERS`), start, solution and
        multipliers in this NLP's layout; the layouts regularize the Hessian differently."""
        p = np.asarray(params, dtype=float).ravel()
        if p.size != self.problem.n_p:
            raise ValueError(f"params has {p.size} entries, expected {self.problem.n_p}")
        if not isinstance(guess, NLPResult) or guess.z.size != self.n_z:
            raise ValueError("solve_sqp needs a previous result of this NLP as its start")
        self._use_compiled()
        args: dict[str, Any] = {"p": p, "lbx": self._lbz, "ubx": self._ubz}
        lbg, ubg = self.g_bounds(p)
        args.update(lbg=lbg, ubg=ubg, x0=guess.z)
        args.update(lam_x0=guess.lam_x, lam_g0=guess.lam_g)
        if stage is None:
            stage = qpsol in STAGE_QP_SOLVERS
        if stage:  # structure-exploiting solvers read the QP stage by stage
            if self.stage is None:
                raise ValueError(
                    f"qpsol {qpsol!r} solves the NLP in its stage layout: build it with "
                    "CollocationNLP(..., stage_layout=True) or SolverOptions(nlp='fatrop')"
                )
            t0 = time.perf_counter()
            try:
                sol, stats = self.stage.solve_sqp(args, qpsol, iterations, qpsol_options)
            except RuntimeError as exc:
                return self._failed(p, args["x0"], f"Error: {exc}".splitlines()[0], t0)
            return self._result(sol, stats, p, time.perf_counter() - t0)
        key = sqpmethod_key(qpsol, iterations, qpsol_options)
        solver = self._solver_sqp.get(key)
        if solver is None:
            opts = sqpmethod_options(qpsol, iterations, qpsol_options)
            solver = self._solver_sqp[key] = ca.nlpsol("sqp", "sqpmethod", self._nlp, opts)
        t0 = time.perf_counter()
        try:
            sol = solver(**args)
            stats = solver.stats()
        except RuntimeError as exc:
            return self._failed(p, args["x0"], f"Error: {exc}".splitlines()[0], t0)
        return self._result(sol, stats, p, time.perf_counter() - t0)

    def result_of(
        self, z: np.ndarray, params: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray, status: str
    ) -> NLPResult:
        """The :class:`NLPResult` of a stored solution ``z`` (scaled decision vector) for
        ``params``, without solving (its constraint violations recomputed)."""
        p = np.asarray(params, dtype=float).ravel()
        sol = {"x": ca.DM(z), "lam_x": ca.DM(lam_x), "lam_g": ca.DM(lam_g), "f": ca.DM(np.nan)}
        return self._result(sol, {"return_status": status, "iter_count": 0}, p, 0.0)

    def _failed(self, p: np.ndarray, w0: np.ndarray, status: str, t0: float) -> NLPResult:
        fake = {
            "x": ca.DM(w0),
            "lam_x": ca.DM.zeros(self.n_z),
            "lam_g": ca.DM.zeros(self.n_g),
            "f": ca.DM(np.nan),
        }
        stats = {"return_status": status, "success": False, "iter_count": 0}
        return self._result(fake, stats, p, time.perf_counter() - t0)

    def _result(self, sol: dict, stats: dict, p: np.ndarray, wall: float) -> NLPResult:
        z = np.asarray(sol["x"]).ravel()
        X, U, _, V = self._unpack(z)
        CX, CU, tf = self._points_fn(z, p)
        tf = float(tf)
        g = np.asarray(self._g_fn(z, p)).ravel()
        lbg, ubg = self.g_bounds(p)
        viol = np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0)
        viol = np.where(np.isfinite(viol), viol, np.inf)
        t_nodes = tf * np.concatenate([[0.0], np.cumsum(self.transcription.mesh)])
        t_points = tf * self._c_frac
        order = np.argsort(-viol)[:10]
        named = tuple(
            self._violation(int(i), float(viol[i]), t_nodes, t_points) for i in order if viol[i] > 0
        )
        status = str(stats.get("return_status", "unknown"))
        by_time = np.argsort(self._c_frac, kind="stable")
        return NLPResult(
            status=status,
            success=status in _SUCCESS,
            iterations=int(stats.get("iter_count", 0)),
            solve_s=float(stats.get("t_wall_total", wall)) if "t_wall_total" in stats else wall,
            objective=float(np.asarray(sol["f"]).ravel()[0]) * self.problem.objective_scale,
            t_nodes=t_nodes,
            x_nodes=X,
            u_nodes=U,
            v=V,
            t_points=t_points[by_time],
            x_points=np.asarray(CX).T[by_time],
            u_points=np.asarray(CU).T[by_time],
            max_violation=float(viol.max()) if viol.size else 0.0,
            violations=named,
            z=z,
            lam_x=np.asarray(sol["lam_x"]).ravel(),
            lam_g=np.asarray(sol["lam_g"]).ravel(),
            params=p,
            profile=SolveProfile.from_stats(stats),
            integrals=dict(
                zip(
                    self._integrand_fns,
                    np.asarray(self._integrals_fn(z, p)).ravel().tolist(),
                    strict=True,
                )
            ),
        )

    def _violation(self, i: int, value: float, t_nodes, t_points) -> Violation:
        kind, j, k = self._labels[i]
        pr = self.problem
        if kind == "defect":
            return Violation(f"defect {pr.state_names[j]}", value, float(t_nodes[k]))
        if kind == "path":
            return Violation(f"path {pr.path_names[j]}", value, float(t_points[k]))
        if kind == "interior":
            return Violation(f"interior {pr.interior_names[j]}", value, float(t_nodes[k]))
        return Violation(f"boundary {pr.boundary_names[j]}", value, None)
