"""NMPC solve times per sample, flown in JSBSim through the default scenario's wind.

Run::

    python benchmarks/bench_nmpc.py [--winds 0 1] [--mode hold|extrapolate]
        [--solvers ipopt rti] [--rti-qp osqp hpipm] [--intervals 10 20]
        [--transcriptions trapezoidal hermite-simpson] [--repeats 3] [--json-out FILE]

For each wind scale, one JSBSim flight from the trimmed approach to 15 s past the
threshold with the NMPC law (``ocp.guidance.nmpc``, default settings: 20 s horizon, 20
trapezoidal intervals, a solve every 0.1 s, at most 25 IPOPT iterations) per solver,
interval count and collocation asked for (the real-time iteration once per QP solver of
``--rti-qp``: OSQP on the NLP as transcribed, HPIPM on its stage layout); prints the
solve time median, 95th percentile and maximum over the flight's solves (about 900), the
median CPU time of a solve from the solver's own timers (``NLPResult.profile``: steady
under a shared machine's load, where the wall times are not),
the median iterations, the samples that kept the previous plan, the solves over the
100 ms budget, and the outcome.  Anchor of the same run: one cold solve of the same NLP
from the trimmed state (median of 5).  Targets: median <= 20 ms, p95 <= 100 ms.
``--json-out FILE``: every printed figure, the statuses of the cold solves and of the
fallbacks, and the run's provenance (``_results.save``).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ocp.guidance.flight import approach_start
from ocp.guidance.nmpc import (
    NMPC,
    NMPC_SOLVERS,
    NMPC_TRANSCRIPTIONS,
    RTI_QP_SOLVERS,
    NMPCSettings,
    fly_nmpc,
)
from ocp.model.dynamics import LongitudinalDynamics
from ocp.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, provenance, save, status_counts  # noqa: E402

#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim",)


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--winds", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--mode", choices=("hold", "extrapolate"), default="hold")
    ap.add_argument(
        "--solvers",
        nargs="+",
        choices=NMPC_SOLVERS,
        default=["ipopt"],
        help="ipopt: capped warm IPOPT solves; rti: one SQP step (OSQP) per sample",
    )
    ap.add_argument(
        "--rti-qp",
        nargs="+",
        choices=RTI_QP_SOLVERS,
        default=["osqp"],
        help="QP solvers of the real-time iteration (with --solvers rti)",
    )
    ap.add_argument(
        "--intervals",
        type=int,
        nargs="+",
        default=[NMPCSettings().intervals],
        help="collocation intervals of the 20 s horizon (default: the NMPC's)",
    )
    ap.add_argument(
        "--transcriptions",
        nargs="+",
        choices=tuple(NMPC_TRANSCRIPTIONS),
        default=[NMPCSettings().transcription],
        help="collocation of the horizon (default: the NMPC's)",
    )
    ap.add_argument(
        "--repeats",
        type=at_least_one,
        default=1,
        help="fly each configuration this many times: median of the flights' medians and "
        "95th percentiles, maximum of their maxima (late/fallbacks of the last flight)",
    )
    add_json_out(ap)
    return ap


def _ms(v: float | None) -> str:
    return "-" if v is None else f"{v:.1f}"


def flights_table(result: dict[str, Any]) -> list[str]:
    """The Markdown table of a run's flights: per wind scale and solver, the median CPU
    time of a solve (the solver's own timer) and its ratio to the capped IPOPT solve of
    the same wind in the same run, the medians of its Lagrangian Hessian and of the
    solver's own work (IPOPT's linear algebra; the SQP's QP and constraint Jacobian), the
    wall-time median and p95, the fallbacks and the outcome."""
    flights = result["flights"]
    ipopt = {f["wind_scale"]: f["cpu_median_ms"] for f in flights if f["solver"] == "ipopt"}
    lines = [
        "| wind scale | solver | QP | CPU ms per solve (median) | / IPOPT | of it Hessian "
        "| of it solver's own | wall ms median | wall ms p95 | fallbacks | outcome |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for f in flights:
        base = ipopt.get(f["wind_scale"])
        ratio = f"{f['cpu_median_ms'] / base:.2f}x" if base else "-"
        lines.append(
            f"| {f['wind_scale']:g} | {f['solver']} | {f.get('rti_qp') or '-'} "
            f"| {f['cpu_median_ms']:.1f} | {ratio} | {_ms(f.get('hessian_cpu_median_ms'))} "
            f"| {_ms(f.get('rest_cpu_median_ms'))} | {f['median_ms']:.1f} | {f['p95_ms']:.1f} "
            f"| {f['fallbacks']} | {f['outcome']} |"
        )
    return lines


def _recording(nmpc: NMPC) -> list:
    """Keep every result of ``nmpc.solve`` from now on (the list returned)."""
    seen: list = []
    inner = nmpc.solve

    def solve(params: np.ndarray, guess: Any) -> Any:
        res = inner(params, guess)
        seen.append(res)
        return res

    nmpc.solve = solve  # type: ignore[method-assign]
    return seen


def _cpu_ms(results: list, item: str = "total") -> float:
    """Median CPU time of the solves of ``results`` by the solver's own timer, ms: the
    whole solve (``item = "total"``) or one item of ``SolveTimes.items()`` (``hessian``,
    ``rest``: the solver's own work, for the SQP its QP and the constraint Jacobian)."""
    t = [
        1e3 * (r.profile.proc.total if item == "total" else r.profile.proc.items()[item])
        for r in results
        if r.profile is not None
    ]
    return float(np.median(t)) if t else float("nan")


def main() -> None:
    args = parser().parse_args()
    sc = load_scenario()
    ac = sc.aircraft()
    start = approach_start(sc.approach, LongitudinalDynamics(ac))
    nmpcs = {
        (s, q, n, t): NMPC(
            ac,
            start.reference,
            NMPCSettings(wind_mode=args.mode, solver=s, rti_qp=q, intervals=n, transcription=t),
        )
        for s in args.solvers
        for q in (args.rti_qp if s == "rti" else ["osqp"])
        for n in args.intervals
        for t in args.transcriptions
    }
    nmpc = next(iter(nmpcs.values()))
    prov = provenance(PACKAGES)
    print(f"machine: {prov['cpu']}; NLP build {nmpc.build_s:.1f} s (JIT cached after the first)")
    ref = start.reference
    p0 = np.concatenate([start.plan.states[0], [ref.delta_e0_rad, ref.throttle0], [0.0] * 4])
    p0 = np.append(p0, start.plan.states[0][0])  # x_ref
    cold, cold_res = [], []
    for _ in range(5):
        t0 = time.perf_counter()
        cold_res.append(nmpc.solve(p0, None))
        cold.append(1e3 * (time.perf_counter() - t0))
    print(
        f"anchors: cold solve of the first NLP from the trim, median of 5: "
        f"{statistics.median(cold):.1f} ms; machine (fixed CasADi workload, "
        f"benchmarks/_machine.py): {prov['machine_anchor_ms']:.1f} ms"
    )
    figures: dict[str, Any] = {
        "mode": args.mode,
        "repeats": args.repeats,
        "build_s": nmpc.build_s,
        "cold_solve": {
            "median_ms": statistics.median(cold),
            "times_ms": cold,
            "iterations": [r.iterations for r in cold_res],
            "statuses": status_counts(cold_res),
        },
        "flights": [],
    }
    print(
        f"{'wind':>5} {'solver':7}{'qp':7}{'collocation':16}{'N':>4} {'mode':12}{'solves':>7}"
        f"{'median_ms':>10}{'p95_ms':>8}"
        f"{'max_ms':>8}{'cpu_ms':>8}{'iters':>6}{'fallbacks':>10}{'late':>6}  outcome"
    )
    for ws, ((solver, qp, n, tr), nmpc) in ((w, it) for w in args.winds for it in nmpcs.items()):
        qp_name = qp if solver == "rti" else "-"
        medians, p95s, cpus, hess, rest, peak = [], [], [], [], [], 0.0
        for _ in range(args.repeats):  # the same flight (iteration-capped), timed again
            seen = _recording(nmpc)
            f = fly_nmpc(nmpc, start, sc.wind(), wind_scale=ws)
            del nmpc.solve  # the class's again
            cpus.append(_cpu_ms(seen[1:]))  # the first: the cold solve from the trim
            hess.append(_cpu_ms(seen[1:], "hessian"))
            rest.append(_cpu_ms(seen[1:], "rest"))
            law, o = f.law, f.outcome
            ms = np.asarray(law.solve_ms)
            medians.append(float(np.median(ms)))
            p95s.append(float(np.percentile(ms, 95)))
            peak = max(peak, float(ms.max()))
        what = (
            "crash: " + o.crash_reason
            if o.crashed
            else ("stabilized" if o.stabilized else "arrived, not stabilized")
        )
        print(
            f"{ws:5.2f} {solver:7}{qp_name:7}{tr:16}{n:4d} {args.mode:12}{ms.size:7d}"
            f"{statistics.median(medians):10.1f}{statistics.median(p95s):8.1f}{peak:8.0f}"
            f"{statistics.median(cpus):8.1f}"
            f"{np.median(law.iterations):6.0f}{law.fallbacks:10d}{law.late:6d}  {what}",
            flush=True,
        )
        figures["flights"].append(
            {
                "wind_scale": ws,
                "solver": solver,
                "rti_qp": qp if solver == "rti" else None,
                "transcription": tr,
                "intervals": n,
                "solves": int(ms.size),
                "median_ms": statistics.median(medians),
                "p95_ms": statistics.median(p95s),
                "max_ms": peak,
                "cpu_median_ms": statistics.median(cpus),
                "hessian_cpu_median_ms": statistics.median(hess),
                "rest_cpu_median_ms": statistics.median(rest),
                "flight_medians_ms": medians,
                "flight_p95s_ms": p95s,
                "median_iterations": float(np.median(law.iterations)),
                "fallbacks": law.fallbacks,
                "fallback_statuses": dict(law.statuses),
                "late": law.late,
                "outcome": what,
            }
        )
    save(args.json_out, "bench_nmpc", prov, figures)


if __name__ == "__main__":
    main()
