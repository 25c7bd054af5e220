"""FATROP against IPOPT on the windshear anchor NLP ordered stage by stage.

FATROP exploits the stage structure of an optimal control problem, which its CasADi
interface detects (``structure_detection = "auto"``) only when the decision variables are
ordered ``s_0, q_0, s_1, q_1, ..., s_N`` and every constraint row couples at most a stage
and the state of the next one, that state entering only through a gap-closing row
``s_{k+1} - F(s_k, q_k) = 0``.  landing-opt's collocation NLP is ordered by kind (all node
states, all node controls, all interior states, the static variables) and its defects
involve the next node's state nonlinearly, so FATROP rejects it; ``ocp.solver.stage_layout``
reorders it for ``[solver] nlp = "fatrop"`` (``bench_fatrop.py`` measures that).  This
script writes the anchor problem (``anchor_windshear.py``: Radau IIA degree 3, N = 200,
node at the end of the power ramp) in the same stage layout by hand, without the project:

* stage state ``s_k = [x_k (6), u_k (1), h_min (1)]``: the node state and control, and
  the static variable carried from stage to stage;
* stage control ``q_k = [u_{k+1}, x_{k,1}, x_{k,2}, x_{k,3}]``: the next node's control
  and the three Radau points' states, the last one (at the interval's end) a copy of
  ``x_{k+1}``;
* per stage: the gap row ``s_{k+1} = [x_{k,3}, u_{k+1}, h_min_k]``, then the 18 Radau
  defects and the 3 path rows ``h >= h_min`` of the stage (node and interior points).

The same stage NLP is also solved by IPOPT (settings of the anchor), and the anchor in its
own layout, all in the same run, alternating; medians of ``--runs``.

    python benchmarks/fatrop_windshear.py [--N 200] [--runs 3] [--json-out FILE]

``--json-out FILE`` writes the printed figures with the run's provenance
(``_results.provenance``); ``render_results.py`` renders them into
``docs/results/benchmarks_ocp.md``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import anchor_windshear as aw  # noqa: E402
import ocp_tables  # noqa: E402
from _results import add_json_out, at_least_one, save, start  # noqa: E402


def stage_nlp(n: int) -> dict[str, Any]:
    """The stage-ordered NLP: variables, constraints, bounds, equality flags, guess."""
    f = aw.dynamics()
    mesh = aw.ramp_mesh(n)
    tau, D = aw.radau3()
    xs = ca.DM(aw.X_SCALE)
    k = ca.SX.sym("k")
    S = [ca.SX.sym(f"s{j}", 8) for j in range(n + 1)]
    Q = [ca.SX.sym(f"q{j}", 19) for j in range(n)]
    w, g, lbg, ubg = [], [], [], []
    lbw, ubw, w0 = [], [], []
    xlo, xhi = aw.X_LO / aw.X_SCALE, aw.X_HI / aw.X_SCALE
    ulim = aw.U_MAX / aw.U_SCALE
    s_lo = np.concatenate([xlo, [-ulim, 0.0]])
    s_hi = np.concatenate([xhi, [ulim, 2e3 / aw.V_SCALE]])
    q_lo = np.concatenate([[-ulim], np.tile(xlo, 3)])
    q_hi = np.concatenate([[ulim], np.tile(xhi, 3)])
    t_nodes = aw.TF * np.concatenate([[0.0], np.cumsum(mesh)])

    def level(t: float) -> np.ndarray:
        x = aw.X_INIT.copy()
        x[0], x[1], x[3], x[5] = aw.X_INIT[0] + aw.X_INIT[2] * t, 600.0, 0.0, t
        return x / aw.X_SCALE

    def add(expr, lo, hi):
        g.append(expr)
        lbg.append(np.broadcast_to(lo, (expr.numel(),)))
        ubg.append(np.broadcast_to(hi, (expr.numel(),)))

    for j in range(n + 1):
        s = S[j]
        x, u, hmin = ca.diag(xs) @ s[:6], s[6] * aw.U_SCALE, s[7] * aw.V_SCALE
        w.append(s)
        lbw.append(s_lo)
        ubw.append(s_hi)
        w0.append(np.concatenate([level(t_nodes[j]), [0.0, 500.0 / aw.V_SCALE]]))
        if j == n:
            add(x[3] - aw.GAMMA_F, 0.0, 0.0)
            add(x[1] - hmin, 0.0, np.inf)
            break
        q = Q[j]
        w.append(q)
        lbw.append(q_lo)
        ubw.append(q_hi)
        t_in = t_nodes[j] + aw.TF * mesh[j] * np.array([*tau, 1.0])
        w0.append(np.concatenate([[0.0], *(level(t) for t in t_in)]))
        u1 = q[0] * aw.U_SCALE
        XC = [ca.diag(xs) @ q[1 + 6 * i : 7 + 6 * i] for i in range(3)]
        add(S[j + 1] - ca.vertcat(q[13:19], q[0], s[7]), 0.0, 0.0)  # gap closing
        if j == 0:
            add(x - ca.DM(aw.X_INIT), 0.0, 0.0)
        h = aw.TF * mesh[j]
        U = [u + tt * (u1 - u) for tt in tau] + [u1]
        F = ca.horzcat(*[f(XC[i], U[i], k) for i in range(3)])
        Xc = ca.horzcat(x, *XC)
        add(ca.vec(ca.mtimes(Xc, ca.DM(D.T)) - h * F) / ca.repmat(xs, 3, 1), 0.0, 0.0)
        add(ca.vertcat(x[1], XC[0][1], XC[1][1]) - hmin, 0.0, np.inf)
    hmin_n = S[n][7] * aw.V_SCALE
    nlp = {"x": ca.vertcat(*w), "p": k, "f": -hmin_n / aw.OBJ_SCALE, "g": ca.vertcat(*g)}
    lbg_a, ubg_a = np.concatenate(lbg), np.concatenate(ubg)
    lbx, ubx = np.concatenate(lbw), np.concatenate(ubw)
    return {
        "nlp": nlp,
        "args": {
            "x0": np.clip(np.concatenate(w0), lbx, ubx),
            "lbx": lbx,
            "ubx": ubx,
            "lbg": lbg_a,
            "ubg": ubg_a,
            "p": 1.0,
        },
        "equality": [bool(e) for e in (lbg_a == ubg_a)],
    }


def solvers(st: dict[str, Any]) -> dict[str, ca.Function]:
    """FATROP (stage structure detected) and IPOPT on the stage NLP."""
    fat = {
        "structure_detection": "auto",
        "equality": st["equality"],
        "expand": True,
        "print_time": False,
        "record_time": True,
        "error_on_fail": False,
        "fatrop": {"print_level": 0, "tol": 1e-8, "max_iter": 1000},
    }
    ip = {
        "ipopt": dict(aw.IPOPT),
        "print_time": False,
        "record_time": True,
        "error_on_fail": False,
    }
    return {
        "fatrop": ca.nlpsol("fatrop", "fatrop", st["nlp"], fat),
        "ipopt": ca.nlpsol("ipopt", "ipopt", st["nlp"], ip),
    }


def per_iteration(stats: dict[str, Any]) -> tuple[float, float]:
    """``(evaluations, rest)`` ms per iteration of one solve (the solver's wall timers)."""
    names = ("f", "g", "grad_f", "jac_g", "hess_l")
    ev = sum(float(stats.get(f"t_wall_nlp_{k}", 0.0)) for k in names)
    n = max(int(stats.get("iter_count", 1)), 1)
    rest = max(float(stats["t_wall_total"]) - ev, 0.0)
    return 1e3 * ev / n, 1e3 * rest / n


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=200, help="Radau intervals (default 200)")
    ap.add_argument("--runs", type=at_least_one, default=3, help="solves of each (default 3)")
    add_json_out(ap)
    return ap


def main() -> None:
    ap = parser()
    args = ap.parse_args()
    prov = start()
    anchor = aw.build(args.N)
    st = stage_nlp(args.N)
    sv = solvers(st)
    times: dict[str, list[float]] = {"anchor": [], **{name: [] for name in sv}}
    last: dict[str, dict[str, Any]] = {}
    statuses: dict[str, list[str]] = {name: [] for name in times}
    for _ in range(args.runs):
        r = aw.solve(anchor)
        times["anchor"].append(r["solve_s"])
        st_a = anchor["solver"].stats()
        last["anchor"] = _last(r["h_min_ft"], st_a)
        statuses["anchor"].append(last["anchor"]["status"])
        for name, s in sv.items():
            sol = s(**st["args"])
            stats = s.stats()
            times[name].append(float(stats["t_wall_total"]))
            last[name] = _last(float(sol["x"][-1]) * aw.V_SCALE, stats)
            statuses[name].append(last[name]["status"])
    med_a = statistics.median(times["anchor"])
    result: dict[str, Any] = {
        "N": args.N,
        "runs": args.runs,
        "solvers": {
            name: {
                "solve_s": statistics.median(ts),
                "solve_times_s": ts,
                "ratio": statistics.median(ts) / med_a,
                **last[name],
                "statuses": statuses[name],
            }
            for name, ts in times.items()
        },
    }
    print("\n".join(ocp_tables.fatrop_lines(result)))
    save(args.json_out, "fatrop_windshear", prov, result)


def _last(h_min_ft: float, stats: dict[str, Any]) -> dict[str, Any]:
    """What the last solve of one solver reports: h_min, status, iterations, split."""
    ev, rest = per_iteration(stats)
    return {
        "h_min_ft": h_min_ft,
        "status": str(stats.get("unified_return_status", stats.get("return_status"))),
        "iterations": int(stats.get("iter_count", -1)),
        "eval_ms_per_it": ev,
        "rest_ms_per_it": rest,
    }


if __name__ == "__main__":
    main()
