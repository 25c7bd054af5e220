"""The survivability atlas: the measured figures of ``docs/guides/atlas.md``.

Runs :func:`moo.studies.atlas.run_atlas` (what ``landing-opt atlas`` runs) on one worker,
with the boundary NLP, and writes what it gives as one result file per atlas::

    python benchmarks/atlas_tables.py --atlas tiny|default [--work DIR] [--figure PNG]
        [--json-out FILE]

* ``tiny``: the tests' tiny scenario (``tests/conftest.py``, ``TINY``: analytic aero,
  30 s, 12 intervals) over the grid of ``tests/moo/studies/test_atlas.py`` (``GRID``);
  its result file is :data:`SOURCES` ``["tiny"]``.
* ``default``: the default scenario over :data:`DEFAULT_GRID` (``landing-opt atlas
  --grid ...``; the page's figure of the default scenario is this run's ``atlas.png``).

An atlas is recorded as its summary (the ``--json`` object without the run folder's
paths), each line's boundary NLP as its worker recorded it (the maxima from both starts,
iterations) and its points.  Run folders go to ``--work`` (default: a temporary folder,
removed afterwards); ``--figure`` copies the run's contour maps.  The tables
(:func:`tiny_lines`, :func:`default_table`) are printed at the end and rendered into the
page from the result files by ``render_results.py``.
KW m/s, X1 and XL m, acc_max m/s^2.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import ROOT, add_json_out, provenance, save  # noqa: E402

#: The result file of each atlas the page is rendered from (``--json-out`` it to renew).
SOURCES = {
    "tiny": "benchmarks/results/atlas_tiny.json",
    "default": "benchmarks/results/atlas_default.json",
}
#: Packages recorded beside ``_results.BASE_PACKAGES`` (the default aircraft is JSBSim's).
PACKAGES = ("jsbsim",)
#: The default scenario's grid: KW along the continuation axis, the burst's start X1.
DEFAULT_GRID = "KW=5:25:9,X1=0:3000:4,XL=3000:3000:1"


# ------------------------------------------------------------------ measuring
def case(name: str, work: Path) -> tuple[Any, str]:
    """The scenario and the grid of the atlas ``name`` (the tiny scenario written to
    ``work/tiny.toml`` and loaded from there, as the atlas tests do)."""
    from ocp.scenario import load_scenario

    if name == "default":
        return load_scenario(None), DEFAULT_GRID
    sys.path.insert(0, str(ROOT))
    from tests.conftest import TINY
    from tests.moo.studies.test_atlas import GRID

    path = work / "tiny.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(TINY)
    return load_scenario(path), GRID


def measure(name: str, work: Path) -> dict[str, Any]:
    """The atlas ``name`` on one worker with the boundary NLP, its run folder under
    ``work``: its grid, summary and points."""
    from moo.studies.atlas import run_atlas

    scenario, grid = case(name, work)
    print(f"{name} scenario: atlas over {grid}", flush=True)
    res = run_atlas(scenario, work / name, grid=grid, workers=1, with_boundary=True)
    summary = res.to_json()
    for key in ("run_dir", "files"):
        del summary[key]
    # each line's boundary NLP as the worker recorded it (both starts' maxima, iterations)
    nlp = []
    for rest, b in (res.nlp_boundary or {}).items():
        at = {
            n: float(a[i])
            for n, a, i in zip(res.grid.names[1:], res.grid.axes[1:], rest, strict=True)
        }
        nlp.append({"at": at, "nlp": b})
    summary_nlp = sorted(nlp, key=lambda r: tuple(r["at"].values()))
    return {
        "atlas": name,
        "grid": grid,
        "summary": summary,
        "boundary_nlp": summary_nlp,
        "points": [p.to_json() for p in res.points],
    }


# ------------------------------------------------------------------ the tables
def _span(values: Sequence[float]) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.0f}" if lo == hi else f"{lo:.0f}-{hi:.0f}"


def _lines_of(result: Mapping[str, Any]) -> dict[float, list[Mapping[str, Any]]]:
    """The points of each continuation line (by the second parameter's value), from the
    weakest to the strongest value of the first."""
    first, second = list(result["summary"]["grid"])[:2]
    lines: dict[float, list[Mapping[str, Any]]] = {}
    for p in result["points"]:
        lines.setdefault(p["values"][second], []).append(p)
    return {k: sorted(v, key=lambda p: p["values"][first]) for k, v in sorted(lines.items())}


def _overview(result: Mapping[str, Any]) -> str:
    s = result["summary"]
    return (
        f"Grid `{result['grid']}`, {s['workers']} worker: {s['solves']} solves, "
        f"{s['failed']} without an approach, survivable fraction "
        f"{s['survivable_fraction']:.3f}."
    )


def _nlp(b: Mapping[str, Any]) -> str:
    if b["KW_max_mps"] is None:
        return "-"
    return f"{b['KW_max_mps']:.1f} m/s" + (" (the key's bound)" if b.get("at_bound") else "")


def tiny_lines(result: Mapping[str, Any]) -> list[str]:
    """The tiny atlas per line (X1): how far a feasible approach exists, what the points
    without one and the warm steps cost, and the boundary NLP from each of its starts."""
    rows = {b["X1_m"]: b for b in result["summary"]["boundary"]}
    nlps = {r["at"]["X1"]: r["nlp"] for r in result["boundary_nlp"]}
    out = [
        _overview(result),
        "",
        "| X1 m | feasible up to KW | no approach: iterations | feasible warm steps: "
        "iterations | boundary NLP KW_max | its two starts ended at | NLP iterations |",
        "|---|---|---|---|---|---|---|",
    ]
    for x1, pts in _lines_of(result).items():
        feas = [p for p in pts if p["feasible"]]
        bad = [p["iterations"] for p in pts if not p["feasible"]]
        warm = [p["iterations"] for p in feas if p["warm"]]
        b, n = rows[x1], nlps.get(x1) or {}
        maxima = " and ".join(
            "failed" if m is None else f"{m:.1f} m/s" for m in n.get("maxima") or []
        )
        out.append(
            f"| {x1:g} | {max(p['values']['KW'] for p in feas):g} m/s | "
            f"{_span(bad) if bad else '-'} | {_span(warm) if warm else '-'} | {_nlp(b)} "
            f"({b['status']}) | {maxima or '-'} | {n.get('iterations', '-')} |"
        )
    return out


def default_table(result: Mapping[str, Any]) -> list[str]:
    """The default atlas per line (X1): J, acc_max and the airspeed margin at the weakest
    and the strongest KW, and the boundary NLP against the grid (its iterations: both
    starts')."""
    rows = {b["X1_m"]: b for b in result["summary"]["boundary"]}
    nlps = {r["at"]["X1"]: r["nlp"] for r in result["boundary_nlp"]}
    lines = _lines_of(result)
    first = next(iter(lines.values()))
    weak, strong = first[0]["values"]["KW"], first[-1]["values"]["KW"]
    out = [
        _overview(result),
        "",
        f"| X1 m | J at KW {weak:g} / {strong:g} | acc_max at KW {weak:g} / {strong:g} | "
        f"airspeed margin at KW {strong:g} | KW_max, grid | KW_max, boundary NLP | NLP status | "
        "NLP iterations |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def fig(p: Mapping[str, Any], key: str, fmt: str) -> str:
        return fmt.format(p[key]) if p["feasible"] else "-"

    for x1, pts in lines.items():
        lo, hi, b = pts[0], pts[-1], rows[x1]
        grid_max = "-" if b["KW_max_grid_mps"] is None else f"{b['KW_max_grid_mps']:g} m/s"
        out.append(
            f"| {x1:g} | {fig(lo, 'J', '{:.3g}')} / {fig(hi, 'J', '{:.3g}')} | "
            f"{fig(lo, 'acc_max', '{:.2f}')} / {fig(hi, 'acc_max', '{:.2f}')} m/s^2 | "
            f"{fig(hi, 'V_margin_mps', '{:.1f}')} m/s | {grid_max} | {_nlp(b)} | "
            f"{b['status']} | {(nlps.get(x1) or {}).get('iterations', '-')} |"
        )
    return out


TABLES = {"tiny": tiny_lines, "default": default_table}


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--atlas", choices=tuple(SOURCES), help="which atlas (required)")
    ap.add_argument(
        "--work",
        type=Path,
        default=None,
        help="folder for the run folder (default: a temporary folder, removed)",
    )
    ap.add_argument(
        "--figure", type=Path, default=None, help="copy the run's atlas.png to this file"
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.atlas is None:
        ap.error(f"--atlas: give one of {', '.join(SOURCES)}")
    if args.work is not None and args.work.exists() and not args.work.is_dir():
        print(f"--work {args.work}: not a folder", file=sys.stderr)
        return 2
    prov = provenance(PACKAGES)
    with tempfile.TemporaryDirectory(prefix="atlas_tables_") as tmp:
        work = Path(tmp) if args.work is None else args.work
        result = measure(args.atlas, work)
        if args.figure is not None:
            args.figure.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(work / args.atlas / "atlas.png", args.figure)
            print(f"wrote {args.figure}", flush=True)
    print("\n" + "\n".join(TABLES[args.atlas](result)))
    save(args.json_out, "atlas_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
