"""``landing-opt aero build|validate|plot``: the Kriging aerodynamic database on the CLI.

Thin: parses, calls :mod:`ocp.aero.build` (the study of :mod:`ocp.aero`), prints.
Registered in :mod:`moo.cli.app` (see :func:`register`).  Angles are in degrees on the
command line.  ``--json`` prints one JSON object on the last stdout line.  Bad options are
reported on one stderr line with exit status 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from moo.cli.common import (
    Common,
    add_json_options,
    fail,
    finite_float,
    folder_problem,
    human,
    int_at_least,
    print_json,
)

__all__ = ["register", "validation_json"]

_COEFFS = ("CL", "CD", "Cm")
_VALIDATE_KEYS = (
    "loo_rmse_pct",
    "grid_rmse_pct",
    "grid_max_err_pct",
    "cond",
    "trajectory_rmse_pct",
    "trajectory_max_err_pct",
)


def _add_source_options(sp: argparse.ArgumentParser) -> None:
    g = sp.add_argument_group("exact source")
    g.add_argument(
        "--source",
        choices=("jsbsim", "datcom", "csv"),
        default="jsbsim",
        help="exact aerodynamic source (default jsbsim: JSBSim's 737)",
    )
    g.add_argument("--file", default=None, help="DATCOM output (for006) or CSV table")
    g.add_argument(
        "--mach",
        type=finite_float(0.0, lo_open=True),
        default=None,
        help="DATCOM case Mach / constant Mach of a CSV without a mach column",
    )
    g.add_argument("--aircraft", default="737", help="JSBSim aircraft (default 737)")
    g.add_argument("--jsbsim-root", default=None, help="JSBSim root folder (default: wheel)")
    g.add_argument(
        "--alpha-range",
        type=finite_float(),
        nargs=2,
        metavar=("LO", "HI"),
        default=None,
        help="alpha sub-range, deg (DATCOM default -16 19)",
    )
    g.add_argument(
        "--delta-range",
        type=finite_float(),
        nargs=2,
        metavar=("LO", "HI"),
        default=None,
        help="elevator sub-range, deg (DATCOM default -30 30)",
    )
    b = sp.add_argument_group("database build")
    b.add_argument("--n-initial", type=int, default=30, help="Latin hypercube size (30)")
    b.add_argument("--n-max", type=int, default=60, help="sample budget (60)")
    b.add_argument("--k", type=int, default=5, help="infill points per round (5)")
    b.add_argument(
        "--target", type=float, default=0.5, help="stop at this LOO RMSE, %% of range (0.5)"
    )
    b.add_argument("--seed", type=int, default=0, help="seed (0)")
    b.add_argument("--kernel", choices=("auto", "gaussian", "matern52"), default="auto")
    b.add_argument(
        "--warp",
        choices=("auto", "none"),
        default="auto",
        help="hinge features at the source's table breakpoints (auto) or raw inputs (none)",
    )
    b.add_argument(
        "--gradient",
        choices=("auto", "on", "off"),
        default="auto",
        help="gradient-enhanced Kriging on the source's exact derivatives (DATCOM): per "
        "output where its LOO error is lower (auto), for every output (on), never (off)",
    )
    b.add_argument("--rebuild", action="store_true", help="build even if cached")
    b.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    b.add_argument(
        "--cache-dir",
        default=None,
        help="cache folder (default $LANDING_OPT_CACHE/aero or ~/.cache/...)",
    )
    add_json_options(sp)


def _source(args: argparse.Namespace) -> Any:
    """``(source, box)`` of the options (:func:`ocp.aero.build.make_source`)."""
    from ocp.aero.build import make_source  # lazy (see moo.cli)

    return make_source(
        args.source,
        args.file,
        mach=args.mach,
        alpha_range_deg=args.alpha_range,
        delta_range_deg=args.delta_range,
        aircraft=args.aircraft,
        root=args.jsbsim_root,
    )


def _check_folders(args: argparse.Namespace) -> None:
    """Refuse, before any build, a ``--cache-dir`` or ``--out`` that cannot be a folder."""
    for option, path in (("--cache-dir", args.cache_dir), ("--out", getattr(args, "out", None))):
        problem = None if path is None else folder_problem(path)
        if problem is not None:
            raise ValueError(f"{option} {path}: {problem}")


def _database(args: argparse.Namespace, source: Any, box: Any) -> Any:
    """The database of the options, built or read from the cache, progress on stderr."""
    from tqdm import tqdm  # lazy (see moo.cli)

    from ocp.aero.base import gradient_use
    from ocp.aero.build import get_database
    from ocp.aero.database import DatabaseSettings

    _check_folders(args)
    # the build settings' own checks, before the (long) build
    settings = DatabaseSettings(
        args.n_initial,
        args.n_max,
        args.k,
        args.target,
        args.seed,
        args.kernel,
        args.warp,
        args.gradient,
    )
    gradient_use(source, args.gradient)  # "on" needs a source with exact derivatives

    rounds = 1 + math.ceil(max(args.n_max - args.n_initial, 0) / max(args.k, 1))
    with tqdm(
        total=rounds, desc="aero database", unit="round", file=sys.stderr, disable=None, leave=False
    ) as bar:

        def progress(rec: Any) -> None:
            bar.update(1)
            bar.set_postfix(n=rec.n_samples, loo=f"{max(rec.loo_rmse_pct):.3g}%")

        return get_database(
            source,
            settings,
            box=box,
            cache=not args.no_cache,
            rebuild=args.rebuild,
            directory=args.cache_dir,
            progress=progress,
        )


def _run(fn: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """``fn`` reporting a ``ValueError`` on one stderr line with exit status 2."""

    def wrapped(args: argparse.Namespace) -> int:
        try:
            return fn(args)
        except ValueError as exc:
            return fail("landing-opt aero: error", exc)

    return wrapped


def _output_json(db: Any, i: int) -> dict:
    """``aero build --json`` figures of output ``i``: LOO, cond(R), nugget, the model that
    predicts it, and, when both were fitted, each model's LOO RMSE."""
    out = {
        "loo_rmse_pct": db.loo_rmse_pct[i],
        "loo_max_pct": db.loo_max_pct[i],
        "cond": db.condition_number[i],
        "nugget": db.nugget[i],
        "model": db.output_models[i],
    }
    if db.selection is not None:
        out["loo_rmse_pct_by_model"] = {n: v[i] for n, v in db.selection.loo_rmse_pct.items()}
    return out


def cmd_build(args: argparse.Namespace) -> int:
    """Build (or load) the database and print its CV figures."""
    from ocp.aero.cache import database_path  # lazy (see moo.cli)

    source, box = _source(args)
    db = _database(args, source, box)
    path = None if args.no_cache else database_path(db.key, args.cache_dir)
    if human(args):
        print(db.summary())
        print(f"cache file: {path}" if path else "not cached (--no-cache)")
    if args.json:
        print_json(
            {
                "source": db.source_name,
                "n_samples": db.n_samples,
                "key": db.key,
                "path": None if path is None else str(path),
                "build_time_s": db.build_time_s,
                "stop_reason": db.stop_reason,
                "outputs": {c: _output_json(db, i) for i, c in enumerate(_COEFFS)},
            }
        )
    return 0


def validation_json(report: dict) -> dict:
    """The ``aero validate --json`` object from :func:`ocp.aero.validation.validate_database`."""
    outputs = report["outputs"]
    return {
        "source": report["source"],
        "n_samples": report["n_samples"],
        "outputs": {
            c: {k: outputs[c][k] for k in _VALIDATE_KEYS if k in outputs[c]} for c in _COEFFS
        },
        "envelope_points": report.get("envelope_points"),
    }


def cmd_validate(args: argparse.Namespace) -> int:
    """Compare the database with its exact source on a dense alpha x delta_e grid and
    along the default optimum's flown envelope (or ``--envelope CSV``)."""
    from ocp.aero.validation import validate_database
    from ocp.landing.envelope import default_envelope, envelope_from_csv  # lazy (see moo.cli)

    if args.envelope is not None and not Path(args.envelope).is_file():
        raise ValueError(f"--envelope {args.envelope}: file not found")
    source, box = _source(args)
    lo, hi = (box or source.box).mach
    for m in args.machs or ():
        if not lo - 1e-12 <= m <= hi + 1e-12:
            raise ValueError(f"--machs {m:g}: outside the database's Mach range [{lo:g}, {hi:g}]")
    db = _database(args, source, box)
    envelope = default_envelope() if args.envelope is None else envelope_from_csv(args.envelope)
    rep = validate_database(db, source, n_grid=args.n_grid, machs=args.machs, envelope=envelope)
    if human(args):
        print(
            f"{rep['source']}: {rep['n_samples']} samples; {args.n_grid}x{args.n_grid} grid "
            f"at Mach {', '.join(f'{m:.3g}' for m in rep['machs'])} (% of range)"
        )
        print(f"trajectory: {rep['envelope_points']} points of the flown envelope")
        print(
            f"{'':4s}{'LOO RMSE':>10s}{'LOO max':>10s}{'grid RMSE':>11s}{'grid max':>10s}"
            f"{'traj RMSE':>11s}{'traj max':>10s}{'cond(R)':>10s}"
        )
        for c in _COEFFS:
            o = rep["outputs"][c]
            print(
                f"{c:4s}{o['loo_rmse_pct']:10.3f}{o['loo_max_pct']:10.3f}"
                f"{o['grid_rmse_pct']:11.3f}{o['grid_max_err_pct']:10.3f}"
                f"{o['trajectory_rmse_pct']:11.3f}{o['trajectory_max_err_pct']:10.3f}"
                f"{o['cond']:10.2e}"
            )
    if args.json:
        print_json(validation_json(rep))
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    """LOO, error-map and coefficient-curve figures into ``--out``."""
    from ocp.aero.plots import (  # lazy (see moo.cli)
        plot_coefficient_curves,
        plot_database_loo,
        plot_error_map,
    )

    source, box = _source(args)
    db = _database(args, source, box)
    out = Path(args.out)
    paths = {k: out / f"aero_{k}.{args.format}" for k in ("loo", "error_map", "curves")}
    plot_database_loo(db, paths["loo"])
    plot_error_map(db, source, paths["error_map"], n_grid=args.n_grid)
    plot_coefficient_curves(db, source, paths["curves"])
    paths = {k: str(v) for k, v in paths.items()}
    if human(args):
        print("wrote " + ", ".join(paths.values()))
    if args.json:
        print_json({"source": db.source_name, "n_samples": db.n_samples, "files": paths})
    return 0


def register(subparsers: Any, common: Common) -> None:
    """Add ``aero build|validate|plot`` to the ``landing-opt`` subparsers.

    ``common`` (the scenario positional and --json of other commands) is not used: the
    database does not depend on a scenario.
    """
    ap = subparsers.add_parser("aero", help="Kriging aerodynamic database (build, validate, plot)")
    asub = ap.add_subparsers(dest="aero_command", required=True)
    sp = asub.add_parser("build", help="build the database (or load it from the cache)")
    _add_source_options(sp)
    sp.set_defaults(func=_run(cmd_build))
    sp = asub.add_parser("validate", help="grid and LOO errors against the exact source")
    _add_source_options(sp)
    sp.add_argument("--n-grid", type=int_at_least(2), default=50, help="grid points per axis (50)")
    sp.add_argument(
        "--machs",
        type=finite_float(0.0, lo_open=True),
        nargs="+",
        default=None,
        help="Mach numbers of the grids (default: middle of the box)",
    )
    sp.add_argument(
        "--envelope",
        default=None,
        metavar="CSV",
        help="trajectory CSV (e.g. RUN/solution.csv) whose flown (alpha, mach, delta_e) the "
        "trajectory errors are taken along (default: the default scenario's optimum)",
    )
    sp.set_defaults(func=_run(cmd_validate))
    sp = asub.add_parser("plot", help="LOO, error-map and coefficient-curve figures")
    _add_source_options(sp)
    sp.add_argument("--out", default="runs/aero", help="output folder (default runs/aero)")
    sp.add_argument("--format", choices=("png", "svg"), default="png")
    sp.add_argument(
        "--n-grid", type=int_at_least(2), default=50, help="error-map grid points per axis"
    )
    sp.set_defaults(func=_run(cmd_plot))
