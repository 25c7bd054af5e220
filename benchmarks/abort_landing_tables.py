"""The abort landing in the Miele windshear: the measured figures of
``docs/guides/abort_landing.md``.

Runs the public functions of ``ocp.examples.abort_landing`` and of
``benchmarks/bench_windshear.py`` and writes what they give as one result file::

    python benchmarks/abort_landing_tables.py [--runs 5] [--json-out FILE]

* Mesh convergence (:func:`~ocp.examples.abort_landing.mesh_convergence`, what
  ``landing-opt benchmark windshear --transcription T --max-N 800`` runs) for each
  transcription of :data:`TRANSCRIPTIONS`: N = 50, 100, ... each warm-started from the last
  until ``h_min`` changes by less than :data:`TOL_FT`; then the finest converged
  Hermite-Simpson mesh solved cold from the level-flight guess.
* The power ramp smoothed over the widths of :data:`RAMP_WIDTHS_S` (Hermite-Simpson,
  N = 100), and the terminal path angle freed (``with_constants(gamma_f=None)``).
* landing-opt against the same NLP written directly in CasADi
  (:func:`bench_windshear.run`, median of ``--runs`` cold solves of each, alternating) for
  each case of :data:`DIRECT_CASES`, with the one-second forward-difference wind rate on
  the first N = 100 case.

The tables (:func:`mesh_table`, :func:`ramp_table`, :func:`direct_table`) are printed at
the end and rendered into the page from the result file by ``render_results.py``.
Heights ft, times s.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/abort_landing_tables.json"
TRANSCRIPTIONS = ("hermite-simpson", "radau", "trapezoidal")
#: What the tables call each transcription.
NAMES = {
    "hermite-simpson": "Hermite-Simpson",
    "radau": "Radau (degree 3)",
    "trapezoidal": "trapezoidal",
}
#: Mesh convergence: first mesh, finest mesh, tolerance on the change of h_min (ft).
START_N, MAX_N, TOL_FT = 50, 800, 0.01
#: Power-ramp smoothing widths, s (0: the published kink with a node at its end).
RAMP_WIDTHS_S = (0.0, 0.02, 0.05, 0.2)
RAMP_N = 100
#: landing-opt against direct CasADi: (N, transcription, landing-opt graph).
DIRECT_CASES = (
    (50, "hermite-simpson", "SX"),
    (100, "hermite-simpson", "SX"),
    (100, "hermite-simpson", "MX"),
    (200, "hermite-simpson", "SX"),
    (160, "trapezoidal", "SX"),
)


# ------------------------------------------------------------------ measuring
def convergence(transcription: str) -> dict[str, Any]:
    """The mesh-convergence runs of one transcription and the converged mesh."""
    from ocp.examples.abort_landing import mesh_convergence

    runs, conv = mesh_convergence(transcription, START_N, MAX_N, TOL_FT)
    return {
        "runs": [r.summary() for r in runs],
        "converged_N": None if conv is None else conv.N,
    }


def measure(runs: int) -> dict[str, Any]:
    """Every figure of the page (see the module docstring)."""
    import bench_windshear

    from ocp.examples.abort_landing import solve_abort_landing, with_constants

    mesh = {}
    for tr in TRANSCRIPTIONS:
        print(f"mesh convergence, {tr}", flush=True)
        mesh[tr] = convergence(tr)
    hs = mesh["hermite-simpson"]
    cold_n = hs["converged_N"] or hs["runs"][-1]["N"]
    print(f"cold solve, hermite-simpson N = {cold_n}", flush=True)
    cold = solve_abort_landing(cold_n).summary()
    print("power-ramp widths and the free terminal path angle", flush=True)
    ramp = [
        {"width_s": w, **solve_abort_landing(RAMP_N, ramp_width_s=w).summary()}
        for w in RAMP_WIDTHS_S
    ]
    free = solve_abort_landing(RAMP_N, c=with_constants(gamma_f=None)).summary()
    direct = []
    for i, (n, method, graph) in enumerate(DIRECT_CASES):
        print(f"landing-opt against direct CasADi: N = {n}, {method}, {graph}", flush=True)
        fd = i == next(j for j, c in enumerate(DIRECT_CASES) if c[0] == 100)
        res = bench_windshear.run(n, method, runs, fd, graph)
        res.pop("machine")
        direct.append(res)
    return {
        "tol_ft": TOL_FT,
        "mesh": mesh,
        "cold": cold,
        "ramp": ramp,
        "gamma_f_free": free,
        "direct": direct,
    }


# ------------------------------------------------------------------ the tables
def mesh_table(result: Mapping[str, Any]) -> list[str]:
    """Every mesh of the convergence runs (the converged one in bold), then the converged
    values, the cold solve of the finest Hermite-Simpson mesh and the Hermite-Simpson
    solve time per iteration on each mesh."""
    lines = [
        "| transcription | N | h_min ft | change ft | iterations | solve s | build s | variables |",
        "|---|---|---|---|---|---|---|---|",
    ]
    conv = {}
    for tr, m in result["mesh"].items():
        prev = None
        for i, r in enumerate(m["runs"]):
            name = NAMES[tr] if i == 0 else ""
            change = "" if prev is None else f"{r['h_min_ft'] - prev:+.4f}"
            prev = r["h_min_ft"]
            n, h = str(r["N"]), f"{r['h_min_ft']:.4f}"
            if r["N"] == m["converged_N"]:
                n, h = f"**{n}**", f"**{h}**"
                conv[tr] = r
            lines.append(
                f"| {name} | {n} | {h} | {change} | {r['iterations']} | {r['solve_s']:.2f} | "
                f"{r['build_s']:.2f} | {r['n_variables']} |"
            )
    values = [r["h_min_ft"] for r in conv.values()]
    cold = result["cold"]
    warm = next(r for r in result["mesh"]["hermite-simpson"]["runs"] if r["N"] == cold["N"])
    lines += [
        "",
        "Converged (change below "
        f"{result['tol_ft']:g} ft): "
        + "; ".join(f"{NAMES[t]} {r['h_min_ft']:.4f} ft at N = {r['N']}" for t, r in conv.items())
        + (f"; spread {max(values) - min(values):.4f} ft." if values else "."),
        f"Hermite-Simpson at N = {cold['N']} from the level-flight guess: "
        f"{cold['iterations']} iterations ({cold['status']}), against {warm['iterations']} "
        f"warm-started; h_min {cold['h_min_ft']:.4f} ft.",
    ]
    per_it = ", ".join(
        f"N = {r['N']} {1e3 * r['solve_s'] / r['iterations']:.1f} ms"
        for r in result["mesh"]["hermite-simpson"]["runs"]
    )
    lines.append(f"Hermite-Simpson solve time per iteration (warm-started): {per_it}.")
    missing = [NAMES[t] for t, m in result["mesh"].items() if m["converged_N"] is None]
    if missing:
        lines.append(f"Not converged up to N = {MAX_N}: {', '.join(missing)}.")
    return lines


def ramp_table(result: Mapping[str, Any]) -> list[str]:
    """h_min per power-ramp width, and with the terminal path angle freed."""
    ramp = result["ramp"]
    base = ramp[0]["h_min_ft"]
    lines = ["| ramp width w | h_min ft | change ft |", "|---|---|---|"]
    for r in ramp:
        w = "0 (kink, node at sigma)" if r["width_s"] == 0 else f"{r['width_s']:g} s"
        change = "-" if r["width_s"] == 0 else f"{r['h_min_ft'] - base:+.3f}"
        lines.append(f"| {w} | {r['h_min_ft']:.4f} | {change} |")
    free = result["gamma_f_free"]
    lines += [
        "",
        f"Terminal path angle freed: h_min {free['h_min_ft']:.4f} ft "
        f"({free['h_min_ft'] - base:+.1e} ft, {free['status']}).",
    ]
    return lines


def direct_table(result: Mapping[str, Any]) -> list[str]:
    """landing-opt against direct CasADi per case: h_min, iterations, size and the median
    times, the overhead ratios, and the forward-difference wind rate."""
    lines = [
        "| N, method | variant | h_min ft | iterations | variables | solve s | call s | build s "
        "| overhead solve / call |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    fd = None
    for r in result["direct"]:
        case = f"{r['N']} {'HS' if r['transcription'] == 'hermite-simpson' else 'trap.'}"
        graph = r["landing_opt_symbolic"]
        graph = "MX, JIT" if graph == "MX" else graph
        for name, v in (
            (f"landing-opt ({graph})", r["landing_opt"]),
            ("direct CasADi", r["direct_casadi"]),
        ):
            ratio = (
                f"{r['overhead_solve']:.2f}x / {r['overhead_call']:.2f}x"
                if name.startswith("landing")
                else ""
            )
            lines.append(
                f"| {case if name.startswith('landing') else ''} | {name} | {v['h_min_ft']:.5f} | "
                f"{v['iterations']} | {v['n_variables']} | {v['solve_s_median']:.4f} | "
                f"{v['call_s_median']:.4f} | {v['build_s']:.3f} | {ratio} |"
            )
        if "forward_difference_1s" in r:
            fd = r
    diff = max(abs(r["h_min_difference_ft"]) for r in result["direct"])
    runs = result["direct"][0]["runs"]
    lines += [
        "",
        f"Medians of {runs} cold solves each, the two variants alternating; the optima agree "
        f"to {diff:.1e} ft.",
    ]
    if fd is not None:
        f = fd["forward_difference_1s"]
        lines.append(
            f"One-second forward-difference wind rate (direct NLP, N = {fd['N']} HS): h_min "
            f"{f['h_min_ft']:.3f} ft against {fd['direct_casadi']['h_min_ft']:.3f} ft "
            f"({f['shift_ft']:+.2f} ft, {f['status']})."
        )
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--runs", type=at_least_one, default=5, help="cold solves per variant and case (default 5)"
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.runs < 1:
        ap.error(f"--runs {args.runs}: must be >= 1")
    prov = provenance()
    result = measure(args.runs)
    for lines in (mesh_table(result), ramp_table(result), direct_table(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "abort_landing_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
