"""Constraint Jacobian and Lagrangian Hessian of a collocation NLP assembled from the
per-point model's own derivatives (the chain rule written out), for IPOPT.

A collocation NLP is ``g(z) = G(z, F(W z))``: the per-point model ``F`` (dynamics, path
constraints, running costs) evaluated at the ``M`` mesh points, whose inputs ``w_m =
(x_m, u_m, v)`` are a constant linear map ``A`` of the scaled decision vector ``z``
(scaling, interior-control interpolation), and an outer function ``G`` (defects,
quadratures, boundary and interior conditions) that is cheap.  CasADi's automatic
differentiation of the MX graph colours the whole Jacobian and pushes every colour through
the mapped model (tens of directional derivatives a point); here instead

    dg/dz  = G_z + G_F  BD(J_m) A
    d2L/dz2 = L_zz + L_zF D + (L_zF D)^T + D^T L_FF D + A^T BD(H_m) A,   D = BD(J_m) A

with ``J_m = dF/dw`` and ``H_m = d2(mu_m^T F)/dw2`` at each point (one compiled function
each, mapped over the points), ``mu = dL/dF`` the outer Lagrangian's adjoint of the point
outputs, ``L = sigma f + lambda^T g`` and ``BD`` the block-diagonal matrix of the points'
blocks.  The outer derivatives (``G_z``, ``G_F``, ``L_zz``, ...) are CasADi's AD of the
outer graph, expanded to SX.  Terms that are structurally zero (``L_FF`` for an outer
function linear in ``F``, ``L_zF`` with a fixed final time) and point evaluations the
outer derivatives do not depend on are left out at build time.

Equal to CasADi's own derivatives to rounding (``tests/ocp/solver/test_structured_derivatives.py``);
cheaper calls of both on the landing OCP (the per-call times of the ``MX+JIT`` and
``MX+JITad`` rows in ``docs/results/benchmarks_ocp.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca

__all__ = ["PointModel", "StructuredDerivatives", "build_structured_derivatives"]


@dataclass(frozen=True)
class PointModel:
    """The per-point model in SX: inputs ``x, u, v, p`` and its stacked outputs ``F``
    (``n_F`` rows: dynamics, path constraints, running costs, in that order)."""

    x: ca.SX
    u: ca.SX
    v: ca.SX
    p: ca.SX
    outputs: ca.SX

    @property
    def w(self) -> ca.SX:
        """The differentiated inputs ``(x, u, v)`` (``p`` are NLP parameters)."""
        return ca.vertcat(self.x, self.u, self.v)


@dataclass(frozen=True)
class StructuredDerivatives:
    """``jac_g: (z, p) -> (g, dg/dz)`` and ``hess_lag``, for IPOPT ``(z, p, lam_f, lam_g)
    -> triu(H)`` in the signatures its CasADi interface takes as options, for FATROP
    ``(z, p, lam_f, lam_g) -> (grad_z L, H)`` (the full symmetric ``H``), the functions
    its interface would otherwise derive, handed over through the solver's function
    cache (``nlpsol`` option ``cache``, by their names ``nlp_jac_g`` and ``nlp_hess_l``)."""

    jac_g: ca.Function
    hess_lag: ca.Function
    solver: str = "ipopt"

    def nlpsol_options(self) -> dict[str, Any]:
        if self.solver == "fatrop":
            return {"cache": {"nlp_jac_g": self.jac_g, "nlp_hess_l": self.hess_lag}}
        return {"jac_g": self.jac_g, "hess_lag": self.hess_lag}


def _block_diagonal(blocks: ca.MX, block: ca.Sparsity, count: int) -> ca.MX:
    """The block-diagonal matrix of ``count`` blocks of pattern ``block`` given side by
    side (``blocks``, the mapped function's output): the column-major nonzeros of a
    block-diagonal pattern are exactly those of the blocks' horizontal concatenation.
    The blocks keep their structural zeros (IPOPT's KKT matrix, and so its linear
    solver's fill-in, is then the one of CasADi's own derivatives)."""
    return ca.MX(ca.diagcat(*([block] * count)), blocks.nz[:])


def _depends(fn: ca.Function, arg: str, outputs: list[str]) -> bool:
    """Whether any of ``outputs`` of ``fn`` depends structurally on input ``arg``."""
    i = fn.index_in(arg)
    return any(fn.sparsity_jac(i, fn.index_out(o)).nnz() > 0 for o in outputs)


def build_structured_derivatives(
    point: PointModel,
    z: ca.MX,
    params: ca.MX,
    W: ca.MX,
    outer: Callable[[ca.MX], tuple[ca.MX, ca.MX]],
    function_options: dict[str, Any],
    make_function: Callable[..., ca.Function] | None = None,
    solver: str = "ipopt",
) -> StructuredDerivatives:
    """Assemble the NLP's ``jac_g`` and ``hess_lag``.

    Parameters
    ----------
    point
        The per-point model.
    z, params
        The NLP's decision vector (symbolic, valid Function input) and parameters.
    W
        The points' differentiated inputs ``(x, u, v)`` as columns (``n_w x M``), linear in
        ``z``.
    outer
        ``F -> (f, g)``: the NLP's objective and constraints with the point outputs given
        as the ``n_F x M`` matrix ``F`` (no model evaluations inside).
    function_options
        Options of the compiled point-derivative functions (JIT).
    make_function
        ``(name, inputs, outputs, options) -> Function`` making those functions (default
        ``casadi.Function``; the NLP's :meth:`ocp.solver.jit_cache.JitFunctions.function`).
    solver
        ``"ipopt"`` or ``"fatrop"``: the signature of ``hess_lag``
        (:class:`StructuredDerivatives`).  FATROP's also returns the Lagrangian's gradient,
        ``grad_z L = L_z + A^T vec(J_m^T mu_m)``, the points' parts a by-product of their
        Hessians (one compiled function ``point_hess_grad``).
    """
    if make_function is None:
        make_function = ca.Function

    n_f, n_w = int(point.outputs.size1()), int(point.w.size1())
    M = int(W.size2())
    # A = d vec(W) / dz, constant: the points' inputs are linear in z.
    A_fn = ca.Function("A", [z], [ca.jacobian(ca.vec(W), z)])
    A = ca.sparsify(A_fn(ca.DM.zeros(z.size1())))
    if A_fn.sparsity_jac(0, 0).nnz() > 0:
        raise ValueError("the points' inputs must be linear in z for structured derivatives")
    Pm = ca.repmat(params, 1, M)
    Wsplit = ca.vertsplit(W, [0, point.x.size1(), point.x.size1() + point.u.size1(), n_w])

    gradient = solver == "fatrop"
    mu = ca.SX.sym("mu", n_f)
    jac_pt = ca.jacobian(point.outputs, point.w)
    hess_pt, grad_pt = ca.hessian(ca.dot(mu, point.outputs), point.w)
    args_sx = [point.x, point.u, point.v, point.p]
    fj_pt = make_function("point_fjac", args_sx, [point.outputs, jac_pt], function_options).map(M)
    if gradient:  # the Hessian of mu^T F and its gradient J^T mu, per point
        h_pt = make_function(
            "point_hess_grad", [*args_sx, mu], [hess_pt, grad_pt], function_options
        ).map(M)
    else:
        h_pt = make_function("point_hess", [*args_sx, mu], [hess_pt], function_options).map(M)

    # The outer graph with the point outputs as a symbol, and its derivatives (SX).
    Fs = ca.MX.sym("F", n_f, M)
    f_o, g_o = outer(Fs)
    vF = ca.vec(Fs)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g_o.size1())
    outer_jac = ca.Function(
        "outer_jac",
        [z, Fs, params],
        [g_o, ca.jacobian(g_o, z), ca.jacobian(g_o, vF)],
        ["z", "F", "p"],
        ["g", "G_z", "G_F"],
    ).expand()
    lag = lam_f * f_o + ca.dot(lam_g, g_o)
    y = ca.vertcat(z, vF)
    H_y, grad_y = ca.hessian(lag, y)
    nz = int(z.size1())
    outs = [H_y[:nz, :nz], H_y[:nz, nz:], H_y[nz:, nz:], grad_y[nz:]]
    names = ["L_zz", "L_zF", "L_FF", "mu"]
    if gradient:
        outs.append(grad_y[:nz])
        names.append("L_z")
    outer_hess = ca.Function(
        "outer_hess", [z, Fs, params, lam_f, lam_g], outs, ["z", "F", "p", "lam_f", "lam_g"], names
    ).expand()

    # jac_g(z, p) = (g, G_z + G_F BD(J) A); the outer always needs F for g itself.
    Fv, Jv = fj_pt(*Wsplit, Pm)
    g_v, G_z, G_F = outer_jac(z, Fv, params)
    BJ = _block_diagonal(Jv, jac_pt.sparsity(), M)
    jac = G_z + ca.mtimes(G_F, ca.mtimes(BJ, A))
    jac_g = ca.Function("nlp_jac_g", [z, params], [g_v, jac], ["x", "p"], ["g", "jac_g_x"])

    # hess_lag: skip F and the point Jacobians when the outer terms do not need them.
    needs_F = _depends(outer_hess, "F", ["L_zz", "L_zF", "L_FF", "mu"])
    cross = outer_hess.sparsity_out(1).nnz() > 0 or outer_hess.sparsity_out(2).nnz() > 0
    if cross:
        Fh, Jh = fj_pt(*Wsplit, Pm)
    elif needs_F:  # compiled only when used
        point_f = make_function("point_f", args_sx, [point.outputs], function_options)
        Fh, Jh = point_f.map(M)(*Wsplit, Pm), None
    else:
        Fh, Jh = ca.DM.zeros(n_f, M), None
    L_zz, L_zF, L_FF, mu_v, *L_z = outer_hess(z, Fh, params, lam_f, lam_g)
    Hv, *Gv = h_pt.call([*Wsplit, Pm, ca.reshape(mu_v, n_f, M)])
    H = L_zz + ca.mtimes(A.T, ca.mtimes(_block_diagonal(Hv, hess_pt.sparsity(), M), A))
    if cross:
        D = ca.mtimes(_block_diagonal(Jh, jac_pt.sparsity(), M), A)
        C = ca.mtimes(L_zF, D)
        H = H + C + C.T + ca.mtimes(D.T, ca.mtimes(L_FF, D))
    if gradient:  # grad_z L = L_z + A^T vec(J_m^T mu_m)
        hess_lag = ca.Function(
            "nlp_hess_l",
            [z, params, lam_f, lam_g],
            [L_z[0] + ca.mtimes(A.T, ca.vec(Gv[0])), H],
            ["x", "p", "lam_f", "lam_g"],
            ["grad_gamma_x", "hess_gamma_x_x"],
        )
    else:
        hess_lag = ca.Function(
            "nlp_hess_l",
            [z, params, lam_f, lam_g],
            [ca.triu(H)],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )
    return StructuredDerivatives(jac_g, hess_lag, solver)
