"""The collocation NLP's objective and constraints from the point outputs: defects,
path constraints, boundary and interior conditions, quadratures (``ocp.solver.nlp``
builds it once with the mapped model and, for its assembled derivatives, once with the
point outputs as symbols)."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ocp.solver.collocation import Transcription
from ocp.solver.problem import OptimalControlProblem

__all__ = ["assemble_nlp"]


def assemble_nlp(
    pr: OptimalControlProblem,
    tr: Transcription,
    interior_node: int,
    variables: tuple[Any, ...],
    out: dict[str, Any],
) -> tuple[Any, ca.MX, list, list, list, list]:
    """Objective, constraints (with their bounds and labels) and integrals of the NLP.

    ``variables`` are ``(X, U, XI, V, P, tf)`` (unscaled MX: node states and controls,
    interior states, statics, parameters, final time), ``out`` the point outputs (name ->
    ``n_out x M`` matrix: the mapped model, or symbols for ``ocp.solver.structured``).
    Returns ``(J, g, integrals, lbg, ubg, labels)``.
    """
    X, U, XI, V, P, tf = variables
    N, nx, ni = tr.n_intervals, pr.n_x, tr.n_interior_states
    xs = np.asarray(pr.x_scale, dtype=float)
    mesh = tr.mesh
    M = N + 1 + N * ni
    F = out["xdot"]
    FN, FI = F[:, : N + 1], F[:, N + 1 :]

    # interval lengths, s (symbolic for a free final time)
    h_row = tf * ca.DM(mesh[None, :]) if pr.free_final_time else ca.DM(tf * mesh[None, :])
    D = tr.all_defects(X, XI, FN, FI, h_row)  # (blocks * n_x, N), column k interval k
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
        B = pr.boundary(X[:, 0], X[:, N], U[:, 0], U[:, N], V, P)
        g_parts.append(B)
        lbg.append(pr.boundary_bounds.lower)
        ubg.append(pr.boundary_bounds.upper)
        labels.extend(("boundary", j, -1) for j in range(B.size1()))
    if pr.interior is not None:
        k_gate = interior_node
        C_gate = pr.interior(X[:, k_gate], V, P)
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
        Q = tf * ca.mtimes(out["L"], weights)
        if pr.lagrange is not None:
            J = J + Q[0]
            integrals = [Q[i] for i in range(1, Q.size1())]
        else:
            integrals = [Q[i] for i in range(Q.size1())]
    if pr.mayer is not None:
        J = J + pr.mayer(X[:, 0], X[:, N], V, P)

    return J, ca.vertcat(*g_parts), integrals, lbg, ubg, labels
