"""The landing OCP on the default scenario: the measured figures of ``docs/guides/ocp.md``.

Runs the public functions behind ``landing-opt solve --compare`` and ``landing-opt
benchmark robustness`` and the landing OCP's own solves, and writes what they give as one
result file::

    python benchmarks/ocp_guide_tables.py [--robustness 20] [--front 4] [--json-out FILE]

* The default solve (:func:`moo.studies.solve.run_solve_study` with ``compare``, as
  ``landing-opt solve --compare``): status, iterations, J, acc_max, the CVODES
  re-simulation of its controls (no JSBSim), the same OCP in still air and the paper's
  fixed trim controls flown from the same state.
* IPOPT settings on the same problem, each solved cold: the default, the adaptive barrier
  (:data:`ADAPTIVE`), and tighter tolerances (:data:`TIGHT`).
* Weight steps from the J-only optimum to each weight of :data:`WEIGHT_STEPS`: from the
  default guess, warm with the primal point alone (``LandingOCP.solve``'s policy for a
  step of ``w``) and warm with the previous multipliers too.
* The epsilon-constraint front: the J-only and the acc_max-only optima, then ``--front``
  bounds between them (:func:`moo.methods.sweep.eps_grid`), each warm-started from the
  last.
* ``--robustness`` initial conditions drawn in the design box with seed 0, each solved from
  the default guess (:func:`moo.studies.robustness.run_robustness`).
* Mesh refinement (:func:`ocp.landing.refine.solve_with_refinement`) from a coarse
  Hermite-Simpson mesh (:data:`REFINE`), symbolic 737 aerodynamics.

The tables below (:func:`solve_lines`, :func:`settings_table`, ...) are printed at the end
and rendered into the page from the result file by ``render_results.py``.  Lengths m,
speeds m/s, accelerations m/s^2, times s.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/ocp_guide.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: IPOPT settings compared with the default: label -> (``SolverOptions`` keys, raw IPOPT options).
ADAPTIVE = {"mu_strategy": "adaptive"}
TIGHT = {"tol": 1e-9, "constr_viol_tol": 1e-8}
SETTINGS: dict[str, tuple[dict[str, float], dict[str, str]]] = {
    "default (monotone barrier, tol 1e-7, constr_viol_tol 1e-6)": ({}, {}),
    "adaptive barrier": ({}, ADAPTIVE),
    "tol 1e-9, constr_viol_tol 1e-8": (TIGHT, {}),
}
#: Weights reached in one step from the J-only optimum (w = 1).
WEIGHT_STEPS = (0.9, 0.5)
#: Mesh refinement: symbolic aerodynamics, initial Hermite-Simpson intervals, rounds.
REFINE = {"aero_model": "analytic", "intervals": 15, "max_refinements": 3}


# ------------------------------------------------------------------ measuring
def _summary(sol: Any) -> dict[str, Any]:
    """Status, iterations, solver time, J and acc_max of a ``LandingSolution``."""
    return {
        "status": sol.status,
        "iterations": sol.iterations,
        "solve_s": sol.solve_s,
        "J": sol.J,
        "acc_max": sol.acc_max,
    }


def default_solve(work: Path) -> dict[str, Any]:
    """``landing-opt solve --compare --out WORK/default``'s summary (``summary.json``)."""
    from moo.studies.solve import run_solve_study
    from ocp.scenario import load_scenario

    s = run_solve_study(load_scenario(), work / "default", compare=True, plots=False)
    return s.to_json()


def _setup(solver: Mapping[str, float] | None = None, ipopt: Mapping[str, str] | None = None):  # noqa: ANN202
    """The default scenario's ``LandingSetup`` with ``solver`` keys and raw ``ipopt``
    options changed."""
    from ocp.landing.config import ocp_config
    from ocp.landing.recipe import build_landing_ocp, flight_setup
    from ocp.scenario import load_scenario

    scenario = load_scenario()
    cfg = ocp_config(scenario)
    opts = replace(cfg.solver, **dict(solver or {}))
    opts = replace(opts, ipopt_options={**opts.ipopt_options, **dict(ipopt or {})})
    cfg = replace(cfg, solver=opts)
    return build_landing_ocp(scenario, flight=flight_setup(scenario), config=cfg)


def settings() -> list[dict[str, Any]]:
    """The J-only solve from the default guess under each IPOPT setting of :data:`SETTINGS`."""
    out = []
    for label, (solver, ipopt) in SETTINGS.items():
        print(f"IPOPT settings: {label}", flush=True)
        setup = _setup(solver, ipopt)
        out.append({"label": label, "solver": solver, "ipopt": ipopt, **_summary(setup.solve())})
    return out


def weight_steps(setup: Any, start: Any) -> list[dict[str, Any]]:
    """From the J-only optimum ``start`` to each weight of :data:`WEIGHT_STEPS`: cold, warm
    with the primal point alone (the OCP's policy) and warm with the multipliers too."""
    from ocp.landing.objective import Objective
    from ocp.landing.solution import make_solution

    ocp = setup.ocp
    out = []
    for w in WEIGHT_STEPS:
        print(f"weight step 1 -> {w:g}", flush=True)
        p = setup.params(objective=Objective.weighted(w))
        cold = make_solution(ocp, ocp.solve(p))
        primal = make_solution(ocp, ocp.solve(p, warm=start.result))
        dual = ocp.nlp.solve(p, ocp.epigraph_start(start.result, p), warm_start=True)
        both = make_solution(ocp, dual)
        out.append(
            {
                "w": w,
                "cold": _summary(cold),
                "warm_primal": _summary(primal),
                "warm_primal_dual": _summary(both),
            }
        )
    return out


def front(setup: Any, start: Any, n: int) -> dict[str, Any]:
    """The J-only optimum ``start``, the acc_max-only optimum, and ``n`` epsilon bounds
    between their accelerations, each warm-started from the previous point."""
    from moo.methods.sweep import eps_grid
    from ocp.landing.objective import Objective

    print("front: acc_max only", flush=True)
    acc = setup.solve(setup.params(objective=Objective.acc_only()))
    points, prev = [], start
    for eps in eps_grid(start.acc_max, acc.acc_max, n):
        print(f"front: eps = {eps:.3f} m/s^2", flush=True)
        sol = setup.solve(setup.params(objective=Objective.bound(float(eps))), warm=prev)
        points.append({"eps": float(eps), **_summary(sol)})
        prev = sol if sol.success else prev
    return {"J_only": _summary(start), "acc_only": _summary(acc), "eps": points}


def robustness(n: int) -> dict[str, Any]:
    """``landing-opt benchmark robustness --n N --json``'s object (seed 0), with the
    design box it drew from."""
    from moo.studies.robustness import run_robustness
    from ocp.landing.design import DEFAULT_DESIGN_BOX
    from ocp.scenario import load_scenario

    print(f"robustness: {n} initial conditions", flush=True)
    r = run_robustness(load_scenario(), n=n, seed=0)
    box = DEFAULT_DESIGN_BOX
    return {
        **r.to_json(),
        "seed": 0,
        "box": {"lower": list(box.lower), "upper": list(box.upper)},
    }


def refinement() -> dict[str, Any]:
    """Mesh refinement of the default scenario with the settings of :data:`REFINE`."""
    from ocp.landing.config import ocp_config
    from ocp.landing.recipe import build_landing_ocp
    from ocp.landing.refine import solve_with_refinement
    from ocp.scenario import load_scenario, scenario_from_dict

    base = load_scenario()
    doc = dict(base.raw)
    doc["aero"] = {**dict(doc.get("aero") or {}), "model": REFINE["aero_model"]}
    doc["ocp"] = {
        **dict(doc.get("ocp") or {}),
        "intervals": REFINE["intervals"],
        "max_refinements": REFINE["max_refinements"],
    }
    scenario = scenario_from_dict(doc, source=base.source)
    cfg = ocp_config(scenario)
    print(f"mesh refinement from N = {REFINE['intervals']}", flush=True)
    setup = build_landing_ocp(scenario, config=cfg)
    r = solve_with_refinement(
        setup.ocp,
        setup.params(),
        cfg.resim_tol_h,
        cfg.resim_tol_V,
        max_rounds=cfg.max_refinements,
    )
    return {
        "settings": REFINE,
        "tol_h_m": cfg.resim_tol_h,
        "tol_V_mps": cfg.resim_tol_V,
        "converged": r.converged,
        "rounds": [
            {
                "N": x.n_intervals,
                "status": x.status,
                "iterations": x.iterations,
                "max_dh_m": x.max_dh_m,
                "max_dV_mps": x.max_dV_mps,
            }
            for x in r.rounds
        ],
    }


def measure(work: Path, n_robust: int, n_front: int) -> dict[str, Any]:
    """Every figure of the page (see the module docstring); the run folder under ``work``."""
    print("default solve (landing-opt solve --compare)", flush=True)
    out: dict[str, Any] = {"solve": default_solve(work)}
    out["settings"] = settings()
    setup = _setup()
    start = setup.solve()
    out["weight_steps"] = weight_steps(setup, start)
    out["front"] = front(setup, start, n_front)
    out["refinement"] = refinement()
    out["robustness"] = robustness(n_robust)
    return out


# ------------------------------------------------------------------ the tables
def _g(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}g}"


def solve_lines(result: Mapping[str, Any]) -> list[str]:
    """The default solve against the still-air optimum and the paper's fixed control."""
    s = result["solve"]
    calm = s["still_air"]
    return [
        f"- {s['transcription']}, {s['status']} in {s['iterations']} iterations: J = "
        f"{s['J']:.4g}, acc_max = {s['acc_max']:.3f} m/s^2.",
        f"- Controls re-simulated (CVODES): max |dh| {_g(s['resim_max_dh_m'])} m, max |dV| "
        f"{_g(s['resim_max_dV_mps'])} m/s.",
        f"- The paper's fixed trim controls from the same state: J = "
        f"{s['J_fixed_control']:.3g}, acc_max = {s['acc_max_fixed_control']:.3g} m/s^2.",
        f"- The same OCP in still air: {calm['status']}, J = {calm['J']:.4g}, acc_max = "
        f"{calm['acc_max']:.3f} m/s^2.",
    ]


def _row(label: str, r: Mapping[str, Any]) -> str:
    return (
        f"| {label} | {r['status']} | {r['iterations']} | {r['J']:.4g} | "
        f"{r['acc_max']:.3f} | {r['solve_s']:.2f} s |"
    )


_HEAD = ["| solve | status | iterations | J | acc_max | solver time |", "| --- " * 6 + "|"]


def settings_table(result: Mapping[str, Any]) -> list[str]:
    """The J-only solve from the default guess under each IPOPT setting."""
    return [*_HEAD, *(_row(r["label"], r) for r in result["settings"])]


def weight_table(result: Mapping[str, Any]) -> list[str]:
    """Each weight step from the J-only optimum: cold, primal only, primal and dual."""
    lines = list(_HEAD)
    how = {
        "cold": "from the default guess",
        "warm_primal": "warm, primal point only (default)",
        "warm_primal_dual": "warm, primal and dual",
    }
    for step in result["weight_steps"]:
        for key, label in how.items():
            lines.append(_row(f"w 1 -> {step['w']:g}, {label}", step[key]))
    return lines


def front_table(result: Mapping[str, Any]) -> list[str]:
    """The epsilon-constraint front between the two single-objective optima, and the
    ranges of J and acc_max over its points."""
    f = result["front"]
    lines = list(_HEAD)
    lines.append(_row("J only (w = 1)", f["J_only"]))
    for p in f["eps"]:
        lines.append(_row(f"eps = {p['eps']:.3f} m/s^2, warm", p))
    lines.append(_row("acc_max only (w = 0)", f["acc_only"]))
    pts = [f["J_only"], *(p for p in f["eps"] if p["status"] == "Solve_Succeeded")]
    js, accs = [p["J"] for p in pts], [p["acc_max"] for p in pts]
    lines += [
        "",
        f"Over the J-only optimum and the solved bounds: J from {min(js):.3g} to "
        f"{max(js):.3g} ({max(js) / min(js):.2g}x), acc_max from {max(accs):.3g} to "
        f"{min(accs):.3g} m/s^2 ({max(accs) / min(accs):.2g}x).",
    ]
    return lines


def refinement_lines(result: Mapping[str, Any]) -> list[str]:
    """The mesh refinement rounds: mesh, status, iterations, re-simulation error."""
    r = result["refinement"]
    s = r["settings"]
    lines = [
        f"Hermite-Simpson from N = {s['intervals']}, {s['aero_model']} aerodynamics, at most "
        f"{s['max_refinements']} refinements, tolerances {r['tol_h_m']:g} m / "
        f"{r['tol_V_mps']:g} m/s:",
    ]
    for x in r["rounds"]:
        lines.append(
            f"  N = {x['N']:>3}: {x['status']}, {x['iterations']} iterations, re-simulation "
            f"max |dh| {_g(x['max_dh_m'])} m, max |dV| {_g(x['max_dV_mps'])} m/s"
        )
    lines.append(f"  within the tolerances: {'yes' if r['converged'] else 'no'}")
    return lines


def robustness_lines(result: Mapping[str, Any]) -> list[str]:
    """The robustness run: its box, the solved count, median iterations, failures."""
    r = result["robustness"]
    lo, hi = r["box"]["lower"], r["box"]["upper"]
    deg = math.degrees(1.0)
    failures = ", ".join(f"{k} x{v}" for k, v in r["failures"].items()) or "none"
    return [
        f"{r['attempted']} initial conditions drawn with seed {r['seed']} from alpha(0) "
        f"{lo[0] * deg:.3g}-{hi[0] * deg:.3g} deg, Ma(0) {lo[1]:.3g}-{hi[1]:.3g}, theta(0) "
        f"{lo[2] * deg:.3g}-{hi[2] * deg:.3g} deg, delta_e(0) {lo[3]:.3g} to {hi[3]:.3g} rad, "
        f"each from the default guess:",
        f"  solved {r['solved']} of {r['attempted']}; median {r['median_iterations']:g} "
        f"iterations, median solver time {r['median_solve_s']:.2f} s; failures: {failures}",
    ]


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--robustness",
        type=int,
        default=20,
        metavar="N",
        help="initial conditions of the robustness run (default 20)",
    )
    ap.add_argument(
        "--front", type=int, default=4, metavar="N", help="epsilon bounds of the front (default 4)"
    )
    ap.add_argument(
        "--work",
        type=Path,
        default=None,
        help="folder for the default solve's run folder (default: a temporary folder, removed)",
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.robustness < 1:
        ap.error(f"--robustness {args.robustness}: must be >= 1")
    if args.front < 1:
        ap.error(f"--front {args.front}: must be >= 1")
    if args.work is not None and args.work.exists() and not args.work.is_dir():
        ap.error(f"--work {args.work}: not a folder")
    prov = provenance(PACKAGES)
    if args.work is None:
        with tempfile.TemporaryDirectory(prefix="ocp_guide_") as tmp:
            result = measure(Path(tmp), args.robustness, args.front)
    else:
        result = measure(args.work, args.robustness, args.front)
    for lines in (
        solve_lines(result),
        settings_table(result),
        weight_table(result),
        front_table(result),
        refinement_lines(result),
        robustness_lines(result),
    ):
        print("\n" + "\n".join(lines))
    save(args.json_out, "ocp_guide_tables", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
