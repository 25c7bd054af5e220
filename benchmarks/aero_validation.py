"""The aero database against its exact source: the measured figures of
``docs/guides/aero_database.md``.

Runs what ``landing-opt aero validate [OPTIONS] --json`` runs, for each option set of
:data:`RUNS` (the command-line options it stands for are its label), and trims the
default aircraft on the database and on the exact symbolic model::

    python benchmarks/aero_validation.py [--no-cache] [--json-out FILE]

* Per run: the database of :func:`ocp.aero.build.get_database` (read from the user cache
  when built before with the same settings, as the command does; ``--no-cache`` builds
  every one), then :func:`ocp.aero.validation.validate_database` against the exact source
  on a 50 x 50 alpha x delta_e grid (at the middle Mach of the box, or at each
  ``machs``) and along the flown envelope of the default scenario's optimum
  (:func:`ocp.landing.envelope.default_envelope`, solved once): LOO, grid and trajectory
  RMSE and max errors in percent of the output's range, cond(R), samples, stop reason.
* The runs against the targets of :data:`TARGETS`.
* Trim (:func:`ocp.model.trim.trim_glide`, :data:`TRIM`) of the JSBSim 737 with each
  database of :data:`TRIM_RUNS` against the symbolic model: alpha, elevator, throttle.

The tables (:func:`accuracy_table`, :func:`runs_table`, ...) are printed at the end and
rendered into the page from the result file by ``render_results.py``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import ROOT, add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/aero_validation.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
DATCOM_FILE = ROOT.parent / "shared" / "data" / "datcom" / "B-737.out"
COEFFS = ("CL", "CD", "Cm")
#: Grid points per axis of the validation grid.
N_GRID = 50
#: The runs: ``aero validate`` options (the label) -> keyword arguments.  ``source``,
#: ``file``, ``alpha_range_deg``, ``delta_range_deg`` go to ``make_source``, ``machs`` to
#: the validation, the rest to the ``DatabaseSettings`` of ``get_database``.
RUNS: dict[str, dict[str, Any]] = {
    "(default)": {},
    "--warp none": {"warp": "none"},
    "--machs 0.15 0.225 0.3": {"machs": [0.15, 0.225, 0.3]},
    "--kernel gaussian": {"kernel": "gaussian"},
    "--kernel matern52": {"kernel": "matern52"},
    "--n-max 100 --target 0.1": {"n_max": 100, "target_loo_pct": 0.1},
    "--warp none --n-max 100": {"warp": "none", "n_max": 100},
    "--n-initial 60": {"n_initial": 60},
    "--n-initial 60 --warp none": {"n_initial": 60, "warp": "none"},
    "--alpha-range -8 12": {"alpha_range_deg": (-8.0, 12.0)},
    "--source datcom --file B-737.out": {"source": "datcom", "file": "datcom"},
    "--source datcom --file B-737.out --alpha-range -8 16 --delta-range -30 30": {
        "source": "datcom",
        "file": "datcom",
        "alpha_range_deg": (-8.0, 16.0),
        "delta_range_deg": (-30.0, 30.0),
    },
    **{f"--seed {s}": {"seed": s} for s in range(1, 6)},
}
#: The runs of the accuracy table (the others are in the table of other runs).
ACCURACY_RUNS = ("(default)", "--warp none")
#: The seeds of the default settings: seed 0 is the default run.
SEED_RUNS = ("(default)", *(f"--seed {s}" for s in range(1, 6)))
#: The runs whose database trims the aircraft.
TRIM_RUNS = (*SEED_RUNS, "--warp none")
#: Accuracy targets: output -> largest grid RMSE % (and grid max % for CD); cond(R) below.
TARGETS = {"grid_rmse_pct": {"CL": 0.1, "CD": 0.3, "Cm": 0.1}, "CD_grid_max_pct": 1.5}
COND_MAX = 1e10
#: The trim: airspeed m/s, path angle deg, height m.
TRIM = {"V_mps": 72.0, "gamma_deg": -3.0, "h_m": 300.0}


# ------------------------------------------------------------------ measuring
def _database(opts: Mapping[str, Any], cache: bool) -> tuple[Any, Any]:
    """``(database, source)`` of one run's options."""
    from ocp.aero.build import get_database, make_source
    from ocp.aero.database import DatabaseSettings

    file = str(DATCOM_FILE) if opts.get("file") == "datcom" else None
    source, box = make_source(
        opts.get("source", "jsbsim"),
        file,
        alpha_range_deg=opts.get("alpha_range_deg"),
        delta_range_deg=opts.get("delta_range_deg"),
    )
    keys = ("n_initial", "n_max", "target_loo_pct", "seed", "kernel", "warp")
    settings = DatabaseSettings(**{k: opts[k] for k in keys if k in opts})
    db = get_database(source, settings, box=box, cache=cache)
    return db, source


def validate(opts: Mapping[str, Any], envelope: Any, cache: bool) -> dict[str, Any]:
    """One run: the database's figures against its exact source."""
    from ocp.aero.validation import validate_database

    db, source = _database(opts, cache)
    rep = validate_database(db, source, n_grid=N_GRID, machs=opts.get("machs"), envelope=envelope)
    keys = (
        "loo_rmse_pct",
        "loo_max_pct",
        "grid_rmse_pct",
        "grid_max_err_pct",
        "cond",
        "trajectory_rmse_pct",
        "trajectory_max_err_pct",
    )
    return {
        "source": rep["source"],
        "n_samples": rep["n_samples"],
        "stop_reason": db.stop_reason,
        "machs": list(rep["machs"]),
        "envelope_points": rep.get("envelope_points"),
        "envelope_outside_box": rep.get("envelope_outside_box"),
        "outputs": {c: {k: rep["outputs"][c][k] for k in keys} for c in COEFFS},
    }


def trims(runs: Sequence[str], cache: bool) -> list[dict[str, Any]]:
    """The trimmed glide with each run's database against the symbolic model."""
    import numpy as np

    from ocp.aero.kriging_aero import database_aircraft
    from ocp.jsbsim.b737 import default_aircraft
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.trim import trim_glide

    base = default_aircraft()
    gamma = np.radians(TRIM["gamma_deg"])
    exact = trim_glide(LongitudinalDynamics(base), TRIM["V_mps"], gamma, TRIM["h_m"])
    out = []
    for label in runs:
        db, _ = _database(RUNS[label], cache)
        dyn = LongitudinalDynamics(database_aircraft(base, db))
        tr = trim_glide(dyn, TRIM["V_mps"], gamma, TRIM["h_m"])
        out.append(
            {
                "run": label,
                "dalpha_deg": float(np.degrees(tr.alpha - exact.alpha)),
                "ddelta_e_rad": float(tr.delta_e - exact.delta_e),
                "dthrottle": float(tr.throttle - exact.throttle),
            }
        )
    return out


def measure(cache: bool) -> dict[str, Any]:
    """Every figure of the page (see the module docstring)."""
    from ocp.landing.envelope import default_envelope

    print("solving the default scenario for its envelope", flush=True)
    envelope = default_envelope()
    runs = {}
    for label, opts in RUNS.items():
        print(f"aero validate {label}", flush=True)
        runs[label] = validate(opts, envelope, cache)
    print("trims", flush=True)
    return {
        "n_grid": N_GRID,
        "runs": runs,
        "targets": {**TARGETS, "cond_max": COND_MAX},
        "trim": {**TRIM, "runs": trims(TRIM_RUNS, cache)},
    }


# ------------------------------------------------------------------ the tables
def missed(run: Mapping[str, Any], targets: Mapping[str, Any]) -> list[str]:
    """The targets a run misses (``"CL grid RMSE"``, ``"CD grid max"``, ``"cond(R)"``)."""
    out = []
    o = run["outputs"]
    for c, lim in targets["grid_rmse_pct"].items():
        if not o[c]["grid_rmse_pct"] <= lim:
            out.append(f"{c} grid RMSE")
    if not o["CD"]["grid_max_err_pct"] <= targets["CD_grid_max_pct"]:
        out.append("CD grid max")
    if not all(o[c]["cond"] < targets["cond_max"] for c in COEFFS):
        out.append("cond(R)")
    return out


def _n(run: Mapping[str, Any]) -> str:
    return f"{run['n_samples']} ({run['stop_reason']})"


def _verdict(run: Mapping[str, Any], targets: Mapping[str, Any]) -> str:
    m = missed(run, targets)
    return "met" if not m else "missed: " + ", ".join(m)


def accuracy_table(result: Mapping[str, Any]) -> list[str]:
    """The default database and the same without warping, every figure per output."""
    d = result["runs"][ACCURACY_RUNS[0]]
    n = result["n_grid"]
    machs = ", ".join(f"{m:.3g}" for m in d["machs"])
    lines = [
        f"{d['source']}; grid {n} x {n} at Mach {machs}; trajectory: "
        f"{d['envelope_points']} points of the default optimum "
        f"({d['envelope_outside_box']} outside the box).",
        "",
        "| `aero validate` | n (stop) | output | LOO RMSE % | grid RMSE % | grid max % "
        "| trajectory RMSE % | cond(R) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label in ACCURACY_RUNS:
        run = result["runs"][label]
        for i, c in enumerate(COEFFS):
            o = run["outputs"][c]
            head = f"`{label}` | {_n(run)}" if i == 0 else " | "
            lines.append(
                f"| {head} | {c} | {o['loo_rmse_pct']:.3f} | {o['grid_rmse_pct']:.3f} | "
                f"{o['grid_max_err_pct']:.3f} | {o['trajectory_rmse_pct']:.3f} | "
                f"{o['cond']:.1e} |"
            )
    return lines


def runs_table(result: Mapping[str, Any]) -> list[str]:
    """Every run: samples, grid RMSE per output (CD with its max), the targets."""
    lines = [
        "| `aero validate` | n (stop) | CL grid RMSE % | CD grid RMSE % (max) | Cm grid RMSE % "
        "| trajectory RMSE % (largest) | targets |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, run in result["runs"].items():
        o = run["outputs"]
        traj = max(o[c]["trajectory_rmse_pct"] for c in COEFFS)
        lines.append(
            f"| `{label}` | {_n(run)} | {o['CL']['grid_rmse_pct']:.3f} | "
            f"{o['CD']['grid_rmse_pct']:.3f} ({o['CD']['grid_max_err_pct']:.2f}) | "
            f"{o['Cm']['grid_rmse_pct']:.3f} | {traj:.3f} | "
            f"{_verdict(run, result['targets'])} |"
        )
    return lines


def target_lines(result: Mapping[str, Any]) -> list[str]:
    """The targets, and the spread of the default settings over the seeds."""
    t = result["targets"]
    rm = t["grid_rmse_pct"]
    runs = [result["runs"][label] for label in SEED_RUNS]

    def span(key: str, c: str) -> str:
        v = [r["outputs"][c][key] for r in runs]
        return f"{min(v):.3f}-{max(v):.3f}"

    n = [r["n_samples"] for r in runs]
    traj = max(r["outputs"][c]["trajectory_rmse_pct"] for r in runs for c in COEFFS)
    missing = [
        f"{label} ({', '.join(missed(r, t))})"
        for label, r in zip(SEED_RUNS, runs, strict=True)
        if missed(r, t)
    ]
    return [
        f"targets: grid RMSE CL <= {rm['CL']:g} %, CD <= {rm['CD']:g} %, Cm <= {rm['Cm']:g} %; "
        f"CD grid max <= {t['CD_grid_max_pct']:g} %; cond(R) < {t['cond_max']:.0e}",
        f"default settings over seeds 0-{len(runs) - 1}: n {min(n)}-{max(n)}; grid RMSE "
        f"CL {span('grid_rmse_pct', 'CL')} %, CD {span('grid_rmse_pct', 'CD')} %, "
        f"Cm {span('grid_rmse_pct', 'Cm')} %; CD grid max {span('grid_max_err_pct', 'CD')} %; "
        f"trajectory RMSE at most {traj:.3f} %",
        "seeds missing a target: " + ("; ".join(missing) or "none"),
    ]


def trim_table(result: Mapping[str, Any]) -> list[str]:
    """The trim with each database minus the trim with the symbolic model."""
    tr = result["trim"]
    lines = [
        f"Trimmed glide at {tr['V_mps']:g} m/s, gamma {tr['gamma_deg']:g} deg, h {tr['h_m']:g} m: "
        "the JSBSim 737 with each database minus the symbolic model.",
        "",
        "| database (`aero validate` options) | alpha, deg | elevator, rad | throttle |",
        "| --- | --- | --- | --- |",
    ]
    for r in tr["runs"]:
        lines.append(
            f"| `{r['run']}` | {r['dalpha_deg']:+.2g} | {r['ddelta_e_rad']:+.2g} | "
            f"{r['dthrottle']:+.2g} |"
        )
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--no-cache",
        action="store_true",
        help="build every database (default: read the user cache, as landing-opt aero does)",
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if not DATCOM_FILE.is_file():
        print(f"{DATCOM_FILE}: no such file (the DATCOM runs need it)", file=sys.stderr)
        return 2
    prov = provenance(PACKAGES)
    result = measure(cache=not args.no_cache)
    for lines in (
        accuracy_table(result),
        runs_table(result),
        target_lines(result),
        trim_table(result),
    ):
        print("\n" + "\n".join(lines))
    save(args.json_out, "aero_validation", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
