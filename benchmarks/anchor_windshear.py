"""Anchor: the windshear abort-landing problem as one plain CasADi ``nlpsol`` script.

No landing-opt import: the Boeing 727 point-mass model in the Miele windshear (feet,
seconds; Miele et al. 1987, Bulirsch, Montrone, Pesch 1991, Betts 2010), the maximin
objective ``max h_min`` with ``h >= h_min`` at every collocation point, written out here
in SX and transcribed by Radau IIA collocation of degree 3 on the mesh of landing-opt's
benchmark: N = 200 intervals with a node exactly at the end of the power ramp
(``sigma = 3.0875 s``).  The NLP is the one landing-opt builds for the same problem
(``ocp.examples.abort_landing.build_nlp(200, "radau")``), variable by variable and row by
row: time a state (``tdot = 1``), the same scaling, bounds, crude guess (level flight,
``h_min = 500 ft``) and IPOPT settings (tolerances 1e-8, MUMPS, monotone barrier), so its
solve time is an anchor that no project code changes.

    python benchmarks/anchor_windshear.py [--N 200] [--runs 5]

Prints ``h_min`` (ft), IPOPT's status and iterations and the median solve wall time, s.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

import casadi as ca
import numpy as np

# --- constants (feet, seconds, radians) -------------------------------------------------
M, G, RHO, S = 4662.0, 32.172, 2.203e-3, 1560.0
DELTA = math.radians(2.0)
A0, A1, A2 = 4.456e4, -2.398e1, 1.442e-2
B0, B1, B2 = 0.15523333333, 0.1236914764, 2.420265075
C0, C1, C2 = 0.7125, 6.087676573, -9.027717451
ALPHA_STAR, ALPHA_MAX, U_MAX = math.radians(12.0), 0.3002, math.radians(3.0)
BETA0, BETA_DOT = 0.3825, 0.2
SIGMA = (1.0 - BETA0) / BETA_DOT  # end of the power ramp, s
X_INIT = np.array([0.0, 600.0, 239.7, -0.03925, 0.1283, 0.0])  # x, h, V, gamma, alpha, t
GAMMA_F, TF, H_STAR = 0.12969, 40.0, 1000.0
X_SCALE = np.array([1e3, 1e2, 1e2, 0.1, 0.1, 10.0])
U_SCALE, V_SCALE, OBJ_SCALE = 0.05, 100.0, 100.0
X_LO = np.array([-1e4, 0.0, 100.0, -0.6, -ALPHA_MAX, -TF])
X_HI = np.array([2e4, 2e3, 500.0, 0.6, ALPHA_MAX, 2.0 * TF])

# --- Miele windshear: A(x), B(x) and their x-derivatives, C1 joins at 0/500/4100/4600 ft --
WA, WB = 6e-8, -4e-11
WC = -math.log(25.0 / 30.6) * 1e-12


#: IPOPT's options for the anchor (and for any solve that is timed against it).
IPOPT = {
    "max_iter": 1000,
    "tol": 1e-8,
    "constr_viol_tol": 1e-8,
    "print_level": 0,
    "linear_solver": "mumps",
    "sb": "yes",
    "mu_strategy": "monotone",
}


def _wind_de() -> tuple[float, float]:
    """``d, e`` of ``d x^3 + e x^4`` meeting ``-51 exp(-c (x - 2300)^4)`` C1 at 500 ft."""
    v = -51.0 * math.exp(-WC * (500.0 - 2300.0) ** 4)
    dv = v * (-4.0 * WC * (500.0 - 2300.0) ** 3)
    a11, a12, a21, a22 = 500.0**3, 500.0**4, 3 * 500.0**2, 4 * 500.0**3
    det = a11 * a22 - a12 * a21
    return (v * a22 - a12 * dv) / det, (a11 * dv - a21 * v) / det


WD, WE = _wind_de()


def _pieces(x, p0, p1, p2, p3, p4):
    return ca.if_else(
        x <= 0.0,
        p0,
        ca.if_else(x <= 500.0, p1, ca.if_else(x <= 4100.0, p2, ca.if_else(x <= 4600.0, p3, p4))),
    )


def wind(x):
    """``A, dA/dx, B, dB/dx`` at ``x`` (ft): ft/s and 1/s."""
    y, w = 4600.0 - x, x - 2300.0
    z = 0.0 * x
    A = _pieces(
        x, z - 50.0, -50.0 + WA * x**3 + WB * x**4, 0.025 * w, 50.0 - WA * y**3 - WB * y**4, z + 50
    )
    dA = _pieces(x, z, 3 * WA * x**2 + 4 * WB * x**3, z + 0.025, 3 * WA * y**2 + 4 * WB * y**3, z)
    B = _pieces(x, z, WD * x**3 + WE * x**4, -51.0 * ca.exp(-WC * w**4), WD * y**3 + WE * y**4, z)
    dB = _pieces(
        x,
        z,
        3 * WD * x**2 + 4 * WE * x**3,
        204.0 * WC * w**3 * ca.exp(-WC * w**4),
        -(3 * WD * y**2 + 4 * WE * y**3),
        z,
    )
    return A, dA, B, dB


def dynamics() -> ca.Function:
    """``f(x[6], u, k) -> xdot[6]``: states x, h, V, gamma, alpha, t; control alpha_dot."""
    X, u, k = ca.SX.sym("x", 6), ca.SX.sym("u"), ca.SX.sym("k")
    x, h, V, gam, al, t = (X[i] for i in range(6))
    A, dA, B, dB = wind(x)
    wx, wh = k * A, k * h / H_STAR * B
    xd = V * ca.cos(gam) + wx
    hd = V * ca.sin(gam) + wh
    wxd = k * dA * xd
    whd = k / H_STAR * (dB * xd * h + B * hd)
    beta = ca.if_else(t < SIGMA, BETA0 + BETA_DOT * t, 1.0 + 0.0 * t)
    T = beta * (A0 + A1 * V + A2 * V * V)
    q = 0.5 * RHO * S * V * V
    D = q * (B0 + B1 * al + B2 * al * al)
    zs = al - ALPHA_STAR
    L = q * (C0 + C1 * al + C2 * ca.if_else(zs > 0, zs * zs, 0.0 * zs))
    sg, cg = ca.sin(gam), ca.cos(gam)
    Vd = T / M * ca.cos(al + DELTA) - D / M - G * sg - (wxd * cg + whd * sg)
    gd = (T * ca.sin(al + DELTA) + L) / (M * V) - G / V * cg + (wxd * sg - whd * cg) / V
    return ca.Function("f", [X, u, k], [ca.vertcat(xd, hd, Vd, gd, u, 1.0)])


def ramp_mesh(n: int) -> np.ndarray:
    """Interval fractions (n,): uniform before and after a node exactly at ``SIGMA``."""
    n1 = min(max(1, round(SIGMA / TF * n)), n - 1)
    return np.concatenate(
        [np.full(n1, SIGMA / TF / n1), np.full(n - n1, (1 - SIGMA / TF) / (n - n1))]
    )


def radau3() -> tuple[np.ndarray, np.ndarray]:
    """Interior points (2,) and the differentiation matrix rows of the 3 Radau points (3, 4)."""
    nodes = np.concatenate([[0.0], np.array(ca.collocation_points(3, "radau"), dtype=float)])
    D = np.zeros((4, 4))
    for j in range(4):
        others = np.delete(nodes, j)
        coeffs = np.poly(others) / np.prod(nodes[j] - others)
        D[:, j] = np.polyval(np.polyder(coeffs), nodes)
    return nodes[1:-1], D[1:, :]


def build(n: int = 200) -> dict[str, Any]:
    """The NLP (decision vector: node states, node controls, interior states, h_min)."""
    t0 = time.perf_counter()
    f = dynamics()
    mesh = ramp_mesh(n)
    tau, D = radau3()
    ni = tau.size
    Xz, Uz = ca.SX.sym("X", 6, n + 1), ca.SX.sym("U", 1, n + 1)
    XIz, Hz = ca.SX.sym("XI", 6, n * ni), ca.SX.sym("hmin")
    k = ca.SX.sym("k")
    xs = ca.DM(X_SCALE)
    X, U, XI, hmin = ca.diag(xs) @ Xz, Uz * U_SCALE, ca.diag(xs) @ XIz, Hz * V_SCALE
    FN = [f(X[:, j], U[0, j], k) for j in range(n + 1)]
    FI, defects = [], []
    for j in range(n):
        h = TF * mesh[j]
        cols = [X[:, j]]
        fi = []
        for i in range(ni):
            xi = XI[:, j * ni + i]
            ui = U[0, j] + tau[i] * (U[0, j + 1] - U[0, j])
            fi.append(f(xi, ui, k))
            cols.append(xi)
        cols.append(X[:, j + 1])
        FI += fi
        Xc = ca.horzcat(*cols)
        Fc = ca.horzcat(*fi, FN[j + 1])
        defects.append(ca.vec(ca.mtimes(Xc, ca.DM(D.T)) - h * Fc) / ca.repmat(xs, ni + 1, 1))
    n_def = 6 * (ni + 1) * n
    path = [X[1, j] - hmin for j in range(n + 1)] + [XI[1, m] - hmin for m in range(n * ni)]
    bnd = [X[:, 0] - ca.DM(X_INIT), X[3, n] - GAMMA_F]
    g = ca.vertcat(*defects, *path, *bnd)
    lbg = np.concatenate([np.zeros(n_def), np.zeros(len(path)), np.zeros(7)])
    ubg = np.concatenate([np.zeros(n_def), np.full(len(path), np.inf), np.zeros(7)])
    w = ca.vertcat(ca.vec(Xz), ca.vec(Uz), ca.vec(XIz), Hz)
    nlp = {"x": w, "p": k, "f": -hmin / OBJ_SCALE, "g": g}
    opts = {"ipopt": dict(IPOPT), "print_time": False, "record_time": True, "error_on_fail": False}
    solver = ca.nlpsol("anchor", "ipopt", nlp, opts)
    m = n + 1 + n * ni
    lbx = np.concatenate(
        [
            np.tile(X_LO / X_SCALE, n + 1),
            np.full(n + 1, -U_MAX / U_SCALE),
            np.tile(X_LO / X_SCALE, n * ni),
            [0.0],
        ]
    )
    ubx = np.concatenate(
        [
            np.tile(X_HI / X_SCALE, n + 1),
            np.full(n + 1, U_MAX / U_SCALE),
            np.tile(X_HI / X_SCALE, n * ni),
            [2e3 / V_SCALE],
        ]
    )
    t_nodes = TF * np.concatenate([[0.0], np.cumsum(mesh)])
    t_in = (t_nodes[:-1, None] + TF * mesh[:, None] * tau[None, :]).ravel()

    def level(t: np.ndarray) -> np.ndarray:  # level flight at V0 and alpha0
        c = np.ones_like(t)
        cols = [X_INIT[0] + X_INIT[2] * t, 600 * c, X_INIT[2] * c, 0 * c, X_INIT[4] * c, t]
        return (np.column_stack(cols) / X_SCALE).ravel()

    x0 = np.concatenate([level(t_nodes), np.zeros(n + 1), level(t_in), [500.0 / V_SCALE]])
    return {
        "solver": solver,
        "args": {
            "x0": np.clip(x0, lbx, ubx),
            "lbx": lbx,
            "ubx": ubx,
            "lbg": lbg,
            "ubg": ubg,
            "p": 1.0,
        },
        "n_w": int(w.numel()),
        "n_g": int(g.numel()),
        "n_points": m,
        "build_s": time.perf_counter() - t0,
    }


def solve(anchor: dict[str, Any]) -> dict[str, Any]:
    """One cold solve: ``h_min`` (ft), status, iterations, IPOPT wall time (s)."""
    sol = anchor["solver"](**anchor["args"])
    st = anchor["solver"].stats()
    return {
        "h_min_ft": float(sol["x"][-1]) * V_SCALE,
        "status": str(st["return_status"]),
        "iterations": int(st["iter_count"]),
        "solve_s": float(st["t_wall_total"]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=200, help="Radau intervals (default 200)")
    ap.add_argument("--runs", type=int, default=5, help="cold solves (default 5)")
    args = ap.parse_args()
    a = build(args.N)
    runs = [solve(a) for _ in range(args.runs)]
    r = runs[0]
    med = statistics.median(x["solve_s"] for x in runs)
    print(
        f"anchor windshear radau3(N={args.N}): n_w {a['n_w']}, n_g {a['n_g']}, "
        f"h_min {r['h_min_ft']:.5f} ft, {r['status']}, {r['iterations']} iterations, "
        f"solve {med:.4f} s (median of {args.runs}), build {a['build_s']:.3f} s"
    )


if __name__ == "__main__":
    main()
