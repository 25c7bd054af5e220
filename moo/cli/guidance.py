"""``landing-opt guidance montecarlo`` and ``landing-opt guidance fly``: feedback
guidance through unknown microbursts, flown in JSBSim (``docs/guides/guidance.md``).

Thin: parses, calls :func:`moo.studies.guidance.run_montecarlo` or
:func:`moo.studies.guidance_fly.fly_methods`, prints.  ``montecarlo --json`` prints one JSON
object on the last stdout line with the keys ``draws``, ``seed``, ``methods`` (``{name:
{"p_crash", "p_crash_ci", "p_crash_exact", "p_stabilized", "J_median", "acc_max_median",
"h_margin_p5_m", "paired_vs_nmpc", ...}}``), ``ideal_sensors``, ``nmpc_solve_ms``
(``{"median", "p95", "max"}``) and ``nmpc_fallbacks`` (and ``run_dir``, ``failed``,
``lethal_draws``, ...); a median that is infinite (half the flights or more crashed) is
``null``.  Bad input (an unknown method, no method, ``--draws`` below 1, a seed below 0, an
occupied ``--out``) gets one stderr line and exit status 2, before any flight.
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
    int_at_least,
    json_dict,
    load_scenario,
    print_json,
)

__all__ = ["register", "cmd_montecarlo", "cmd_fly"]


def _fmt(v: Any, spec: str) -> str:
    return "inf" if v is None else format(v, spec)


def cmd_montecarlo(args: argparse.Namespace) -> int:
    """Run or resume the Monte Carlo; print one line per method (or the JSON)."""
    from moo.studies.guidance import run_montecarlo  # lazy (see moo.cli)
    from ocp.config import ConfigError

    if args.resume and args.scenario:
        return fail(
            "landing-opt guidance montecarlo",
            f"--resume {args.resume} uses the run's own scenario; do not give {args.scenario}",
        )
    try:
        scenario = None if args.resume else load_scenario(args.scenario)
        res = run_montecarlo(
            scenario,
            args.resume or args.out,
            draws=args.draws,
            seed=args.seed,
            methods=args.methods,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=bool(args.resume),
            progress=not args.no_progress,
            ideal_sensors=args.ideal_sensors,
        )
    except ConfigError:
        raise  # main() reports it with its key and range
    except ValueError as exc:
        return fail("landing-opt guidance montecarlo", exc)
    except KeyboardInterrupt:
        print(
            "landing-opt: interrupted; every finished flight is stored; continue with "
            f"--resume {args.resume or args.out}",
            file=sys.stderr,
        )
        raise
    s = json_dict(res)
    if human(args):
        print(f"{s['draws']} draws (seed {s['seed']}); run folder {s['run_dir']}")
        for m, v in s["methods"].items():
            if not v.get("flights"):
                print(f"  {m:18s} no flights ({v.get('failed', 0)} failed)")
                continue
            lo, hi = v["p_crash_ci"]
            print(
                f"  {m:18s} p_crash {v['p_crash']:.3f} [{lo:.3f}, {hi:.3f}]  p_stabilized "
                f"{v['p_stabilized']:.3f}  J median {_fmt(v['J_median'], '.4g')}  acc_max "
                f"median {_fmt(v['acc_max_median'], '.3f')}  h_margin p5 "
                f"{v['h_margin_p5_m']:.1f} m"
            )
            pv = v.get("paired_vs_nmpc")
            if pv:
                jr = pv["J_ratio_median"]
                ratio = "n/a" if jr is None else f"{jr:.2f}"
                print(
                    f"  {'':18s} vs nmpc on the same draws: nmpc better {pv['nmpc_better']}, "
                    f"worse {pv['nmpc_worse']} (McNemar p = {pv['p_value']:.3g}); J ratio "
                    f"median {ratio}"
                )
        ms = s["nmpc_solve_ms"]
        if ms.get("solves"):
            print(
                f"  nmpc solves: median {ms['median']:.1f} ms, p95 {ms['p95']:.1f} ms, max "
                f"{ms['max']:.0f} ms over {ms['solves']}; {s['nmpc_fallbacks']} fallbacks"
            )
        print(f"  draws that crashed every method: {s['lethal_draws'] or 'none'}")
    if args.json:
        print_json(s)
    return 0


def cmd_fly(args: argparse.Namespace) -> int:
    """Fly one method (and the others) through one wind; print the outcomes."""
    from moo.studies.guidance_fly import fly_methods  # lazy (see moo.cli)
    from ocp.config import ConfigError

    scenario = load_scenario(args.scenario)
    try:
        res = fly_methods(
            scenario, args.method, args.out, others=args.others, draw=args.draw, seed=args.seed
        )
    except ConfigError:
        raise  # main() reports it with its key and range
    except ValueError as exc:
        return fail("landing-opt guidance fly", exc)
    s = json_dict(res)
    if human(args):
        for m, f in res.flights.items():
            what = (
                "crash: " + f["crash_reason"]
                if f["crashed"]
                else ("stabilized" if f["stabilized"] else "not stabilized")
            )
            print(
                f"  {m:18s} {what}; lowest wheel {_fmt(f['h_contact_min_m'], '.1f')} m, "
                f"lowest CG {_fmt(f['h_cg_min_m'], '.1f')} m"
            )
        print("files: " + ", ".join(s["files"]))
    if args.json:
        print_json(s)
    return 0


def _methods_text(text: str) -> str:
    if not text.strip(" ,"):
        raise argparse.ArgumentTypeError("no method given")
    return text


def register(subparsers: Any, common: Common) -> None:
    """Add ``guidance montecarlo`` and ``guidance fly`` to the ``landing-opt`` subparsers."""
    gp = subparsers.add_parser(
        "guidance", help="feedback guidance through unknown microbursts, flown in JSBSim"
    )
    gsub = gp.add_subparsers(dest="guidance_command", required=True)
    sp = gsub.add_parser("montecarlo", help="every method through the same seeded microburst draws")
    common(sp)
    sp.add_argument("--draws", type=int_at_least(1), default=None, help="draws (default 100)")
    sp.add_argument("--seed", type=int_at_least(0), default=None, help="seed (default 0)")
    sp.add_argument(
        "--methods",
        type=_methods_text,
        default=None,
        help="comma-separated methods (default all: nmpc, open-loop-optimal, robust-plan, "
        "constant-pitch, max-alpha, altitude-guidance, ground-speed, no-reaction)",
    )
    add_executor_options(sp)
    sp.add_argument(
        "--out",
        default="runs/guidance-montecarlo",
        help="run folder (default runs/guidance-montecarlo)",
    )
    sp.add_argument("--resume", metavar="RUN", default=None, help="continue the run in RUN")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sp.add_argument(
        "--ideal-sensors",
        action="store_true",
        help="perfect air data in smooth air, NMPC plans applied at once (default: air-data "
        "bias and noise, JSBSim turbulence of 15-30 kt at 20 ft, the NMPC's solve time as "
        "latency, drawn per draw)",
    )
    sp.set_defaults(func=cmd_montecarlo)

    fp = gsub.add_parser("fly", help="fly one method in JSBSim and plot it over the others")
    common(fp)
    fp.add_argument("--method", required=True, help="the method to fly")
    fp.add_argument(
        "--others",
        type=_methods_text,
        default=None,
        help="comma-separated methods to plot it over (default all)",
    )
    fp.add_argument(
        "--draw",
        type=int_at_least(0),
        default=None,
        help="fly Monte Carlo draw N (default: the scenario's own wind)",
    )
    fp.add_argument("--seed", type=int_at_least(0), default=0, help="seed of --draw (default 0)")
    fp.add_argument(
        "--out", default="runs/guidance-fly", help="output folder (default runs/guidance-fly)"
    )
    fp.set_defaults(func=cmd_fly)
