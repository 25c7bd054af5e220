"""The ``landing-opt`` command line: parses, calls the library, prints.

Every subcommand accepts an optional scenario TOML (the built-in default otherwise) and
``--json``, which prints one JSON object on the last line of stdout for scripting.
Configuration errors are printed as one line naming the key, value and allowed range,
with exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["main", "build_parser"]


def _print_json(obj: Any) -> None:
    print(json.dumps(obj, default=_jsonable))


def _jsonable(v: Any) -> Any:
    try:
        import numpy as np

        if isinstance(v, np.generic):
            return v.item()
        if isinstance(v, np.ndarray):
            return v.tolist()
    except ImportError:  # pragma: no cover
        pass
    return str(v)


def _scenario(path: str | None):
    from ocp.scenario import load_scenario

    return load_scenario(path)


def cmd_simulate(args: argparse.Namespace) -> int:
    from moo.studies.simulate import run_simulation_study

    scenario = _scenario(args.scenario)
    study = run_simulation_study(scenario, args.out, plots=not args.no_plots)
    s = study.summary
    if not args.json or args.verbose:
        print(f"scenario {s['scenario']}: {s['aircraft']}, wind {s['wind']}")
        t = s["trim"]
        print(
            f"trim: alpha {t['alpha_deg']:.2f} deg, theta {t['theta_deg']:.2f} deg, "
            f"elevator {t['elevator_rad']:.4f} rad, throttle {t['throttle']:.3f}"
        )
        print(
            f"fixed control through the wind: J = {s['J']:.1f}, "
            f"acc_max = {s['acc_max']:.3f} m/s^2, "
            f"h(tf) = {s['h_final_m']:.1f} m, max glide deviation {s['max_glide_dev_m']:.1f} m"
        )
        print(f"files in {args.out}: " + ", ".join(Path(f).name for f in study.files.values()))
    if args.json:
        _print_json(s)
    return 0


def cmd_wind_plot(args: argparse.Namespace) -> int:
    from ocp.plots.wind import plot_wind_field

    scenario = _scenario(args.scenario)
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
        _print_json({"path": str(path), "wind": wind.describe()})
    else:
        print(f"wrote {path}")
    return 0


def cmd_solve(args: argparse.Namespace) -> int:
    from moo.studies.solve import run_solve_study

    scenario = _scenario(args.scenario)
    s = run_solve_study(scenario, args.out, compare=args.compare, plots=not args.no_plots)
    if not args.json or args.verbose:
        print(
            f"{s['transcription']}: {s['status']} in {s['iterations']} iterations, "
            f"{s['solve_s']:.2f} s (build {s['build_s']:.2f} s, {s['n_variables']} variables)"
        )
        print(
            f"optimal: J = {s['J']:.2f}, acc_max = {s['acc_max']:.3f} m/s^2; fixed control: "
            f"J = {s['J_fixed_control']:.1f}, acc_max = {s['acc_max_fixed_control']:.3f} m/s^2"
        )
        print(
            f"re-simulation: max |dh| = {s['resim_max_dh_m']:.3f} m, "
            f"max |dV| = {s['resim_max_dV_mps']:.3f} m/s; files in {args.out}"
        )
    if args.json:
        keys = (
            "status",
            "J",
            "acc_max",
            "iterations",
            "solve_s",
            "resim_max_dh_m",
            "resim_max_dV_mps",
            "J_fixed_control",
            "acc_max_fixed_control",
        )
        _print_json({k: s[k] for k in keys})
    return 0 if s["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level") else 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``landing-opt`` (also used to document the CLI)."""
    p = argparse.ArgumentParser(
        prog="landing-opt",
        description="Multiobjective trajectory optimization of landing approaches "
        "through microbursts.",
    )
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp: argparse.ArgumentParser) -> None:
        sp.add_argument(
            "scenario", nargs="?", default=None, help="scenario TOML (default: built-in)"
        )
        sp.add_argument("--json", action="store_true", help="print one JSON object last")
        sp.add_argument("-v", "--verbose", action="store_true", help="human output with --json")

    sp = sub.add_parser("simulate", help="fly the trimmed approach with fixed controls")
    common(sp)
    sp.add_argument("--out", default="runs/simulate", help="output folder (default runs/simulate)")
    sp.add_argument("--no-plots", action="store_true", help="skip figures")
    sp.set_defaults(func=cmd_simulate)

    sp = sub.add_parser("solve", help="solve the landing optimal control problem")
    common(sp)
    sp.add_argument("--out", default="runs/solve", help="run folder (default runs/solve)")
    sp.add_argument(
        "--compare",
        action="store_true",
        help="also solve in still air and fly the paper's fixed control",
    )
    sp.add_argument("--no-plots", action="store_true", help="skip figures")
    sp.set_defaults(func=cmd_solve)

    wp = sub.add_parser("wind", help="wind-field tools")
    wsub = wp.add_subparsers(dest="wind_command", required=True)
    sp = wsub.add_parser("plot", help="draw the scenario's wind field (PNG or SVG)")
    common(sp)
    sp.add_argument("--out", default="runs/wind.png", help="output file (.png or .svg)")
    sp.add_argument("--kind", choices=("quiver", "streamlines"), default="streamlines")
    sp.set_defaults(func=cmd_wind_plot)

    for register in _EXTENSIONS:
        register(sub, common)
    return p


# Later subcommands (aero, solve, pareto, ...) register themselves here.
_EXTENSIONS: list[Callable[[Any, Callable[[argparse.ArgumentParser], None]], None]] = []


def _register_extensions() -> None:
    from moo.cli.aero import register as register_aero
    from moo.cli.benchmark import register as register_benchmark
    from moo.cli.runs import register as register_moo
    from moo.cli.validate import register as register_validate

    for register in (register_aero, register_benchmark, register_validate, register_moo):
        if register not in _EXTENSIONS:
            _EXTENSIONS.append(register)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``landing-opt`` console script."""
    from ocp.config import ConfigError

    _register_extensions()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"landing-opt: configuration error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("landing-opt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
