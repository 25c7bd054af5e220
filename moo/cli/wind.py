"""``landing-opt wind plot``: draw the scenario's wind field.

Thin: parses, calls :func:`ocp.plots.wind.plot_wind_field` over the approach (x up to
``x0 + 1.05 airspeed duration`` with a 5 % margin before ``x0``; h from 0 to
``max(1.5 h0, 100 m)``), prints.  ``--json`` prints ``{"path", "wind"}`` on the last stdout line.
"""

from __future__ import annotations

import argparse
from typing import Any

from moo.cli.common import Common, image_path, load_scenario, print_json

__all__ = ["register", "cmd_wind_plot"]


def cmd_wind_plot(args: argparse.Namespace) -> int:
    """Draw the wind field (PNG or SVG by the suffix of ``--out``)."""
    from ocp.plots.wind import plot_wind_field  # lazy (see moo.cli)

    scenario = load_scenario(args.scenario)
    wind = scenario.wind()
    ap = scenario.approach
    x_end = ap.x0 + ap.airspeed * ap.duration * 1.05
    path = plot_wind_field(
        wind,
        x_range=(ap.x0 - 0.05 * (x_end - ap.x0), x_end),
        h_range=(0.0, max(ap.h0 * 1.5, 100.0)),
        path=args.out,
        kind=args.kind,
        glide_path=(ap.x0, ap.h0, ap.glide_slope),
    )
    if args.json:
        print_json({"path": str(path), "wind": wind.describe()})
    else:
        print(f"wrote {path}")
    return 0


def register(subparsers: Any, common: Common) -> None:
    """Add ``wind plot`` to the ``landing-opt`` subparsers."""
    wp = subparsers.add_parser("wind", help="wind-field tools")
    wsub = wp.add_subparsers(dest="wind_command", required=True)
    sp = wsub.add_parser("plot", help="draw the scenario's wind field (PNG or SVG)")
    common(sp)
    sp.add_argument(
        "--out", default="runs/wind.png", type=image_path, help="output file (.png or .svg)"
    )
    sp.add_argument("--kind", choices=("quiver", "streamlines"), default="streamlines")
    sp.set_defaults(func=cmd_wind_plot)
