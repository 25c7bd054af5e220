"""The collocation NLP ordered stage by stage, the layout FATROP's structure detection
accepts, and the maps between it and the NLP's own layout (``ocp.solver.nlp``).

FATROP (``nlpsol(..., "fatrop", ..., {"structure_detection": "auto"})``) solves an optimal
control problem by a Riccati recursion over its stages.  CasADi's interface finds the
stages in the sparsity of the constraint Jacobian: the decision vector ordered
``s_0, q_0, s_1, q_1, ..., s_N`` (stage states and controls), the rows grouped by stage,
each group opening with the gap rows ``s_{k+1} - F(s_k, q_k) = 0`` (``s_{k+1}`` with
coefficient 1), and every other row of stage ``k`` depending on ``s_k`` and ``q_k`` only;
the Lagrangian Hessian must be block-diagonal over the stages.  The collocation NLP gets
there with copies::

    s_k = [x_k, u_k, v_k]                 node state and control, the static variables
    q_k = [u_{k+1}', XI_k, x_{k+1}']      copy of the next control, interior states,
                                          copy of the next state (k < N)
    gap rows of stage k:  s_{k+1} = [x_{k+1}', u_{k+1}', v_k]

An interval's defects and interior controls use the copies, the static variables
(``a_max``, a free ``tf``, a free design) are constant states ``v_{k+1} = v_k``, and each
stage evaluates the point model once more, at its end copy ``(x_{k+1}', u_{k+1}', v_k)``,
for the state derivative there (the end node's path rows and running cost stay with
stage ``k + 1``).  Rows of stage ``k``: its interval's defects, the path rows at node
``k`` and at the interval's interior points, the interior condition when its node is
``k``; the boundary rows on the initial state or control at stage 0, the others (final
state, statics only) at stage ``N`` (:func:`final_boundary_rows`).

Every stage variable is a copy of one variable of the NLP's own vector ``z``
(``w = z[w_from_z]``) and every row but the gaps is one of its rows, so a solution maps
back without loss: ``z = w[z_from_w]`` (the originals, not the copies), the constraint
multipliers row by row, the bound multipliers summed over the copies of a variable.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.solver.problem import OptimalControlProblem

__all__ = ["StageLayout", "StageError", "final_boundary_rows", "row_stages"]


class StageError(ValueError):
    """A problem the stage layout cannot hold (a row or cost coupling both ends)."""


def _rows_on(fn: ca.Function, inputs: tuple[int, ...]) -> np.ndarray:
    """Which output rows of ``fn`` depend structurally on any of ``inputs``, (n_out,)."""
    n = int(fn.size1_out(0))
    dep = np.zeros(n, bool)
    for i in inputs:
        sp = fn.sparsity_jac(i, 0)
        rows = np.asarray(sp.get_triplet()[0], int)
        dep[rows] = True
    return dep


def final_boundary_rows(pr: OptimalControlProblem) -> np.ndarray:
    """The boundary rows that belong to the final stage, (n_b,) bool: every row that does
    not involve the initial state or control.  :class:`StageError` when a row involves
    both ends, or when the end-point cost couples the initial state with the final state
    or the statics in its Hessian (FATROP would drop that block)."""
    if pr.mayer is not None:
        x0, xf = ca.SX.sym("x0", pr.n_x), ca.SX.sym("xf", pr.n_x)
        v, p = ca.SX.sym("v", pr.n_v), ca.SX.sym("p", pr.n_p)
        H = ca.hessian(pr.mayer(x0, xf, v, p), ca.vertcat(x0, xf, v))[0]
        if H[: pr.n_x, pr.n_x :].nnz() > 0:
            raise StageError(
                "the end-point cost couples the initial state with the final state or the "
                "static variables; the stage layout (FATROP) cannot hold it"
            )
    if pr.boundary is None:
        return np.zeros(0, bool)
    initial = _rows_on(pr.boundary, (0, 2))
    final = _rows_on(pr.boundary, (1, 3))
    both = np.nonzero(initial & final)[0]
    if both.size:
        raise StageError(
            f"boundary row {pr.boundary_names[int(both[0])]!r} couples the initial and final "
            "states; the stage layout (FATROP) cannot hold it"
        )
    return ~initial


def row_stages(
    labels: list[tuple[str, int, int]],
    n_intervals: int,
    n_interior: int,
    final_rows: np.ndarray,
) -> np.ndarray:
    """The stage of every row of the NLP, from its labels (``ocp.solver.nlp_assembly``:
    ``(kind, j, k)``): a defect that of its interval, a path row that of its point's node
    or interval, the interior condition that of its node, a boundary row 0 or N."""
    N, ni = n_intervals, n_interior
    out = np.empty(len(labels), int)
    b = 0
    for i, (kind, _, k) in enumerate(labels):
        if kind == "boundary":
            out[i] = N if final_rows[b] else 0
            b += 1
        elif kind == "path" and k > N:
            out[i] = (k - N - 1) // ni
        else:  # defect (interval k), path at node k, interior condition at node k
            out[i] = k
    return out


@dataclass(frozen=True)
class StageLayout:
    """Index maps between the NLP's vector ``z`` (``ocp.solver.nlp``: node states, node
    controls, interior states, statics) and the stage vector ``w``, and between its rows
    and the stage rows.

    Attributes
    ----------
    shape
        ``(N, n_x, n_u, n_v, n_interior)``: intervals, sizes, interior states per interval.
    w_from_z
        ``w = z[w_from_z]``, (n_w,).
    z_from_w
        ``z = w[z_from_w]``, (n_z,): the positions of the originals (``s_k``; ``v`` of
        stage 0; the interior states).
    g_from
        The rows of the stage constraint vector: ``i >= 0`` the NLP's row ``i``, ``-1 - j``
        gap row ``j``, (n_gap + n_g,).
    gap_next, gap_copy
        Gap row ``j`` is ``w[gap_next[j]] - w[gap_copy[j]]``, (n_gap,).
    positions
        Positions in ``w`` of the blocks, name -> int array (rows x columns): ``"x"``,
        ``"u"``, ``"v"`` (N + 1 columns), ``"u_next"``, ``"x_end"`` (N), ``"xi"`` (N n_i).
    """

    shape: tuple[int, int, int, int, int]
    w_from_z: np.ndarray
    z_from_w: np.ndarray
    g_from: np.ndarray
    gap_next: np.ndarray
    gap_copy: np.ndarray
    positions: dict[str, np.ndarray]

    @classmethod
    def build(cls, shape: tuple[int, int, int, int, int], stages: np.ndarray) -> StageLayout:
        """The layout of an NLP of ``shape`` whose rows lie in ``stages`` (:func:`row_stages`)."""
        N, nx, nu, nv, ni = shape
        oU, oXI = nx * (N + 1), (nx + nu) * (N + 1)
        oV = oXI + nx * N * ni
        ns, nq = nx + nu + nv, nu + nx * ni + nx
        ar = np.arange
        w_from_z, original = [], []
        pos: dict[str, list[np.ndarray]] = {k: [] for k in ("x", "u", "v", "u_next", "xi", "x_end")}
        at = 0
        for k in range(N + 1):
            blocks = [("x", k * nx + ar(nx)), ("u", oU + k * nu + ar(nu)), ("v", oV + ar(nv))]
            if k < N:
                blocks += [
                    ("u_next", oU + (k + 1) * nu + ar(nu)),
                    ("xi", oXI + k * ni * nx + ar(ni * nx)),
                    ("x_end", (k + 1) * nx + ar(nx)),
                ]
            for name, idx in blocks:
                here = at + ar(idx.size)
                pos[name].append(here)
                w_from_z.append(idx)
                if name in ("x", "u", "xi") or (name == "v" and k == 0):
                    original.append((idx, here))
                at += idx.size
        assert at == (N + 1) * ns + N * nq
        n_z = oV + nv
        z_from_w = np.full(n_z, -1, int)
        for idx, here in original:
            z_from_w[idx] = here
        assert np.all(z_from_w >= 0)
        cols = {"x": nx, "u": nu, "v": nv, "u_next": nu, "xi": nx, "x_end": nx}
        positions = {}
        for name, p in pos.items():
            flat, c = np.concatenate(p), cols[name]
            positions[name] = flat.reshape(flat.size // c if c else len(p), c).T
        # gap rows of stage k: s_{k+1} = [x_end_k, u_next_k, v_k]
        nxt = np.vstack([positions["x"][:, 1:], positions["u"][:, 1:], positions["v"][:, 1:]])
        cpy = np.vstack([positions["x_end"], positions["u_next"], positions["v"][:, :N]])
        n_gap = N * ns
        g_from = []
        for k in range(N + 1):
            if k < N:
                g_from.append(-1 - (k * ns + ar(ns)))
            g_from.append(np.nonzero(stages == k)[0])
        g_from_a = np.concatenate(g_from)
        assert g_from_a.size == n_gap + stages.size
        return cls(
            shape=shape,
            w_from_z=np.concatenate(w_from_z),
            z_from_w=z_from_w,
            g_from=g_from_a,
            gap_next=nxt.T.ravel(),
            gap_copy=cpy.T.ravel(),
            positions=positions,
        )

    @property
    def n_w(self) -> int:
        """Length of the stage vector."""
        return int(self.w_from_z.size)

    def block(self, w, name: str):
        """The block ``name`` of the (symbolic) stage vector ``w`` as a matrix
        (``positions[name]``'s shape: one column per node, interval or interior point)."""
        idx = self.positions[name]
        if idx.size == 0:
            return type(w)(idx.shape[0], idx.shape[1])
        return ca.reshape(w[idx.T.ravel().tolist()], idx.shape[0], idx.shape[1])

    def constraints(self, w, g):
        """The stage constraint vector from ``w`` and the NLP's rows ``g`` (built from the
        stage variables): the gap rows, then each stage's rows."""
        gap = w[self.gap_next.tolist()] - w[self.gap_copy.tolist()]
        n_gap = self.gap_next.size
        every = ca.vertcat(gap, g)
        order = np.where(self.g_from >= 0, self.g_from + n_gap, -1 - self.g_from)
        return every[order.tolist()]

    def rows(self, values: np.ndarray, gap: float) -> np.ndarray:
        """Per-row values of the NLP (bounds, equality flags) in the stage order, ``gap``
        for the gap rows."""
        values = np.asarray(values)
        return np.where(self.g_from >= 0, values[np.maximum(self.g_from, 0)], gap)

    def from_z(self, z: np.ndarray) -> np.ndarray:
        """The stage vector of the NLP's vector ``z`` (every copy equal to its original)."""
        return np.asarray(z, dtype=float)[self.w_from_z]

    def to_z(self, w: np.ndarray) -> np.ndarray:
        """The NLP's vector of a stage vector ``w`` (its originals)."""
        return np.asarray(w, dtype=float).ravel()[self.z_from_w]

    def lam_x_to_z(self, lam_w: np.ndarray) -> np.ndarray:
        """Bound multipliers of the NLP's variables: each the sum over its copies."""
        n_z = self.z_from_w.size
        return np.bincount(self.w_from_z, np.asarray(lam_w, float).ravel(), minlength=n_z)

    def lam_g_to_nlp(self, lam_gs: np.ndarray) -> np.ndarray:
        """Constraint multipliers of the NLP's rows (the gap rows' dropped)."""
        lam = np.asarray(lam_gs, float).ravel()
        keep = self.g_from >= 0
        out = np.zeros(int(keep.sum()))
        out[self.g_from[keep]] = lam[keep]
        return out
