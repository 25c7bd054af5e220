"""Windshear abort-landing benchmark: landing-opt's generic OCP vs the same NLP in plain CasADi.

The problem (``ocp.examples.abort_landing``) is solved twice on the same mesh (a node at
the end of the power ramp), with the same Hermite-Simpson (separated, linear controls)
or trapezoidal transcription, the same scaling and the same IPOPT options:

* landing-opt: ``OptimalControlProblem`` + ``CollocationNLP`` (time is a state there,
  because the dynamics ``f(x, u, p)`` do not take time);
* direct: a hand-written ``nlpsol`` on SX, with the dynamics written out again here and
  the node times as numbers (no time state).

Reported: median of ``--runs`` cold solves, the two variants alternating (IPOPT wall time
``t_wall_total`` and the whole call), build times, iterations, NLP sizes, ``h_min`` of
both, the overhead ratio and the machine.  ``--forward-difference`` also solves the direct
NLP with the one-second forward difference of the wind used by some published
implementations, to show what the exact wind rate changes.

    python benchmarks/bench_windshear.py [--N 100] [--runs 5] [--transcription trapezoidal]
        [--json-out FILE]

``--json-out FILE``: the printed figures, with the status of every solve, and the run's
provenance (``_results.save``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from ocp.examples.abort_landing import (
    AbortLandingConstants,
    build_nlp,
    initial_guess,
    ramp_mesh,
    solver_options,
)
from ocp.model.wind_models import miele_A, miele_B, miele_dA, miele_dB

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model  # noqa: E402
from _results import add_json_out, at_least_one, provenance, save  # noqa: E402

SCALE_X = np.array([1e3, 1e2, 1e2, 0.1, 0.1])
SCALE_U = 0.05
SCALE_H = 100.0


def machine() -> dict[str, Any]:
    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": ca.__version__,
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


# ---------------------------------------------------------------------------------------
# The direct CasADi version
# ---------------------------------------------------------------------------------------


def direct_dynamics(c: AbortLandingConstants, wind_rate: str = "exact") -> ca.Function:
    """``f(x[5], u, t, k)`` written out directly; ``wind_rate`` ``"exact"`` or ``"forward1s"``."""
    X = ca.SX.sym("x", 5)
    u, t, k = ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("k")
    x, h, V, gam, al = (X[i] for i in range(5))
    wx = k * miele_A(x)
    wh = k * h / c.h_star * miele_B(x)
    xd = V * ca.cos(gam) + wx
    hd = V * ca.sin(gam) + wh
    if wind_rate == "exact":
        wxd = k * miele_dA(x) * xd
        whd = k / c.h_star * (miele_dB(x) * xd * h + miele_B(x) * hd)
    elif wind_rate == "forward1s":  # W(x + xdot * 1 s) - W(x), as in ICLOCS2's example
        wxd = k * (miele_A(x + xd) - miele_A(x))
        whd = k / c.h_star * (miele_B(x + xd) * (h + hd) - miele_B(x) * h)
    else:
        raise ValueError(f"wind_rate {wind_rate!r}; allowed 'exact', 'forward1s'")
    beta = ca.if_else(t < c.sigma, c.beta0 + c.beta_dot * t, 1.0)
    T = beta * (c.A0 + c.A1 * V + c.A2 * V**2)
    q = 0.5 * c.rho * c.S * V**2
    D = q * (c.B0 + c.B1 * al + c.B2 * al**2)
    cl = c.C0 + c.C1 * al + c.C2 * ca.if_else(al > c.alpha_star, (al - c.alpha_star) ** 2, 0)
    L = q * cl
    Vd = T / c.m * ca.cos(al + c.delta) - D / c.m - c.g * ca.sin(gam)
    Vd -= wxd * ca.cos(gam) + whd * ca.sin(gam)
    gd = T / (c.m * V) * ca.sin(al + c.delta) + L / (c.m * V) - c.g / V * ca.cos(gam)
    gd += (wxd * ca.sin(gam) - whd * ca.cos(gam)) / V
    return ca.Function("f", [X, u, t, k], [ca.vertcat(xd, hd, Vd, gd, u)])


def direct_nlp(
    c: AbortLandingConstants, N: int, method: str, ipopt: dict[str, Any], wind_rate: str = "exact"
) -> dict[str, Any]:
    """Build the plain-CasADi NLP (same variable layout and constraints as landing-opt)."""
    t0 = time.perf_counter()
    f = direct_dynamics(c, wind_rate)
    tn = c.tf * np.concatenate([[0.0], np.cumsum(ramp_mesh(N, c.tf, c.sigma))])
    tn[-1] = c.tf
    hs = method == "hermite-simpson"
    Xs = ca.SX.sym("X", 5, N + 1)
    Us = ca.SX.sym("U", 1, N + 1)
    Ms = ca.SX.sym("M", 5, N if hs else 0)
    Hs = ca.SX.sym("hmin")
    S = ca.DM(SCALE_X)
    X, U, M, hmin = ca.diag(S) @ Xs, Us * SCALE_U, ca.diag(S) @ Ms, Hs * SCALE_H
    k = ca.SX.sym("k")
    F = [f(X[:, j], U[0, j], tn[j], k) for j in range(N + 1)]
    g, lbg, ubg = [], [], []
    for j in range(N):
        h = tn[j + 1] - tn[j]
        if hs:
            um = 0.5 * (U[0, j] + U[0, j + 1])
            fm = f(M[:, j], um, 0.5 * (tn[j] + tn[j + 1]), k)
            g.append((M[:, j] - 0.5 * (X[:, j] + X[:, j + 1]) - h / 8 * (F[j] - F[j + 1])) / S)
            g.append((X[:, j + 1] - X[:, j] - h / 6 * (F[j] + 4 * fm + F[j + 1])) / S)
        else:
            g.append((X[:, j + 1] - X[:, j] - h / 2 * (F[j] + F[j + 1])) / S)
    n_def = sum(e.numel() for e in g)
    lbg += [0.0] * n_def
    ubg += [0.0] * n_def
    for j in range(N + 1):  # h >= h_min at nodes (and midpoints)
        g.append(X[1, j] - hmin)
        if hs and j < N:
            g.append(M[1, j] - hmin)
    n_path = (2 * N + 1) if hs else (N + 1)
    lbg += [0.0] * n_path
    ubg += [np.inf] * n_path
    g.append(X[:, 0] - ca.DM([c.x0, c.h0, c.V0, c.gamma0, c.alpha0]))
    lbg += [0.0] * 5
    ubg += [0.0] * 5
    if c.gamma_f is not None:
        g.append(X[3, N] - c.gamma_f)
        lbg.append(0.0)
        ubg.append(0.0)
    w = ca.vertcat(ca.vec(Xs), ca.vec(Us), ca.vec(Ms), Hs)
    nlp = {"x": w, "p": k, "f": -hmin / 100.0, "g": ca.vertcat(*g)}
    solver = ca.nlpsol(
        "direct", "ipopt", nlp, {"ipopt": ipopt, "print_time": False, "error_on_fail": False}
    )
    lo = np.array([-1e4, 0.0, 100.0, -0.6, -c.alpha_max]) / SCALE_X
    hi = np.array([2e4, 2e3, 500.0, 0.6, c.alpha_max]) / SCALE_X
    nm = N if hs else 0
    lbx = np.concatenate(
        [np.tile(lo, N + 1), np.full(N + 1, -c.u_max / SCALE_U), np.tile(lo, nm), [0.0]]
    )
    ubx = np.concatenate(
        [np.tile(hi, N + 1), np.full(N + 1, c.u_max / SCALE_U), np.tile(hi, nm), [2e3 / SCALE_H]]
    )
    # Same crude guess as landing-opt's initial_guess (level flight, h_min = 500 ft).
    tm = 0.5 * (tn[:-1] + tn[1:])

    def level(t: np.ndarray) -> np.ndarray:
        n = t.size
        return (
            np.column_stack(
                [
                    c.x0 + c.V0 * t,
                    np.full(n, c.h0),
                    np.full(n, c.V0),
                    np.zeros(n),
                    np.full(n, c.alpha0),
                ]
            )
            / SCALE_X
        )

    x0 = np.concatenate(
        [level(tn).ravel(), np.zeros(N + 1), level(tm).ravel() if hs else [], [500.0 / SCALE_H]]
    )
    x0 = np.clip(x0, lbx, ubx)
    return {
        "solver": solver,
        "lbx": lbx,
        "ubx": ubx,
        "lbg": np.array(lbg),
        "ubg": np.array(ubg),
        "x0": x0,
        "n_w": int(w.numel()),
        "build_s": time.perf_counter() - t0,
    }


def solve_direct(d: dict[str, Any], k: float = 1.0) -> dict[str, Any]:
    t0 = time.perf_counter()
    sol = d["solver"](x0=d["x0"], lbx=d["lbx"], ubx=d["ubx"], lbg=d["lbg"], ubg=d["ubg"], p=k)
    call = time.perf_counter() - t0
    st = d["solver"].stats()
    return {
        "h_min_ft": float(sol["x"][-1]) * SCALE_H,
        "status": st["return_status"],
        "iterations": int(st["iter_count"]),
        "solve_s": float(st.get("t_wall_total", call)),
        "call_s": call,
    }


# ---------------------------------------------------------------------------------------


def run(
    N: int, method: str, runs: int, forward_difference: bool, symbolic: str = "SX"
) -> dict[str, Any]:
    c = AbortLandingConstants()
    opts = solver_options(symbolic)
    ipopt = opts.to_casadi(False)["ipopt"]

    t0 = time.perf_counter()
    nlp = build_nlp(N, method, c, opts)
    lo_build = time.perf_counter() - t0
    guess = initial_guess(c)
    d = direct_nlp(c, N, method, ipopt)
    # Alternate the two solvers so that a varying machine load hits both alike.
    lo_runs, dr = [], []
    for _ in range(runs):
        t1 = time.perf_counter()
        r = nlp.solve(np.array([1.0]), guess)
        lo_runs.append((r, time.perf_counter() - t1))
        dr.append(solve_direct(d))
    r0 = lo_runs[0][0]
    landing = {
        "h_min_ft": float(r0.v[0]),
        "status": r0.status,
        "statuses": [r.status for r, _ in lo_runs],
        "iterations": r0.iterations,
        "solve_s_median": statistics.median(r.solve_s for r, _ in lo_runs),
        "call_s_median": statistics.median(w for _, w in lo_runs),
        "build_s": lo_build,
        "n_variables": nlp.n_z,
        "n_constraints": nlp.n_g,
    }

    direct = {
        "h_min_ft": dr[0]["h_min_ft"],
        "status": dr[0]["status"],
        "statuses": [x["status"] for x in dr],
        "iterations": dr[0]["iterations"],
        "solve_s_median": statistics.median(x["solve_s"] for x in dr),
        "call_s_median": statistics.median(x["call_s"] for x in dr),
        "build_s": d["build_s"],
        "n_variables": d["n_w"],
        "n_constraints": int(d["lbg"].size),
    }
    out: dict[str, Any] = {
        "N": N,
        "transcription": method,
        "landing_opt_symbolic": symbolic,
        "runs": runs,
        "landing_opt": landing,
        "direct_casadi": direct,
        "overhead_solve": landing["solve_s_median"] / direct["solve_s_median"],
        "overhead_call": landing["call_s_median"] / direct["call_s_median"],
        "h_min_difference_ft": landing["h_min_ft"] - direct["h_min_ft"],
        "machine": machine(),
    }
    if forward_difference:
        fd = solve_direct(direct_nlp(c, N, method, ipopt, wind_rate="forward1s"))
        out["forward_difference_1s"] = {
            "h_min_ft": fd["h_min_ft"],
            "status": fd["status"],
            "shift_ft": fd["h_min_ft"] - direct["h_min_ft"],
        }
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=100, help="mesh intervals (default 100)")
    ap.add_argument("--runs", type=at_least_one, default=5, help="solves per variant (default 5)")
    ap.add_argument(
        "--transcription", choices=("hermite-simpson", "trapezoidal"), default="hermite-simpson"
    )
    ap.add_argument(
        "--symbolic",
        choices=("SX", "MX"),
        default="SX",
        help="landing-opt NLP graph (MX: mapped, JIT-compiled with gcc)",
    )
    ap.add_argument(
        "--forward-difference",
        action="store_true",
        help="also solve with the 1-s forward-difference wind rate",
    )
    add_json_out(ap)
    return ap


def main() -> None:
    ap = parser()
    args = ap.parse_args()
    if args.N < 2 or args.runs < 1:
        ap.error(f"--N {args.N} must be >= 2 and --runs {args.runs} >= 1")
    prov = provenance()
    res = run(args.N, args.transcription, args.runs, args.forward_difference, args.symbolic)
    lo, di = res["landing_opt"], res["direct_casadi"]
    print(
        f"windshear abort landing, {args.transcription}, N = {args.N}, {args.symbolic}, "
        f"median of {args.runs}; {res['machine']['cpu']}"
    )
    print(
        f"{'':14s}{'h_min ft':>12s}{'iter':>6s}{'solve s':>9s}{'call s':>9s}"
        f"{'build s':>9s}{'n_w':>7s}"
    )
    for name, r in (("landing-opt", lo), ("direct CasADi", di)):
        print(
            f"{name:14s}{r['h_min_ft']:12.5f}{r['iterations']:6d}{r['solve_s_median']:9.4f}"
            f"{r['call_s_median']:9.4f}{r['build_s']:9.3f}{r['n_variables']:7d}"
        )
    print(f"overhead: solver {res['overhead_solve']:.2f}x, call {res['overhead_call']:.2f}x")
    if "forward_difference_1s" in res:
        fd = res["forward_difference_1s"]
        print(
            f"1-s forward-difference wind rate: h_min {fd['h_min_ft']:.3f} ft "
            f"({fd['shift_ft']:+.3f} ft)"
        )
    print(json.dumps(res))
    save(args.json_out, "bench_windshear", prov, {k: v for k, v in res.items() if k != "machine"})


if __name__ == "__main__":
    main()
