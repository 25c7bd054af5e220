"""The weighted sweep of the default scenario on two meshes, measured on the ruler: the
figures of ``docs/guides/moo.md`` (the anchors' normalization, the back-off of the bound
and the choice of the mesh).

For each mesh of :data:`MESHES` the default scenario (``[ocp] intervals = N``) runs
``landing-opt sweep --kind weighted --points 21`` (:func:`moo.studies.runs.run_study`,
method ``weighted-sweep``, one worker): the three anchors at the trimmed approach, then
21 weights from 1 down to 1e-3, each solve re-flown on the ruler
(:mod:`ocp.landing.ruler`) with its bound backed off where the fine grid exceeds it.
Every evaluation's ruler and collocation figures are written as one result file::

    python benchmarks/ruler_mesh.py [--work DIR] [--json-out FILE]

Run folders go to ``--work`` (default: a temporary folder, removed afterwards).  The
tables (:func:`sweep_lines`, :func:`backoff_lines`, :func:`mesh_table`) are printed at
the end and rendered into the page from the result file by ``render_results.py``.
J -, accelerations m/s^2.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/ruler_mesh.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim", "pymoo")
#: Mesh intervals N of the sweeps.
MESHES = (50, 100)
#: Weights of the sweep (``weight_grid``: 1 down to 1e-3).
POINTS = 21
#: Weights the mesh table shows (the sweep's nearest).
TABLE_WEIGHTS = (1.0, 0.95, 0.85)
#: The weight of the sweep whose point the page names (the sweep's nearest).
MIDDLE_WEIGHT = 0.5


# ------------------------------------------------------------------ measuring
def scenario(intervals: int) -> Any:
    """The default scenario on a mesh of ``intervals`` intervals."""
    import tomllib

    from ocp.scenario import default_scenario_path, scenario_from_dict

    path = default_scenario_path()
    doc = tomllib.loads(path.read_text())
    doc.setdefault("ocp", {})["intervals"] = intervals
    return scenario_from_dict(doc, str(path))


def sweep(intervals: int, out: Path) -> dict[str, Any]:
    """The weighted sweep on one mesh: its summary and every evaluation."""
    from moo.evaluations.run_store import RunStore
    from moo.studies.runs import run_study

    s = run_study(scenario(intervals), "weighted-sweep", out, workers=1, plots=False, points=POINTS)
    with RunStore.open(out) as store:
        records = sorted(store.records(), key=lambda r: (r.generation, r.key))
    keep = (
        "w",
        "eps",
        "J_ocp",
        "acc_max_ocp",
        "acc_excess",
        "bound_excess_first",
        "bound_excess",
        "backoff_rounds",
        "ruler_feasible",
    )
    return {
        "intervals": intervals,
        "anchors": s.summary["anchors"],
        "evaluations": [
            {
                "key": r.key,
                "J": r.J,
                "acc_max": r.acc_max,
                "status": r.status,
                "success": r.success,
                "iterations": r.iterations,
                **{k: r.extra.get(k) for k in keep},
            }
            for r in records
        ],
    }


def measure(work: Path) -> dict[str, Any]:
    """Every figure of the page (see the module docstring)."""
    meshes = []
    for n in MESHES:
        print(f"weighted sweep, N = {n}", flush=True)
        meshes.append(sweep(n, work / f"N{n}"))
    return {"points": POINTS, "meshes": meshes}


# ------------------------------------------------------------------ the tables
def _points(mesh: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    return [e for e in mesh["evaluations"] if e["key"].startswith("w-")]


def _nearest(points: Sequence[Mapping[str, Any]], w: float) -> Mapping[str, Any]:
    return min(points, key=lambda e: abs(e["w"] - w))


def _monotone(v: np.ndarray, rising: bool) -> bool:
    d = np.diff(v)
    return bool(np.all(d >= 0) if rising else np.all(d <= 0))


def sweep_lines(result: Mapping[str, Any]) -> list[str]:
    """The sweep on each mesh: solved and non-dominated points, J and acc_max from the
    first weight to the last and whether each is monotone in w, the middle point."""
    from moo.metrics.fronts import pareto_mask

    yes = {True: "yes", False: "no"}
    lines = []
    for m in result["meshes"]:
        pts = _points(m)
        ok = [e for e in pts if e["success"]]
        F = np.array([[e["J"], e["acc_max"]] for e in ok], float)
        front = F[pareto_mask(F)]
        distinct = len(np.unique(np.round(front, 4), axis=0))
        J, acc = F[:, 0], F[:, 1]  # w falling
        mid = _nearest(ok, MIDDLE_WEIGHT)
        lines.append(
            f"N = {m['intervals']}, {len(pts)} weights from {pts[0]['w']:g} to "
            f"{pts[-1]['w']:g}: {len(ok)} solved, {len(front)} non-dominated ({distinct} "
            f"distinct); J from {J[0]:.2f} to {J[-1]:.2f} (rising as w falls: "
            f"{yes[_monotone(J, True)]}), acc_max from {acc[0]:.3f} to {acc[-1]:.3f} m/s^2 "
            f"(falling: {yes[_monotone(acc, False)]}); w = {mid['w']:.3g}: J {mid['J']:.1f}, "
            f"acc_max {mid['acc_max']:.2f} m/s^2."
        )
    return lines


def backoff_lines(result: Mapping[str, Any]) -> list[str]:
    """The anchors' acceleration on the ruler against the collocation points: the J-only
    solve (no bound to enforce) and the acc-only solve before and after its back-off."""
    lines = []
    for m in result["meshes"]:
        ev = {e["key"]: e for e in m["evaluations"]}
        aJ, aA = ev["anchor-J"], ev["anchor-acc"]
        lines.append(
            f"N = {m['intervals']}: J-only, ruler acc_max {100 * aJ['acc_excess']:+.1f} % over "
            f"the collocation points'; acc-only, {100 * aA['bound_excess_first']:+.1f} % over "
            f"its bound, {100 * aA['bound_excess']:+.1f} % after {aA['backoff_rounds']} "
            "back-off round(s)."
        )
    return lines


def mesh_table(result: Mapping[str, Any]) -> list[str]:
    """J and acc_max flown (the ruler) against planned (the collocation) at the weights
    of :data:`TABLE_WEIGHTS`, on each mesh."""
    lines = [
        "| N | w | J flown | J planned | J flown / planned | acc_max flown / planned |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for m in result["meshes"]:
        pts = _points(m)
        for w in TABLE_WEIGHTS:
            e = _nearest(pts, w)
            lines.append(
                f"| {m['intervals']} | {e['w']:.3g} | {e['J']:.3f} | {e['J_ocp']:.3f} "
                f"| {e['J'] / e['J_ocp']:.3f} | {e['acc_max']:.3f} / {e['acc_max_ocp']:.3f} |"
            )
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--work", type=Path, help="folder for the run folders (default: a temporary one)"
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.work is not None and args.work.exists() and any(args.work.iterdir()):
        ap.error(f"--work {args.work}: not empty")
    prov = provenance(PACKAGES)
    with tempfile.TemporaryDirectory(prefix="ruler-mesh-") as tmp:
        result = measure(args.work or Path(tmp))
    for lines in (sweep_lines(result), backoff_lines(result), mesh_table(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "ruler_mesh", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
