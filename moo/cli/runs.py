"""``landing-opt`` subcommands of the multiobjective layer: ``pareto``, ``baseline``,
``sweep``, ``compare``, ``report RUN`` and ``status RUN``.

Thin: parses, calls :mod:`moo.studies.runs` (:mod:`moo.studies.compare` for ``compare``,
:mod:`moo.studies.report` for ``report``), prints.  Registered in :mod:`moo.cli.app` (see
:func:`register`).  With ``--json`` the last line of stdout is one JSON object; progress
bars go to stderr.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from typing import Any

from moo.cli.common import (
    Common,
    SupportsJson,
    add_executor_options,
    add_json_options,
    fail,
    human,
    json_dict,
    load_scenario,
    print_json,
)

__all__ = ["register"]


def _print(args: argparse.Namespace, obj: dict[str, Any], lines: str) -> None:
    """``lines`` for humans, ``obj`` as the JSON line (NumPy numbers as floats)."""
    if human(args):
        print(lines)
    if args.json:
        print_json(obj, default=float)


#: The budget defaults of the scenario's ``[moo]`` table (``moo.studies.settings.RunSettings``;
#: written out here so that ``--help`` needs no import; a test compares them).
BUDGET_DEFAULTS = {"seed": 0, "pop": 16, "generations": 6, "evaluations": 0}
GA_CONTROL_DEFAULTS = {"ga_pop": 100, "ga_generations": 100}


def _budget(sp: argparse.ArgumentParser, out_default: str) -> None:
    d, g = BUDGET_DEFAULTS, GA_CONTROL_DEFAULTS
    sp.add_argument(
        "--evaluations",
        type=int,
        default=None,
        help=f"model evaluation budget (default: [moo] evaluations, {d['evaluations']} ="
        " pop x generations)",
    )
    sp.add_argument(
        "--generations",
        type=int,
        default=None,
        help=f"GA generations / rounds (default: [moo] generations, {d['generations']};"
        f" ga-control: ga_generations, {g['ga_generations']})",
    )
    sp.add_argument(
        "--pop",
        type=int,
        default=None,
        help=f"population size (default: [moo] pop, {d['pop']}; ga-control: ga_pop, {g['ga_pop']})",
    )
    sp.add_argument(
        "--seed", type=int, default=None, help=f"random seed (default: [moo] seed, {d['seed']})"
    )
    sp.add_argument("--out", default=out_default, help=f"run folder (default {out_default})")
    add_executor_options(sp, workers_type=int)
    sp.add_argument("--no-wind", action="store_true", help="still air (wind scale 0)")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "evaluations": args.evaluations,
        "generations": args.generations,
        "pop": args.pop,
        "seed": args.seed,
        "wind_scale": 0.0 if args.no_wind else None,
        "points": getattr(args, "points", None),
        "exact_starts": getattr(args, "starts", None),
        "exact_front": False if getattr(args, "no_exact", False) else None,
    }


def _human(s: dict[str, Any]) -> str:
    """The one line about a finished study (its summary)."""
    return (
        f"{s['method']}: {s['evaluations_total']} evaluations ({s['evaluations_new']} new, "
        f"{s['failed']} failed), {s['n_pareto']} non-dominated, hypervolume "
        f"{s['hypervolume']:.4f}, {s['wall_s']:.1f} s; run folder {s['run_dir']}"
    )


#: The methods of each subcommand (``--method``), by their registry names
#: (:data:`moo.methods.registry.METHODS`, the names of ``moo.run_study``): written out
#: here so that ``--help`` needs no import; a test compares them with the registry.  Each
#: subcommand also continues (``--resume``) the runs of its methods.
COMMAND_METHODS = {
    "pareto": ("ocp-nsga2", "exact"),
    "baseline": ("ga-baseline", "ga-kriging", "ga-control"),
    "sweep": ("eps-sweep", "weighted-sweep"),
}
#: The short names ``--method`` (and ``sweep --kind``) took before, still accepted.
METHOD_ALIASES = {
    "nsga2": "ocp-nsga2",
    "plain": "ga-baseline",
    "kriging": "ga-kriging",
    "control": "ga-control",
    "epsilon": "eps-sweep",
    "weighted": "weighted-sweep",
}
_RESUMES = COMMAND_METHODS
_RESUMED_BY = {m: cmd for cmd, methods in _RESUMES.items() for m in methods}


def _run(args: argparse.Namespace, method: str) -> int:
    """Run (or ``--resume``) the study of ``method``; print its summary."""
    from moo.evaluations.run_store import StoreError  # lazy (see moo.cli)
    from moo.studies.runs import load_settings, resume_study, run_study
    from ocp.config import ConfigError

    progress = not args.no_progress
    result: Mapping[str, Any] | SupportsJson
    try:
        if getattr(args, "resume", None):
            saved = load_settings(args.resume).method
            if saved not in _RESUMES.get(args.command, (saved,)):
                other = _RESUMED_BY.get(saved, "?")
                return fail(
                    "landing-opt",
                    f"--resume {args.resume}: a run of {saved!r}, not "
                    f"of '{args.command}'; continue it with landing-opt {other} "
                    f"--resume {args.resume}",
                )
            result = resume_study(args.resume, args.workers, args.scheduler, progress)
        else:
            scenario = load_scenario(args.scenario)
            result = run_study(
                scenario,
                method,
                args.out,
                args.workers,
                args.scheduler,
                progress,
                **_overrides(args),
            )
    except ConfigError:
        raise
    except (StoreError, ValueError) as exc:
        return fail("landing-opt", exc)
    except KeyboardInterrupt:
        print(
            f"landing-opt: interrupted; continue with --resume {args.resume or args.out}",
            file=sys.stderr,
        )
        raise
    s = json_dict(result)
    lines = _human(s)
    if s.get("exact_run_dir"):
        lines += (
            f"\nexact front: {s['exact_run_dir']}; IGD of this run to it "
            f"{s['igd_to_exact']:.4f}, {len(s['dominating_exact'] or [])} designs dominate it"
        )
    if "front_acc_max_at_start" in s:
        lines += f"\nfront designs with acc_max in the first second: {s['front_acc_max_at_start']}"
    _print(args, s, lines)
    return 0


def _method(args: argparse.Namespace, default: str) -> str:
    """The registry name of the subcommand's ``--method`` (an alias resolved)."""
    name = getattr(args, "method", None) or default
    return METHOD_ALIASES.get(name, name)


def cmd_pareto(args: argparse.Namespace) -> int:
    """``pareto``: NSGA-II with the OCP in the loop, or the exact front."""
    return _run(args, _method(args, "ocp-nsga2"))


def cmd_baseline(args: argparse.Namespace) -> int:
    """``baseline``: the paper's GA (plain, or on a Kriging model), or the GA with the
    OCP's freedom (``--method ga-control``)."""
    return _run(args, "ga-kriging" if args.kriging else _method(args, "ga-baseline"))


def cmd_sweep(args: argparse.Namespace) -> int:
    """``sweep``: epsilon-constraint or weighted-sum sweep (``--method``, or ``--kind``)."""
    return _run(args, _method(args, METHOD_ALIASES[args.kind]))


def _choices(command: str) -> tuple[str, ...]:
    """``--method`` choices of ``command``: its registry names, then their aliases."""
    names = COMMAND_METHODS[command]
    return (*names, *(a for a, m in METHOD_ALIASES.items() if m in names))


def _compare_lines(c: dict[str, Any], out: str) -> list[str]:
    """The table of one strength's comparison ``c`` (the object of today's ``compare``)."""
    head = f"{'method':<12}{'HV median':>10}{'HV IQR':>17}{'HV raw':>8}{'HV@wall':>8}"
    lines = [head + f"{'IGD exact':>10}{'evals':>8}{'wall_s':>8}{'n_pareto':>9}"]
    for m, d in c["methods"].items():
        q1, q3 = d["hypervolume_iqr"]
        at = d["hypervolume_at_equal_wall"]
        gap = d["igd_to_exact"]
        lines.append(
            f"{m:<12}{d['hypervolume']:>10.4f}{f'[{q1:.4f}, {q3:.4f}]':>17}"
            f"{d['hypervolume_raw']:>8.4f}{'-' if at is None else f'{at:.4f}':>8}"
            f"{'-' if gap is None else f'{gap:.4f}':>10}{d['evaluations']:>8.0f}"
            f"{d['wall_s']:>8.1f}{d['n_pareto']:>9.0f}"
        )
    eq = c["equal_wall_s"]
    lines.append(
        f"seeds {c['seeds']}; reference point (J, acc_max) = {tuple(c['reference_point'])} "
        f"(raw: {tuple(round(v, 4) for v in c['reference_point_raw'])}); equal wall time "
        f"{'-' if eq is None else f'{eq:.1f} s'}; folder {out}"
    )
    return lines


def cmd_compare(args: argparse.Namespace) -> int:
    """``compare``: every method on one scenario at each microburst strength, several
    seeds, one table per strength."""
    from moo.evaluations.run_store import StoreError  # lazy (see moo.cli)
    from moo.studies.severities import (
        DEFAULT_SEVERITIES,
        parse_severities,
        run_severities,
        severity_folder,
    )
    from ocp.config import ConfigError

    try:
        if args.severity is not None and args.no_wind:
            raise ValueError(
                f"--severity: value {args.severity!r} given with --no-wind; "
                "allowed one of them (--no-wind is --severity 0)"
            )
        if args.severity is not None:
            severities = parse_severities(args.severity)
        else:
            severities = [0.0] if args.no_wind else list(DEFAULT_SEVERITIES)
    except ValueError as exc:
        return fail("landing-opt", exc)
    scenario = load_scenario(args.scenario)
    try:
        c = json_dict(
            run_severities(
                scenario,
                args.out,
                severities,
                args.workers,
                args.scheduler,
                not args.no_progress,
                seeds=args.seeds,
                **{**_overrides(args), "wind_scale": None},
            )
        )
    except ConfigError:
        raise
    except (StoreError, ValueError) as exc:
        return fail("landing-opt", exc)
    if "by_severity" not in c:
        _print(args, c, "\n".join(_compare_lines(c, args.out)))
        return 0
    lines: list[str] = []
    for key, one in c["by_severity"].items():
        lines.append(f"severity {key} (wind x{key}):")
        lines += _compare_lines(one, str(severity_folder(args.out, float(key))))
    _print(args, c, "\n".join(lines))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    """``report RUN``: the HTML report of a run folder of any kind
    (:data:`moo.studies.report.KINDS`); a folder that is none: one line, status 2."""
    from moo.evaluations.run_store import StoreError  # lazy (see moo.cli)
    from moo.studies.report import write_report

    try:
        path = write_report(args.run, args.output)
    except StoreError as exc:
        return fail("landing-opt", exc)
    _print(args, {"run_dir": args.run, "report": str(path)}, f"wrote {path}")
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    """``status RUN``: progress of a run folder."""
    from moo.evaluations.run_store import StoreError  # lazy (see moo.cli)
    from moo.studies.runs import run_status

    try:
        s = json_dict(run_status(args.run))
    except StoreError as exc:
        return fail("landing-opt", exc)
    _print(
        args,
        s,
        f"{s['method']}: {s['evaluations_done']} evaluations done, "
        f"{s['failed']} failed, {'finished' if s['finished'] else 'not finished'}",
    )
    return 0


def register(sub: Any, common: Common) -> None:
    """Add the subcommands to the ``landing-opt`` parser's ``sub`` (subparsers action)."""
    sp = sub.add_parser(
        "pareto",
        help="NSGA-II over the initial conditions and the weight, "
        "optimal control problem in the loop",
    )
    common(sp)
    _budget(sp, "runs/pareto")
    sp.add_argument(
        "--method",
        choices=_choices("pareto"),
        default="ocp-nsga2",
        help="ocp-nsga2 (default; alias nsga2): NSGA-II, OCP in the loop; exact: design "
        "variables in the NLP, epsilon-constraint continuation (the names of "
        "moo.run_study)",
    )
    sp.add_argument("--points", type=int, default=None, help="points of the exact front (50)")
    sp.add_argument(
        "--starts", type=int, default=None, help="starting designs of each exact end (1)"
    )
    sp.add_argument(
        "--no-exact",
        action="store_true",
        help="nsga2: do not compute the exact front in RUN/exact",
    )
    sp.add_argument("--resume", metavar="RUN", default=None, help="continue the run in RUN")
    sp.set_defaults(func=cmd_pareto)

    sp = sub.add_parser("baseline", help="the paper's GA on fixed-control simulations")
    common(sp)
    _budget(sp, "runs/baseline")
    sp.add_argument(
        "--method",
        choices=_choices("baseline"),
        default="ga-baseline",
        help="ga-baseline (default; alias plain): the paper's fixed-control GA; "
        "ga-kriging (kriging): its Kriging-EI variant; ga-control (control): NSGA-II "
        "over design and elevator/throttle knots (the names of moo.run_study)",
    )
    sp.add_argument("--kriging", action="store_true", help="same as --method ga-kriging")
    sp.add_argument("--resume", metavar="RUN", default=None, help="continue the run in RUN")
    sp.set_defaults(func=cmd_baseline)

    sp = sub.add_parser("sweep", help="epsilon-constraint (or weighted-sum) sweep at the trim")
    common(sp)
    _budget(sp, "runs/sweep")
    sp.add_argument(
        "--method",
        choices=_choices("sweep"),
        default=None,
        help="eps-sweep (alias epsilon): epsilon-constraint; weighted-sweep (weighted): "
        "weighted sum (the names of moo.run_study; default from --kind)",
    )
    sp.add_argument(
        "--kind",
        choices=("epsilon", "weighted"),
        default="epsilon",
        help="the sweep when --method is not given (default epsilon)",
    )
    sp.add_argument(
        "--points",
        type=int,
        default=None,
        help="points of the sweep (default: [moo] sweep_points, 12)",
    )
    sp.add_argument("--resume", metavar="RUN", default=None, help="continue the run in RUN")
    sp.set_defaults(func=cmd_sweep)

    sp = sub.add_parser(
        "compare", help="all methods on one scenario, several seeds: table, overlaid fronts"
    )
    common(sp)
    _budget(sp, "runs/compare")
    sp.add_argument(
        "--seeds", type=int, default=5, help="seeds of every stochastic method (default 5)"
    )
    sp.add_argument(
        "--severity",
        default=None,
        metavar="S1,S2,...",
        help="microburst strengths (wind scale of the scenario's microburst, 0 = still "
        "air), comma-separated (default 0,0.25,0.5,1; one strength: today's single table)",
    )
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser(
        "report",
        help="self-contained HTML report of a run folder (solve, simulate, pareto, "
        "baseline, sweep, compare, guidance montecarlo, atlas)",
    )
    sp.add_argument("run", metavar="RUN")
    sp.add_argument(
        "--out",
        "--output",
        dest="output",
        default=None,
        help="HTML file to write (default RUN/report.html; --output is the same)",
    )
    add_json_options(sp)
    sp.set_defaults(func=cmd_report)

    sp = sub.add_parser("status", help="progress of a run folder")
    sp.add_argument("run", metavar="RUN")
    add_json_options(sp)
    sp.set_defaults(func=cmd_status)
