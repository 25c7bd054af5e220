"""The measured blocks of the result pages, rendered from the result files.

Every block below is one function: its marker name, its page, the result file under
``benchmarks/results/`` it reads, and the text it makes of it (``_results.Registry``).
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
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import abort_landing_tables as alt  # noqa: E402
import aero_validation as av  # noqa: E402
import atlas_tables as at  # noqa: E402
import guidance_results  # noqa: E402
import kriging_tables as kt  # noqa: E402
import ocp_tables  # noqa: E402
import validation_replays as vr  # noqa: E402
from _results import ROOT, BlockError, Registry, fenced, header, relative, sync_page  # noqa: E402

OCP_PAGE = "docs/results/benchmarks_ocp.md"
KRIGING_PAGE = "docs/results/benchmarks_kriging.md"
VALIDATION_PAGE = "docs/results/validation.md"
AERO_PAGE = "docs/guides/aero_database.md"
ABORT_PAGE = "docs/guides/abort_landing.md"
ATLAS_PAGE = "docs/guides/atlas.md"
OCP_ANCHOR = "benchmarks/results/bench_ocp_anchor.json"
OCP_QUICK = "benchmarks/results/bench_ocp_quick.json"
FATROP = "benchmarks/results/fatrop_windshear.json"
KRIGING = "benchmarks/results/bench_kriging_datcom.json"
GEK_DATABASE = "benchmarks/results/gek_database.json"

BLOCKS = Registry()


def _with_header(result: dict[str, Any], source: str, body: str) -> str:
    return header(result, source) + "\n\n" + body


# ------------------------------------------------------------------ the landing OCP
@BLOCKS.add("ocp-anchor", OCP_PAGE, OCP_ANCHOR)
def ocp_anchor(result: dict[str, Any], source: str) -> str:
    """The anchor block: anchor, project, default OCP cold, profiles, warm steps."""
    return _with_header(result, source, fenced(ocp_tables.anchor_lines(result["anchor"])))


@BLOCKS.add("ocp-fatrop", OCP_PAGE, FATROP)
def ocp_fatrop(result: dict[str, Any], source: str) -> str:
    """FATROP and IPOPT on the stage-ordered anchor NLP."""
    return _with_header(result, source, fenced(ocp_tables.fatrop_lines(result)))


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
@BLOCKS.add("aero-accuracy", AERO_PAGE, av.SOURCE)
def aero_accuracy(result: dict[str, Any], source: str) -> str:
    """The default database and the same without warping against the exact source."""
    return _with_header(result, source, "\n".join(av.accuracy_table(result)))


@BLOCKS.add("aero-runs", AERO_PAGE, av.SOURCE)
def aero_runs(result: dict[str, Any], source: str) -> str:
    """Every ``aero validate`` run against the targets, and the spread over the seeds."""
    body = "\n".join(av.runs_table(result)) + "\n\n" + fenced(av.target_lines(result))
    return _with_header(result, source, body)


@BLOCKS.add("aero-trim", AERO_PAGE, av.SOURCE)
def aero_trim(result: dict[str, Any], source: str) -> str:
    """The trim on each database against the symbolic model."""
    return _with_header(result, source, "\n".join(av.trim_table(result)))


# ------------------------------------------------------------------ the abort landing
@BLOCKS.add("windshear-ramp", ABORT_PAGE, alt.SOURCE)
def windshear_ramp(result: dict[str, Any], source: str) -> str:
    """h_min per power-ramp width, and with the terminal path angle freed."""
    return _with_header(result, source, "\n".join(alt.ramp_table(result)))


@BLOCKS.add("windshear-mesh", ABORT_PAGE, alt.SOURCE)
def windshear_mesh(result: dict[str, Any], source: str) -> str:
    """The mesh convergence of each transcription and the cold solve."""
    return _with_header(result, source, "\n".join(alt.mesh_table(result)))


@BLOCKS.add("windshear-direct", ABORT_PAGE, alt.SOURCE)
def windshear_direct(result: dict[str, Any], source: str) -> str:
    """landing-opt against the same NLP written directly in CasADi."""
    return _with_header(result, source, "\n".join(alt.direct_table(result)))


# ------------------------------------------------------------------ guidance
@BLOCKS.add("guidance-results", "docs/guides/guidance.md", guidance_results.SOURCE)
def guidance(result: dict[str, Any], source: str) -> str:
    """The guidance Monte Carlo (``guidance_results.py``, its own format)."""
    return guidance_results.render(result, source)


# ------------------------------------------------------------------ JSBSim validation
@BLOCKS.add("validation-runs", VALIDATION_PAGE, vr.SOURCE)
def validation_runs(result: dict[str, Any], source: str) -> str:
    """The solves the replays fly: one per aero database."""
    return _with_header(result, source, "\n".join(vr.run_lines(result)))


@BLOCKS.add("validation-replays", VALIDATION_PAGE, vr.SOURCE)
def validation_replays(result: dict[str, Any], source: str) -> str:
    """Every replay: open and closed loop, each engine command and database."""
    return _with_header(result, source, "\n".join(vr.replay_table(result)))


@BLOCKS.add("validation-inputs", VALIDATION_PAGE, vr.SOURCE)
def validation_inputs(result: dict[str, Any], source: str) -> str:
    """JSBSim's N2norm and elevator against the plan's; the controls interpolated linearly."""
    return _with_header(result, source, "\n".join(vr.inputs_table(result)))


@BLOCKS.add("validation-verdicts", VALIDATION_PAGE, vr.SOURCE)
def validation_verdicts(result: dict[str, Any], source: str) -> str:
    """The replays against the targets, computed from the same figures."""
    return _with_header(result, source, fenced(vr.verdict_lines(result)))


@BLOCKS.add("validation-breakdown", VALIDATION_PAGE, vr.SOURCE)
def validation_breakdown(result: dict[str, Any], source: str) -> str:
    """The open-loop error, one model difference per row."""
    return _with_header(result, source, "\n".join(vr.breakdown_table(result)))


@BLOCKS.add("validation-coefficients", VALIDATION_PAGE, vr.SOURCE)
def validation_coefficients(result: dict[str, Any], source: str) -> str:
    """The aero database's error per coefficient."""
    return _with_header(result, source, "\n".join(vr.coefficients_table(result)))


@BLOCKS.add("validation-gains", VALIDATION_PAGE, vr.SOURCE)
def validation_gains(result: dict[str, Any], source: str) -> str:
    """The closed loop per gain set."""
    return _with_header(result, source, "\n".join(vr.gains_table(result)))


@BLOCKS.add("validation-latitude", VALIDATION_PAGE, vr.SOURCE)
def validation_latitude(result: dict[str, Any], source: str) -> str:
    """Apparent gravity and the still-air glide per replay latitude."""
    return _with_header(result, source, "\n".join(vr.latitude_table(result)))


# ------------------------------------------------------------------ the survivability atlas
@BLOCKS.add("atlas-tiny", ATLAS_PAGE, at.SOURCES["tiny"])
def atlas_tiny(result: dict[str, Any], source: str) -> str:
    """The tiny scenario's atlas of the tests: the boundary per line."""
    return _with_header(result, source, "\n".join(at.tiny_lines(result)))


@BLOCKS.add("atlas-default", ATLAS_PAGE, at.SOURCES["default"])
def atlas_default(result: dict[str, Any], source: str) -> str:
    """The default scenario's atlas: J, acc_max, margins and the boundary per line."""
    return _with_header(result, source, "\n".join(at.default_table(result)))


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
