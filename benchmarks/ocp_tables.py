"""The text of the landing-OCP benchmarks, from their result dictionaries.

``bench_ocp.py``, ``fatrop_windshear.py`` and ``bench_fatrop.py`` print these lines while
they run and write
the dictionaries they come from as JSON; ``render_results.py`` renders the same lines into
``docs/results/benchmarks_ocp.md`` from the JSON, with :func:`targets_table` beside them.
Times are seconds unless a name says otherwise; ratios are to the anchor solve of the
same run.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

#: Per-iteration profile items (``SolveProfile.per_iteration``) and their short names.
PROFILE_NAMES = {
    "objective": "f",
    "constraints": "g",
    "gradient": "grad f",
    "jacobian": "jac g",
    "hessian": "hess L",
    "rest": "linear solver + rest",
}
#: The cost target of the Kriging aerodynamics: time per IPOPT iteration against the
#: analytic model's, same method and graph.
KRIGING_RATIO_TARGET = 1.5
#: The mesh of the time targets (solve, warm re-solve, construction); the Kriging cost
#: target is taken at the default mesh.
TARGET_MESH = "hermite-simpson(N=50)"


def statuses(status: Iterable[str]) -> str:
    """Every solve's status, counted (``"Solve_Succeeded x10"``)."""
    counts: dict[str, int] = {}
    for s in status:
        counts[s] = counts.get(s, 0) + 1
    return ", ".join(f"{k} x{n}" for k, n in counts.items())


def profile_line(prof: Mapping[str, Any]) -> str:
    """``{"ms_per_iter", "split_ms"}`` of one solve as ``"18.49 ms/iter = f 0.21, ..."``."""
    parts = ", ".join(f"{PROFILE_NAMES[k]} {v:.2f}" for k, v in prof["split_ms"].items())
    return f"{prof['ms_per_iter']:.2f} ms/iter = {parts}"


def anchor_lines(a: Mapping[str, Any]) -> list[str]:
    """The anchor block of ``bench_ocp.py``: the plain-CasADi anchor, the project's solve
    of the same NLP per graph, the default OCP's cold solve, both per-iteration profiles
    and the warm epsilon steps, each with the status of every solve."""
    an = a["anchor"]
    lines = [
        f"anchor: {an['label']}, n_w {an['n_w']}: {an['solve_s']:.4f} s, "
        f"{an['iterations']} it, h_min {an['h_min_ft']:.5f} ft; {statuses(an['statuses'])}"
    ]
    for p in a["project"]:
        lines.append(
            f"  project, same NLP, {p['graph']:<3}: {p['solve_s']:.4f} s = {p['ratio']:.2f}x "
            f"anchor, {p['iterations']} it, h_min {p['h_min_ft']:.5f} ft; "
            f"{statuses(p['statuses'])}"
        )
    c = a["default_cold"]
    lines.append(
        f"  default landing OCP cold ({c['method']}, n_w {c['n_w']}): {c['solve_s']:.4f} s = "
        f"{c['ratio']:.2f}x anchor, {c['iterations']} it; {statuses(c['statuses'])}"
    )
    lines.append(f"  default OCP cold profile: {profile_line(a['profile']['default_cold'])}")
    lines.append(f"  anchor profile:           {profile_line(a['profile']['anchor'])}")
    for w in a["warm"]:
        lines.append(
            f"  warm from it, eps = {w['fraction']} acc_max = {w['eps_m_s2']:.3f} m/s^2: "
            f"{w['solve_s']:.4f} s = {w['ratio']:.2f}x anchor, {w['iterations']} it; "
            f"{statuses(w['statuses'])}"
        )
    return lines


SWEEP_HEAD = (
    f"{'aero':<9}{'method':<24}{'graph':<10}{'n_w':>6}{'build_s':>8}{'solve_s':>8}"
    f"{'iters':>6}{'warm_w_s':>9}{'it':>5}{'warm_e_s':>9}{'it':>5}  status"
)


def sweep_row(r: Mapping[str, Any]) -> str:
    """One row of the sweep: build, cold solve (median), warm steps, every status."""
    return (
        f"{r['aero']:<9}{r['method']:<24}{r['graph']:<10}{r['n_w']:>6}"
        f"{r['build_s']:>8.2f}{r['solve_s']:>8.2f}{r['iters']:>6}"
        f"{r['warm_w_s']:>9.2f}{r['warm_w_it']:>5}{r['warm_eps_s']:>9.2f}"
        f"{r['warm_eps_it']:>5}  {statuses(r['statuses'])}"
    )


def kriging_ratios(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Kriging over analytic aerodynamics per (method, graph) measured with both: time per
    IPOPT iteration, and per call of the Lagrangian Hessian and the constraint Jacobian."""
    by = {(r["method"], r["graph"], r["aero"]): r for r in rows}
    out = []
    for (method, graph, aero), k in by.items():
        a = by.get((method, graph, "analytic"))
        if aero != "kriging" or a is None:
            continue
        out.append(
            {
                "method": method,
                "graph": graph,
                "per_iteration": (k["solve_s"] / k["iters"]) / (a["solve_s"] / a["iters"]),
                "hess_ms": (k["hess_ms"], a["hess_ms"]),
                "jac_ms": (k["jac_ms"], a["jac_ms"]),
            }
        )
    return out


def ratio_lines(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The Kriging / analytic lines of :func:`kriging_ratios`."""
    lines = ["Kriging / analytic, time per iteration:"]
    for q in kriging_ratios(rows):
        (hk, ha), (jk, ja) = q["hess_ms"], q["jac_ms"]
        lines.append(
            f"  {q['method']:<24}{q['graph']:<10} {q['per_iteration']:5.2f}x   (Lagrangian "
            f"Hessian per call {hk:.2f} / {ha:.2f} ms = {hk / ha:.2f}x; constraint Jacobian "
            f"{jk:.2f} / {ja:.2f} ms = {jk / ja:.2f}x)"
        )
    return lines


def sweep_lines(s: Mapping[str, Any]) -> list[str]:
    """The sweep of ``bench_ocp.py``: scenario line, one row per configuration, ratios."""
    return [
        "scenario: default (JSBSim 737, microburst KW = 15 m/s), 60 s horizon; "
        f"median of {s['runs']} solves; warm: w 1 -> 0.9 and eps = 0.9 acc_max of the J optimum",
        SWEEP_HEAD,
        *(sweep_row(r) for r in s["rows"]),
        "",
        *ratio_lines(s["rows"]),
    ]


def fatrop_lines(f: Mapping[str, Any]) -> list[str]:
    """``fatrop_windshear.py``: anchor, FATROP and IPOPT on the stage layout."""
    lines = [
        f"windshear radau3(N={f['N']}), median of {f['runs']} solves, ratio to the anchor "
        "(anchor layout: IPOPT; stage layout: FATROP and IPOPT); ms per iteration split as "
        "evaluations + solver's rest (linear algebra, line search)"
    ]
    for name, r in f["solvers"].items():
        lines.append(
            f"  {name:<7} {r['solve_s']:8.4f} s = {r['ratio']:5.2f}x  {r['iterations']:4d} it  "
            f"h_min {r['h_min_ft']:.5f} ft  {r['status']}  {r['eval_ms_per_it']:.2f} + "
            f"{r['rest_ms_per_it']:.2f} ms/it"
        )
    return lines


def _split(r: Mapping[str, Any]) -> str:
    return f"{r['eval_ms_per_it']:.2f} + {r['rest_ms_per_it']:.2f} ms/it"


def landing_fatrop_lines(f: Mapping[str, Any]) -> list[str]:
    """``bench_fatrop.py``: FATROP and IPOPT on the default OCP, its other modes, the
    exact front and the NMPC's NLP, ratios to IPOPT of the same run."""
    d = f["default"]
    ip = d["cold"]["ipopt"]
    lines = [
        f"default OCP {ip['method']}, J only, cold; median of {f['runs']} solves, ratio to "
        "IPOPT; ms per iteration split as evaluations + solver's rest",
    ]
    for name, r in d["cold"].items():
        size = f"n_z {r['n_z']}, n_g {r['n_g']}"
        if "n_w" in r:
            size = (
                f"stage layout n_w {r['n_w']}, n_g {r['n_gs']}: {r['stages']} stages of "
                f"{r['stage_state']} states + {r['stage_control']} controls"
            )
        lines.append(
            f"  {name:<7}{r['solve_s']:7.3f} s = {r['ratio']:4.2f}x {r['iterations']:4d} it  "
            f"J {r['J']:.4f}  acc_max {r['acc_max']:.4f}  {_split(r)}  {statuses(r['statuses'])}"
        )
        lines.append(f"           {size}; build {r['build_s']:.2f} s")
    lines.append("same NLPs, other modes (warm: from each solver's J optimum)")
    for mode in d["modes"]["ipopt"]:
        for name, m in d["modes"].items():
            r = m[mode]
            lines.append(
                f"  {mode:<21}{name:<7}{r['solve_s']:7.3f} s = {r['ratio']:4.2f}x "
                f"{r['iterations']:4d} it  objective {r['objective']:.7g}  {_split(r)}  "
                f"{statuses(r['statuses'])}"
            )
    if "exact" in f:
        e = f["exact"]
        lines.append(f"exact front, {e['points']} points, one worker")
        for name, r in e["solvers"].items():
            failed = f"; failed: {', '.join(r['failed'])}" if r["failed"] else ""
            lines.append(
                f"  {name:<7}{r['wall_s']:7.1f} s = {r['ratio']:4.2f}x  solved {r['solved']}/"
                f"{r['solves']}, {r['iterations']} it in all{failed}"
            )
    if "nmpc" in f:
        n = f["nmpc"]
        lines.append(
            f"NMPC NLP {n['method']} (n_z {n['n_z']}): cold from the trim, then warm samples"
        )
        for name, r in n["solvers"].items():
            lines.append(
                f"  {name:<7}cold {r['cold_ms']:6.1f} ms = {r['cold_ratio']:4.2f}x "
                f"{r['cold_iterations']:3d} it; warm median {r['warm_median_ms']:6.1f} ms = "
                f"{r['warm_ratio']:4.2f}x, max {r['warm_max_ms']:6.1f} ms, "
                f"{r['warm_median_iterations']:g} it  {statuses(r['statuses'])}"
            )
    return lines


def _row(rows: Sequence[Mapping[str, Any]], **key: Any) -> Mapping[str, Any] | None:
    for r in rows:
        if all(r[k] == v for k, v in key.items()):
            return r
    return None


def _verdict(ok: bool) -> str:
    return "met" if ok else "**not met**"


def targets_table(anchor: Mapping[str, Any], sweep: Mapping[str, Any] | None) -> str:
    """The landing OCP against its targets, as a Markdown table computed from the anchor
    block and (when given) the sweep of the same run: at :data:`TARGET_MESH` (else the
    default mesh) the cold solve under 1 s, warm re-solves under 0.3 s and NLP construction
    under 2 s; Kriging at most 1.5x the analytic model per iteration at the default mesh;
    the project's transcription at most 1.5x the plain-CasADi anchor.  Times also as
    multiples of the run's anchor solve."""
    t_a = anchor["anchor"]["solve_s"]

    def t(x: float) -> str:
        return f"{x:.2f} s ({x / t_a:.2f}x the anchor)"

    lines = ["| target | measured | verdict |", "| --- | --- | --- |"]
    rows = sweep["rows"] if sweep else []
    default = anchor["default_cold"]
    method = default["method"]
    row = _row(rows, aero="kriging", method=TARGET_MESH, graph="MX+JIT") or _row(
        rows, aero="kriging", method=method, graph="MX+JIT"
    )
    if row and row["method"] == TARGET_MESH:
        lines.append(
            f"| default scenario at N = 50 under 1 s | {t(row['solve_s'])}, {row['iters']} "
            f"iterations (Kriging, MX+JIT) | {_verdict(row['solve_s'] < 1.0)} |"
        )
    if row:
        e, w = row["warm_eps_s"], row["warm_w_s"]
        lines.append(
            f"| warm re-solve under 0.3 s | epsilon step {t(e)}, {row['warm_eps_it']} it; "
            f"weight step {t(w)}, {row['warm_w_it']} it ({row['method']}) | "
            f"epsilon step {_verdict(e < 0.3)}, weight step {_verdict(w < 0.3)} |"
        )
    else:
        for wm in anchor["warm"]:
            lines.append(
                f"| warm re-solve under 0.3 s | epsilon step to {wm['fraction']} acc_max "
                f"{t(wm['solve_s'])}, {wm['iterations']} it ({method}) | "
                f"{_verdict(wm['solve_s'] < 0.3)} |"
            )
    ratio = [q for q in kriging_ratios(rows) if (q["method"], q["graph"]) == (method, "MX+JIT")]
    if ratio:
        r = ratio[0]["per_iteration"]
        lines.append(
            f"| Kriging at most {KRIGING_RATIO_TARGET}x the analytic model | {r:.2f}x per "
            f"iteration ({method}, MX+JIT) | {_verdict(r <= KRIGING_RATIO_TARGET)} |"
        )
    if row:
        lines.append(
            f"| NLP construction under 2 s | {row['build_s']:.2f} s (Kriging, {row['method']}, "
            f"MX+JIT, JIT cache warm) | {_verdict(row['build_s'] < 2.0)} |"
        )
    worst = max(p["ratio"] for p in anchor["project"])
    ratios = " and ".join(f"{p['ratio']:.2f}x ({p['graph']})" for p in anchor["project"])
    lines.append(
        f"| landing-opt overhead at most 1.5x direct CasADi (windshear) | {ratios} | "
        f"{_verdict(worst <= 1.5)} |"
    )
    return "\n".join(lines)
