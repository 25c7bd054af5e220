"""The guidance Monte Carlo's results in ``docs/guides/guidance.md``, rendered from a run's JSON.

The page's block between ``<!-- guidance-results:begin -->`` and
``<!-- guidance-results:end -->`` is generated from a ``summary.json`` that
``landing-opt guidance montecarlo`` wrote (kept under ``benchmarks/results/`` as the
run wrote it); no number in the block is typed by hand.  The verdict lines are computed
from the same figures::

    python benchmarks/guidance_results.py benchmarks/results/guidance_seed2027.json --write
    python benchmarks/guidance_results.py benchmarks/results/guidance_seed2027.json --check

``--check`` exits 1 when the page and the JSON disagree (the tests run it).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import BlockError, markers, replace_block  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "guides" / "guidance.md"
NAME = "guidance-results"
#: The committed run the page reports (``render_results.py`` renders it too).
SOURCE = "benchmarks/results/guidance_seed2027.json"
BEGIN, END = markers(NAME)
#: The classic laws (the NMPC's J median is compared with theirs).
CLASSIC = ("constant-pitch", "max-alpha", "altitude-guidance", "ground-speed", "no-reaction")
#: The NMPC's solve-time target at the 95th percentile, ms.
P95_TARGET_MS = 100.0


def _num(v: Any, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "inf"
    return format(v, fmt)


def _pair(pv: Mapping[str, Any] | None) -> tuple[str, str]:
    if not pv:
        return "-", "-"
    crash = f"{pv['nmpc_better']} / {pv['nmpc_worse']} (p = {pv['p_value']:.3g})"
    if pv["J_ratio_median"] is None:
        return crash, "-"
    lo, hi = pv["J_ratio_ci"]
    return crash, f"{pv['J_ratio_median']:.2f} [{lo:.2f}, {hi:.2f}]"


def render(summary: Mapping[str, Any], source: str) -> str:
    """The markdown block (without its markers) of one Monte Carlo summary."""
    methods: Mapping[str, Mapping[str, Any]] = summary["methods"]
    sensing = (
        "perfect sensors in smooth air"
        if summary.get("ideal_sensors")
        else (
            "real sensing (air-data bias and noise, JSBSim Dryden turbulence of 15-30 kt at "
            "20 ft, the NMPC's solve time as latency)"
        )
    )
    flag = " --ideal-sensors" if summary.get("ideal_sensors") else ""
    lines = [
        f"**The run.** `landing-opt guidance montecarlo --draws {summary['draws']} --seed "
        f"{summary['seed']}{flag} --workers {summary.get('workers', 2)}`: "
        f"{summary['draws']} draws of seed "
        f"{summary['seed']}, {sensing}; {summary['failed']} flights failed to fly. "
        f"Rendered from `{source}` by `python benchmarks/guidance_results.py {source} --write`.",
        "",
        "| method | p_crash [exact 95 %] | p_stabilized | J median | acc_max median (m/s^2) "
        "| lowest wheel p5 (m) | NMPC better / worse on crashes (McNemar) "
        "| J / J_nmpc median [95 %] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, v in methods.items():
        if not v.get("flights"):
            lines.append(f"| {name} | no flights | | | | | | |")
            continue
        lo, hi = v["p_crash_exact"]
        crash, ratio = _pair(v.get("paired_vs_nmpc"))
        lines.append(
            f"| {name} | {v['p_crash']:.3f} [{lo:.3f}, {hi:.3f}] | {v['p_stabilized']:.3f} "
            f"| {_num(v['J_median'], '.4g')} | {_num(v['acc_max_median'], '.3f')} "
            f"| {v['h_margin_p5_m']:.1f} | {crash} | {ratio} |"
        )
    ms = summary["nmpc_solve_ms"]
    lines.append("")
    if ms.get("solves"):
        lines.append(
            f"NMPC solves: median {ms['median']:.1f} ms, p95 {ms['p95']:.1f} ms, max "
            f"{ms['max']:.0f} ms over {ms['solves']} solves; {summary['nmpc_fallbacks']} "
            f"kept the previous plan. Draws that crashed every method: "
            f"{summary['lethal_draws'] or 'none'}."
        )
        lines.append("")
        lines.extend(verdict(summary))
    return "\n".join(lines)


def verdict(summary: Mapping[str, Any]) -> list[str]:
    """The NMPC against its targets, computed from the summary: crash probability at most
    every other method's, J median below every classic law's, solve p95 within target."""
    methods = summary["methods"]
    nmpc = methods.get("nmpc")
    if not nmpc or not nmpc.get("flights"):
        return []
    out = ["**Against the targets** (computed from the table):", ""]
    worse = [
        m
        for m, v in methods.items()
        if m != "nmpc" and v.get("flights") and v["p_crash"] < nmpc["p_crash"]
    ]
    if worse:
        for m in worse:
            pv = methods[m].get("paired_vs_nmpc") or {}
            out.append(
                f"* crash probability: **not met**, {m} crashes less ({methods[m]['p_crash']:.3f} "
                f"against {nmpc['p_crash']:.3f}; on the same draws the NMPC survived "
                f"{pv.get('nmpc_better', 0)} that {m} did not and crashed "
                f"{pv.get('nmpc_worse', 0)} that {m} survived, McNemar p = "
                f"{pv.get('p_value', float('nan')):.3g})."
            )
    else:
        out.append(
            f"* crash probability: met, the NMPC's {nmpc['p_crash']:.3f} is at most every "
            "other method's."
        )
    classic = [m for m in CLASSIC if m in methods and methods[m].get("flights")]
    j_n = nmpc["J_median"]
    above = [
        m
        for m in classic
        if j_n is None or (methods[m]["J_median"] is not None and methods[m]["J_median"] <= j_n)
    ]
    if above:
        out.append(
            f"* J median: **not met**, {', '.join(above)} at or below the NMPC's "
            f"{_num(j_n, '.4g')}."
        )
    else:
        out.append(f"* J median: met, the NMPC's {_num(j_n, '.4g')} is below every classic law's.")
    p95 = summary["nmpc_solve_ms"]["p95"]
    met = p95 is not None and p95 <= P95_TARGET_MS
    out.append(
        f"* solve time p95: {'met' if met else '**not met**'}, {_num(p95, '.1f')} ms against "
        f"{P95_TARGET_MS:.0f} ms."
    )
    out += ["", "**Where the NMPC loses** (computed from the table):", ""]
    out += losses(summary)
    return out


def losses(summary: Mapping[str, Any]) -> list[str]:
    """The columns in which another method does better than the NMPC (a higher
    stabilized fraction, a lower acc_max median, a higher lowest-wheel p5), and whether
    another method survived a draw the NMPC crashed."""
    methods = summary["methods"]
    nmpc = methods["nmpc"]
    flown = {m: v for m, v in methods.items() if m != "nmpc" and v.get("flights")}
    columns = (
        ("p_stabilized", "stabilized fraction", 1.0, ".3f"),
        ("acc_max_median", "acc_max median (m/s^2)", -1.0, ".3f"),
        ("h_margin_p5_m", "lowest wheel p5 (m)", 1.0, ".1f"),
    )
    out = []
    for key, label, sign, fmt in columns:
        own = nmpc.get(key)
        if own is None or not math.isfinite(own):
            continue
        better = [
            m
            for m, v in flown.items()
            if v.get(key) is not None and math.isfinite(v[key]) and sign * (v[key] - own) > 0
        ]
        if better:
            vals = ", ".join(f"{m} {_num(flown[m][key], fmt)}" for m in better)
            out.append(f"* {label}: the NMPC's {_num(own, fmt)} against {vals}.")
    worse = [m for m, v in flown.items() if (v.get("paired_vs_nmpc") or {}).get("nmpc_worse")]
    crashes = round(nmpc["p_crash"] * nmpc["flights"])
    lethal = summary.get("lethal_draws") or []
    if worse:
        out.append(
            "* crashes on shared draws: another method survived a draw the NMPC crashed "
            f"({', '.join(worse)})."
        )
    elif crashes:
        which = "its one crash is" if crashes == 1 else f"each of its {crashes} crashes is"
        out.append(
            f"* crashes on shared draws: no method survived a draw the NMPC crashed; {which} "
            f"a draw that crashed every method ({len(lethal)} such draws)."
        )
    return out or ["* nowhere in this table."]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("summary", type=Path, help="a Monte Carlo run's summary.json")
    ap.add_argument(
        "--doc", type=Path, default=DOC, help="the page (default docs/guides/guidance.md)"
    )
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the page's block")
    mode.add_argument("--check", action="store_true", help="exit 1 when the page differs")
    args = ap.parse_args(argv)
    summary = json.loads(args.summary.read_text())
    try:
        source = str(args.summary.resolve().relative_to(ROOT))
    except ValueError:
        source = str(args.summary)
    block = render(summary, source)
    page = args.doc.read_text()
    try:
        new = replace_block(page, NAME, block, str(args.doc))
    except BlockError as e:
        print(e, file=sys.stderr)
        return 2
    if args.write:
        args.doc.write_text(new)
    elif args.check:
        if new != page:
            print(f"{args.doc}: the results block differs from {args.summary}", file=sys.stderr)
            return 1
    else:
        print(block)
    return 0


if __name__ == "__main__":
    sys.exit(main())
