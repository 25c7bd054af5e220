"""The measured blocks of the result pages, rendered from the result files.

Every block below is registered once (``_results.Registry``): its marker name, its page,
the result file under ``benchmarks/results/`` it reads, and the text it makes of it, a
function of its own or, for the header of its run over one table of a measuring script,
that table's function (:func:`_table`).
The prose around the blocks is written by hand and holds no measured number::

    python benchmarks/render_results.py --write    # rewrite every page's blocks
    python benchmarks/render_results.py --check    # exit 1 when a page differs
    python benchmarks/render_results.py --page docs/results/benchmarks_ocp.md --check

Without ``--write`` or ``--check`` it prints the rendered blocks.  Bad input (a page
without a block's markers, a block no function renders, a missing or broken result
file) exits 2 with one line naming it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import abort_landing_tables as alt  # noqa: E402
import aero_validation as av  # noqa: E402
import aircraft_tables as act  # noqa: E402
import atlas_tables as at  # noqa: E402
import bench_ga_encoding as bge  # noqa: E402
import bench_linear_solver as bls  # noqa: E402
import bench_main_job as bmj  # noqa: E402
import bench_nmpc as bn  # noqa: E402
import bench_simulation as bs  # noqa: E402
import bench_warm_policy as bwp  # noqa: E402
import guidance_laws_table as glt  # noqa: E402
import guidance_results  # noqa: E402
import kriging_tables as kt  # noqa: E402
import ocp_guide_tables as og  # noqa: E402
import ocp_tables  # noqa: E402
import robust_plan_tables as rpt  # noqa: E402
import ruler_mesh as rm  # noqa: E402
import validation_replays as vr  # noqa: E402
from _results import ROOT, BlockError, Registry, fenced, header, relative, sync_page  # noqa: E402

OCP_PAGE = "docs/results/benchmarks_ocp.md"
KRIGING_PAGE = "docs/results/benchmarks_kriging.md"
VALIDATION_PAGE = "docs/results/validation.md"
AERO_PAGE = "docs/guides/aero_database.md"
ABORT_PAGE = "docs/guides/abort_landing.md"
ATLAS_PAGE = "docs/guides/atlas.md"
GUIDANCE_PAGE = "docs/guides/guidance.md"
MOO_PAGE = "docs/guides/moo.md"
OCP_GUIDE_PAGE = "docs/guides/ocp.md"
GA_SIMULATION_PAGE = "docs/reference/ga_simulation.md"
AIRCRAFT_PAGE = "docs/reference/aircraft.md"
OCP_ANCHOR = "benchmarks/results/bench_ocp_anchor.json"
OCP_QUICK = "benchmarks/results/bench_ocp_quick.json"
FATROP = "benchmarks/results/fatrop_windshear.json"
FATROP_LANDING = "benchmarks/results/bench_fatrop.json"
KRIGING = "benchmarks/results/bench_kriging_datcom.json"
GEK_DATABASE = "benchmarks/results/gek_database.json"
NMPC_RTI_QP = "benchmarks/results/bench_nmpc_rti_qp.json"
WARM_POLICY = "benchmarks/results/bench_warm_policy.json"

BLOCKS = Registry()


def _with_header(result: dict[str, Any], source: str, body: str) -> str:
    return header(result, source) + "\n\n" + body


def _table(
    name: str,
    page: str,
    source: str,
    lines: Callable[[Mapping[str, Any]], list[str]],
    *,
    fence: bool = False,
) -> None:
    """Register the block ``name``: the header of its run over ``lines(result)``, the
    Markdown table a measuring script prints (``fence``: plain lines, as a code block)."""

    def render(result: dict[str, Any], src: str) -> str:
        body = lines(result)
        return _with_header(result, src, fenced(body) if fence else "\n".join(body))

    BLOCKS.add(name, page, source)(render)


# ------------------------------------------------------------------ the landing OCP
@BLOCKS.add("ocp-anchor", OCP_PAGE, OCP_ANCHOR)
def ocp_anchor(result: dict[str, Any], source: str) -> str:
    """The anchor block: anchor, project, default OCP cold, profiles, warm steps."""
    return _with_header(result, source, fenced(ocp_tables.anchor_lines(result["anchor"])))


_table("ocp-fatrop", OCP_PAGE, FATROP, ocp_tables.fatrop_lines, fence=True)
_table("ocp-linear-solver", OCP_PAGE, bls.SOURCE, bls.lines, fence=True)


@BLOCKS.add("ocp-fatrop-landing", OCP_PAGE, FATROP_LANDING)
def ocp_fatrop_landing(result: dict[str, Any], source: str) -> str:
    """FATROP against IPOPT on the landing OCP, the exact front and the NMPC's NLP."""
    return _with_header(result, source, fenced(ocp_tables.landing_fatrop_lines(result)))


@BLOCKS.add("ocp-sweep", OCP_PAGE, OCP_QUICK)
def ocp_sweep(result: dict[str, Any], source: str) -> str:
    """The sweep over meshes and graphs, with the anchor solve of the same run."""
    an = result["anchor"]["anchor"]
    lines = [
        f"anchor of the same run: {an['label']}, {an['solve_s']:.4f} s",
        *ocp_tables.sweep_lines(result["sweep"]),
    ]
    return _with_header(result, source, fenced(lines))


@BLOCKS.add("ocp-targets", OCP_PAGE, OCP_QUICK)
def ocp_targets(result: dict[str, Any], source: str) -> str:
    """The landing OCP against its targets, computed from the sweep's run."""
    table = ocp_tables.targets_table(result["anchor"], result["sweep"])
    return _with_header(result, source, table)


# ------------------------------------------------------------------ Kriging
def _rows(result: dict[str, Any]) -> list[kt.Row]:
    return kt.rows_from(result["fits"])


@BLOCKS.add("kriging-fits", KRIGING_PAGE, KRIGING)
def kriging_fits(result: dict[str, Any], source: str) -> str:
    """Every fit of the timed Latin hypercube."""
    text = kt.format_table(_rows(result))
    return _with_header(result, source, fenced(text.splitlines()))


@BLOCKS.add("kriging-summary", KRIGING_PAGE, KRIGING)
def kriging_summary(result: dict[str, Any], source: str) -> str:
    """The best setting per library, and the error spread over the hypercubes."""
    rows = _rows(result)
    text = kt.format_summary(rows) + "\n\n" + kt.format_spread(rows)
    return _with_header(result, source, fenced(text.splitlines()))


@BLOCKS.add("kriging-targets", KRIGING_PAGE, KRIGING)
def kriging_targets(result: dict[str, Any], source: str) -> str:
    """The target checks, recomputed from the rows."""
    rows = _rows(result)
    lines = kt.verdicts(rows) + kt.all_gek_verdicts(rows, result["gradient_methods"])
    return _with_header(result, source, fenced(lines))


@BLOCKS.add("kriging-gek", KRIGING_PAGE, KRIGING)
def kriging_gek(result: dict[str, Any], source: str) -> str:
    """Gradient-enhanced Kriging against the libraries on DATCOM."""
    table = kt.gek_table(_rows(result), result["gradient_methods"])
    return _with_header(result, source, table)


@BLOCKS.add("kriging-casadi", KRIGING_PAGE, KRIGING)
def kriging_casadi(result: dict[str, Any], source: str) -> str:
    """The exported Function's CasADi cost against the B-spline table."""
    text = kt.format_casadi(result["casadi"], result["bspline"])
    return _with_header(result, source, fenced(text.splitlines()))


@BLOCKS.add("kriging-gek-database", KRIGING_PAGE, GEK_DATABASE)
def kriging_gek_database(result: dict[str, Any], source: str) -> str:
    """The DATCOM aero database with ordinary Kriging, the LOO choice and GEK alone."""
    return _with_header(result, source, fenced(kt.format_gek_database(result).splitlines()))


# ------------------------------------------------------------------ the aero database
_table("aero-accuracy", AERO_PAGE, av.SOURCE, av.accuracy_table)


@BLOCKS.add("aero-runs", AERO_PAGE, av.SOURCE)
def aero_runs(result: dict[str, Any], source: str) -> str:
    """Every ``aero validate`` run against the targets, and the spread over the seeds."""
    body = "\n".join(av.runs_table(result)) + "\n\n" + fenced(av.target_lines(result))
    return _with_header(result, source, body)


_table("aero-trim", AERO_PAGE, av.SOURCE, av.trim_table)


# ------------------------------------------------------------------ the abort landing
_table("windshear-ramp", ABORT_PAGE, alt.SOURCE, alt.ramp_table)
_table("windshear-mesh", ABORT_PAGE, alt.SOURCE, alt.mesh_table)
_table("windshear-direct", ABORT_PAGE, alt.SOURCE, alt.direct_table)


# ------------------------------------------------------------------ guidance
_table("guidance-laws", GUIDANCE_PAGE, glt.SOURCE, glt.laws_table)
_table("guidance-optimum", GUIDANCE_PAGE, glt.SOURCE, glt.optimum_lines)
_table("robust-plan", GUIDANCE_PAGE, rpt.SOURCE, rpt.plan_table)
_table("robust-plan-flights", GUIDANCE_PAGE, rpt.SOURCE, rpt.flights_table)
_table("nmpc-rti-qp", GUIDANCE_PAGE, NMPC_RTI_QP, bn.flights_table)


@BLOCKS.add("guidance-results", GUIDANCE_PAGE, guidance_results.SOURCE)
def guidance(result: dict[str, Any], source: str) -> str:
    """The guidance Monte Carlo (``guidance_results.py``, its own format)."""
    return guidance_results.render(result, source)


# ------------------------------------------------------------------ the multiobjective layer
_table("moo-sweep", MOO_PAGE, rm.SOURCE, rm.sweep_lines, fence=True)
_table("moo-backoff", MOO_PAGE, rm.SOURCE, rm.backoff_lines, fence=True)
_table("moo-mesh", MOO_PAGE, rm.SOURCE, rm.mesh_table)
_table("moo-warm-policy", MOO_PAGE, WARM_POLICY, bwp.table)


@BLOCKS.add("moo-main-job", MOO_PAGE, bmj.SOURCE)
def moo_main_job(result: dict[str, Any], source: str) -> str:
    """The main job's medians (``bench_main_job.py``); a result written before the script
    recorded its command line names the script and its provenance as it recorded them."""
    if "command" in result["provenance"]:
        return _with_header(result, source, "\n".join(bmj.main_job_lines(result)))
    return bmj.legacy_header(result, source) + "\n\n" + "\n".join(bmj.main_job_lines(result))


# ------------------------------------------------------------------ JSBSim validation
_table("validation-runs", VALIDATION_PAGE, vr.SOURCE, vr.run_lines)
_table("validation-replays", VALIDATION_PAGE, vr.SOURCE, vr.replay_table)
_table("validation-inputs", VALIDATION_PAGE, vr.SOURCE, vr.inputs_table)
_table("validation-verdicts", VALIDATION_PAGE, vr.SOURCE, vr.verdict_lines, fence=True)
_table("validation-breakdown", VALIDATION_PAGE, vr.SOURCE, vr.breakdown_table)
_table("validation-coefficients", VALIDATION_PAGE, vr.SOURCE, vr.coefficients_table)
_table("validation-gains", VALIDATION_PAGE, vr.SOURCE, vr.gains_table)
_table("validation-latitude", VALIDATION_PAGE, vr.SOURCE, vr.latitude_table)


# ------------------------------------------------------------------ the survivability atlas
_table("atlas-tiny", ATLAS_PAGE, at.SOURCES["tiny"], at.tiny_lines)
_table("atlas-default", ATLAS_PAGE, at.SOURCES["default"], at.default_table)


# ------------------------------------------------------------------ the landing OCP guide
_table("ocp-guide-solve", OCP_GUIDE_PAGE, og.SOURCE, og.solve_lines)
_table("ocp-guide-settings", OCP_GUIDE_PAGE, og.SOURCE, og.settings_table)
_table("ocp-guide-weights", OCP_GUIDE_PAGE, og.SOURCE, og.weight_table)
_table("ocp-guide-front", OCP_GUIDE_PAGE, og.SOURCE, og.front_table)
_table("ocp-guide-refinement", OCP_GUIDE_PAGE, og.SOURCE, og.refinement_lines, fence=True)
_table("ocp-guide-robustness", OCP_GUIDE_PAGE, og.SOURCE, og.robustness_lines, fence=True)


# ------------------------------------------------------------------ the GA methods' simulation
_table("simulation-accuracy", GA_SIMULATION_PAGE, bs.SOURCE, bs.accuracy_table)
_table("simulation-throughput", GA_SIMULATION_PAGE, bs.SOURCE, bs.throughput_lines)
_table("ga-encoding", GA_SIMULATION_PAGE, bge.SOURCE, bge.encoding_table)


# ------------------------------------------------------------------ the JSBSim 737
_table("aircraft-smoothing", AIRCRAFT_PAGE, act.SOURCE, act.smoothing_table)
_table("aircraft-spool", AIRCRAFT_PAGE, act.SOURCE, act.spool_table)
_table("aircraft-trim", AIRCRAFT_PAGE, act.SOURCE, act.trim_table)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--page", type=Path, action="append", help="only this page (repeatable; default all)"
    )
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the pages' blocks")
    mode.add_argument("--check", action="store_true", help="exit 1 when a page differs")
    args = ap.parse_args(argv)
    pages = BLOCKS.pages()
    if args.page:
        chosen = {(p if p.is_absolute() else ROOT / p).resolve() for p in args.page}
        unknown = chosen - set(pages)
        if unknown:
            print(f"{sorted(map(str, unknown))[0]}: no generated blocks", file=sys.stderr)
            return 2
        pages = {p: b for p, b in pages.items() if p in chosen}
    stale_pages = 0
    try:
        for page, blocks in pages.items():
            if not (args.write or args.check):
                for b in blocks:
                    print(f"<!-- {b.name} ({relative(page)}) -->\n{b.text()}\n")
                continue
            stale = sync_page(page, blocks, write=args.write)
            if stale and args.check:
                stale_pages += 1
                print(
                    f"{relative(page)}: block(s) {', '.join(stale)} differ from their result "
                    "files; run `python benchmarks/render_results.py --write`",
                    file=sys.stderr,
                )
            elif stale:
                print(f"{relative(page)}: rewrote {', '.join(stale)}")
    except (BlockError, FileNotFoundError, ValueError) as e:
        print(e, file=sys.stderr)
        return 2
    return 1 if stale_pages else 0


if __name__ == "__main__":
    sys.exit(main())
