"""``landing-opt atlas``: the survivability atlas over the microburst family
(``docs/guides/atlas.md``).

Thin: parses, calls :func:`moo.studies.atlas.run_atlas`, prints.  ``--json`` prints one
JSON object on the last stdout line with the keys ``run_dir``, ``solves``, ``failed``,
``wall_s``, ``solves_per_s``, ``workers``, ``survivable_fraction`` and ``boundary``
(``[{"X1_m", "XL_m", "KW_max_mps"}, ...]`` for a KW/X1/XL grid), and more.  A malformed
grid (bad syntax, unknown parameter, count below 1, values outside the wind model's
ranges) gets one stderr line and exit status 2, before any solve.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from moo.cli.common import (
    Common,
    add_executor_options,
    fail,
    human,
    json_dict,
    load_scenario,
    print_json,
)

__all__ = ["register", "cmd_atlas"]

DEFAULT_GRID = "KW=5:25:9,X1=0:3000:7,XL=1000:6000:6"


def cmd_atlas(args: argparse.Namespace) -> int:
    """Run or resume the atlas; print its summary."""
    from moo.studies.atlas import run_atlas  # lazy (see moo.cli)
    from ocp.config import ConfigError

    if args.resume and args.scenario:
        return fail(
            "landing-opt atlas",
            f"--resume {args.resume} uses the run's own scenario; do not give {args.scenario}",
        )
    try:
        scenario = None if args.resume else load_scenario(args.scenario)
        res = run_atlas(
            scenario,
            args.resume or args.out,
            grid=None if args.resume else (args.grid or DEFAULT_GRID),
            objective=args.objective,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=bool(args.resume),
            progress=not args.no_progress,
            with_boundary=not args.no_boundary,
            stop_at_infeasible=args.stop_at_infeasible,
            slice_at=args.slice,
        )
    except ConfigError:
        raise  # main() reports it with its key and range
    except ValueError as exc:
        return fail("landing-opt atlas", exc)
    except KeyboardInterrupt:
        print(
            "landing-opt: interrupted; every finished line is stored; continue with "
            f"--resume {args.resume or args.out}",
            file=sys.stderr,
        )
        raise
    s = json_dict(res)
    if human(args):
        rate = s["solves_per_s"]
        print(
            f"atlas: {s['solves']} solves, {s['failed']} without a feasible approach, "
            f"{s['skipped']} skipped beyond an infeasible one "
            f"(survivable fraction {s['survivable_fraction']:.3f}), {s['wall_s']:.1f} s, "
            + (f"{rate:.2f} solves/s on {s['workers']} workers; " if rate else "")
            + f"run folder {s['run_dir']}"
        )
    if args.json:
        print_json(s)
    return 0


def register(subparsers: Any, common: Common) -> None:
    """Add ``atlas`` to the ``landing-opt`` subparsers."""
    sp = subparsers.add_parser(
        "atlas", help="the landing OCP over a grid of microburst parameters (survivability)"
    )
    common(sp)
    sp.add_argument(
        "--grid",
        default=None,
        help=f"name=start:stop:count,... over the wind model's parameters, SI units "
        f"(default {DEFAULT_GRID}); the first is the continuation axis",
    )
    sp.add_argument(
        "--objective",
        default="J",
        help="J (default), acc_max, or eps=VALUE (J with acc <= VALUE m/s^2)",
    )
    add_executor_options(sp)
    sp.add_argument("--out", default="runs/atlas", help="run folder (default runs/atlas)")
    sp.add_argument("--resume", metavar="RUN", default=None, help="continue the atlas in RUN")
    sp.add_argument(
        "--no-boundary",
        action="store_true",
        help="skip the boundary NLP (the boundary is then the grid's)",
    )
    sp.add_argument(
        "--stop-at-infeasible",
        action="store_true",
        help="end a line at its first point without a feasible approach (the stronger "
        "ones are recorded skipped; the boundary NLP still gives the limit)",
    )
    sp.add_argument(
        "--slice",
        metavar="NAME=VALUE",
        default=None,
        help="the figure's plane: grid values of the parameters after the first two, "
        "e.g. XL=1000 (default their middle values; with --resume of a finished run only "
        "the figure is re-drawn)",
    )
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sp.set_defaults(func=cmd_atlas)
