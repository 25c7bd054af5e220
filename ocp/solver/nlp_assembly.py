"""The collocation NLP's objective and constraints from the point outputs: defects,
path constraints, boundary and interior conditions, quadratures (``ocp.solver.nlp``
builds it once with the mapped model and, for its assembled derivatives, once with the
point outputs as symbols; ``ocp.solver.stage_layout`` builds it from the variables of
its stages, :class:`Staged`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ocp.solver.collocation import Transcription
from ocp.solver.problem import OptimalControlProblem

__all__ = ["Staged", "assemble_nlp"]


@dataclass(frozen=True)
class Staged:
    """What the stage layout (``ocp.solver.stage_layout``) changes in the assembly: every
    row is built from the variables of one stage.

    Attributes
    ----------
    x_end, f_end
        State and state derivative at the end of each interval, (n_x, N): the stage's
        copy of the next node's state, not that node's own (the defects use these).
    final_rows
        Boundary rows built with the final stage's static variables (the others with the
        first stage's), (n_b,) bool.

    With it, ``V`` of the variables holds one column per node (n_v, N + 1: the statics of
    that node's stage), and a free final time is the row (1, N + 1) of those stages' ``tf``.
    """

    x_end: Any
    f_end: Any
    final_rows: Any


def assemble_nlp(
    pr: OptimalControlProblem,
    tr: Transcription,
    interior_node: int,
    variables: tuple[Any, ...],
    out: dict[str, Any],
    staged: Staged | None = None,
) -> tuple[Any, ca.MX, list, list, list, list]:
    """Objective, constraints (with their bounds and labels) and integrals of the NLP.

    ``variables`` are ``(X, U, XI, V, P, tf)`` (unscaled MX: node states and controls,
    interior states, statics, parameters, final time), ``out`` the point outputs (name ->
    ``n_out x M`` matrix: the mapped model, or symbols for ``ocp.solver.structured``);
    ``staged``: the stage layout's variables (:class:`Staged`; the rows come in the same
    order either way).  Returns ``(J, g, integrals, lbg, ubg, labels)``.
    """
    X, U, XI, V, P, tf = variables
    N, nx, ni = tr.n_intervals, pr.n_x, tr.n_interior_states
    xs = np.asarray(pr.x_scale, dtype=float)
    mesh = tr.mesh
    M = N + 1 + N * ni
    F = out["xdot"]
    FN, FI = F[:, : N + 1], F[:, N + 1 :]

    # interval lengths, s (symbolic for a free final time)
    if not pr.free_final_time:
        h_row = ca.DM(tf * mesh[None, :])
    elif staged is None:
        h_row = tf * ca.DM(mesh[None, :])
    else:
        h_row = tf[:, :N] * ca.DM(mesh[None, :])
    ends = None if staged is None else (staged.x_end, staged.f_end)
    D = tr.all_defects(X, XI, FN, FI, h_row, ends)  # (blocks * n_x, N), column k interval k
    n_blocks = D.size1() // nx
    D = D / ca.repmat(ca.DM(np.tile(xs, n_blocks)), 1, N)
    defects = [ca.vec(D)]  # interval-major: interval k's blocks, then k + 1's
    labels = [("defect", j, k) for k in range(N) for _ in range(n_blocks) for j in range(nx)]

    g_parts = [ca.vertcat(*defects)]
    lbg = [np.zeros(g_parts[0].size1())]
    ubg = [np.zeros(g_parts[0].size1())]
    if pr.path is not None:
        C = out["c"]
        nc = C.shape[0]
        g_parts.append(ca.vec(C))
        lbg.append(np.tile(pr.path_bounds.lower, M))
        ubg.append(np.tile(pr.path_bounds.upper, M))
        labels.extend(("path", j, m) for m in range(M) for j in range(nc))
    if pr.boundary is not None:
        ends_xu = (X[:, 0], X[:, N], U[:, 0], U[:, N])
        if staged is None:
            B = pr.boundary(*ends_xu, V, P)
        else:  # each row with the statics of its stage (the first or the last)
            B0, BN = pr.boundary(*ends_xu, V[:, 0], P), pr.boundary(*ends_xu, V[:, N], P)
            B = ca.vertcat(*(BN[i] if f else B0[i] for i, f in enumerate(staged.final_rows)))
        g_parts.append(B)
        lbg.append(pr.boundary_bounds.lower)
        ubg.append(pr.boundary_bounds.upper)
        labels.extend(("boundary", j, -1) for j in range(B.size1()))
    if pr.interior is not None:
        k_gate = interior_node
        C_gate = pr.interior(X[:, k_gate], V if staged is None else V[:, k_gate], P)
        g_parts.append(C_gate)
        lbg.append(pr.interior_bounds.lower)
        ubg.append(pr.interior_bounds.upper)
        labels.extend(("interior", j, k_gate) for j in range(C_gate.size1()))

    # Quadrature weights of every point (fractions of tf): node k collects the
    # start weight of interval k and the end weight of interval k-1.
    q = np.asarray(tr.quadrature, dtype=float)
    w_nodes = np.zeros(N + 1)
    w_nodes[:-1] += q[0] * mesh
    w_nodes[1:] += q[-1] * mesh
    w_inner = (mesh[:, None] * q[None, 1:-1]).ravel() if ni else np.zeros(0)
    weights = ca.DM(np.concatenate([w_nodes, w_inner]))
    J = 0.0
    integrals = []
    if "L" in out:
        if staged is not None and pr.free_final_time:  # each point with its stage's tf
            tf_points = ca.horzcat(tf, ca.reshape(ca.repmat(tf[:, :N], ni, 1), 1, N * ni))
            Q = ca.mtimes(out["L"] * ca.repmat(tf_points, out["L"].size1(), 1), weights)
        else:
            Q = tf * ca.mtimes(out["L"], weights)
        if pr.lagrange is not None:
            J = J + Q[0]
            integrals = [Q[i] for i in range(1, Q.size1())]
        else:
            integrals = [Q[i] for i in range(Q.size1())]
    if pr.mayer is not None:
        J = J + pr.mayer(X[:, 0], X[:, N], V if staged is None else V[:, N], P)

    return J, ca.vertcat(*g_parts), integrals, lbg, ubg, labels
