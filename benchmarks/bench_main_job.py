"""The main job and the first solve, timed as a user runs them.

* Main job: ``landing-opt pareto`` on the default scenario (NSGA-II with the OCP in the
  loop, then its exact front), warm caches (an untimed small run first builds the
  database and compiles both NLPs), all cores.  Per run: wall and CPU time (this process's
  children: the command and its workers), the phase split read from the run folders
  (start-up to the first evaluation, the NSGA-II evaluations, the exact front, the
  solutions and figures), IPOPT iterations, warm starts abandoned, the hypervolume.
* First solve: on an empty scratch cache (``LANDING_OPT_CACHE``, nothing else touched),
  the time before IPOPT starts (imports, the database build, the NLP build), the first
  solve and the wait for the model's compilation; then ``landing-opt solve --json`` on
  another empty cache, end to end, with its J and acc_max.

Prints the medians over ``--runs`` and the machine anchor
(:func:`_machine.machine_anchor_ms`, before and after), and writes them with the
provenance (date UTC, commit, package versions, CPU model) to ``--json-out``.

    python benchmarks/bench_main_job.py --runs 2
    python benchmarks/bench_main_job.py --runs 1 --skip-first-solve --out runs/bench_main

Targets: the main job at most 60 s on 2 cores, its exact front at most 10 s, at most 10 s
before IPOPT starts on a fresh machine.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model, machine_anchor_ms  # noqa: E402
from _results import add_json_out, at_least_one, provenance, save  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {"main_job_s": 60.0, "exact_front_s": 10.0, "before_ipopt_s": 10.0}
#: The result file ``docs/guides/moo.md`` is rendered from (``--json-out`` it to renew it).
SOURCE = "benchmarks/results/bench_main_job.json"


def main_job_lines(result: Mapping[str, Any]) -> list[str]:
    """The main job's medians as the page reports them: NSGA-II's evaluations, IPOPT
    iterations, abandoned warm starts, front and hypervolume; the exact front's points,
    iterations and the IGD to it; the wall time and its phases against the targets."""
    m, t = result["main_job"]["median"], result["targets"]
    ph = m["phases_s"]
    return [
        f"Median of {result['runs']} run(s) of `landing-opt pareto` on the default scenario "
        f"({result['cores']} cores, warm caches): NSGA-II {m['evaluations']:.0f} evaluations "
        f"(the anchors included), {m['ipopt_iterations']:.0f} IPOPT iterations, "
        f"{m['warm_abandoned']:.0f} warm starts abandoned and solved from the guess, "
        f"{m['n_pareto']:.0f} non-dominated, hypervolume {m['hypervolume']:.4f}; the exact "
        f"front {m['exact_points']:.0f} evaluations, {m['exact_iterations']:.0f} IPOPT "
        f"iterations, IGD of NSGA-II to it {m['igd_to_exact']:.3f}.",
        f"Wall time {m['wall_s']:.0f} s (target {t['main_job_s']:.0f} s): start-up "
        f"{ph['start_up']:.1f} s, NSGA-II's evaluations {ph['nsga2_evaluations']:.0f} s, the "
        f"exact front {ph['exact_front']:.0f} s (target {t['exact_front_s']:.0f} s), "
        f"solutions and figures {ph['solutions_figures_rest']:.1f} s.",
    ]


def legacy_header(result: Mapping[str, Any], source: str) -> str:
    """The header of a result written before the script recorded its command line: the
    script, and the provenance it recorded (CPU, cores, versions, the machine anchor
    before and after, date and commit)."""
    prov = result["provenance"]
    pk = ", ".join(f"{k} {v}" for k, v in prov["packages"].items() if v is not None)
    anchors = " / ".join(f"{a:.1f}" for a in result["machine_anchor_ms"])
    date = prov["date"].replace("T", " ").replace("+00:00", " UTC")
    return (
        f"Rendered from `{source}`, written by `python benchmarks/bench_main_job.py` before "
        f"the script recorded its command line.\nRun: {result['cpu_model']}, "
        f"{result['cores']} cores; Python {prov['python']}, {pk}; machine anchor {anchors} ms "
        f"(before / after); {date}, commit {prov['commit'][:7]}."
    )


#: Run in a fresh interpreter on an empty cache: the steps of ``landing-opt solve`` up to
#: and through its first IPOPT solve, each timed from the interpreter's start.
FIRST_SOLVE = r"""
import json, time
t0 = time.perf_counter()
from ocp.landing.recipe import build_landing_ocp, flight_setup
from ocp.scenario import load_scenario
from ocp.solver.jit_cache import pending_compilations
t_import = time.perf_counter()
sc = load_scenario(None)
flight = flight_setup(sc)
t_db = time.perf_counter()
setup = build_landing_ocp(sc, flight=flight)
t_nlp = time.perf_counter()
compiling = setup.ocp.nlp.compiling
res = setup.ocp.solve(setup.params())
t_solve = time.perf_counter()
for job in pending_compilations():
    job.wait()
t_end = time.perf_counter()
print(json.dumps({
    "imports_s": t_import - t0, "database_s": t_db - t_import, "nlp_build_s": t_nlp - t_db,
    "before_ipopt_s": t_nlp - t0, "first_solve_s": t_solve - t_nlp,
    "compile_left_s": t_end - t_solve, "compiled_in_background": compiling,
    "iterations": res.iterations, "objective": res.objective,
}))
"""


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(cmd: list[str], env: dict[str, str] | None = None) -> tuple[str, float, float]:
    """stdout, wall s and CPU s (the command and every process it waited for)."""
    c0, t0 = _children_cpu(), time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, check=False)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return p.stdout, wall, cpu


def _records(folder: Path) -> list[dict[str, Any]]:
    con = sqlite3.connect(folder / "evaluations.sqlite")
    try:
        rows = con.execute("SELECT key, time_s, wall_at, iterations, extra FROM evaluations")
        return [
            {"key": k, "time_s": t, "wall_at": w, "iterations": i, "extra": json.loads(e)}
            for k, t, w, i, e in rows
        ]
    finally:
        con.close()


def _meta_wall(folder: Path) -> float:
    con = sqlite3.connect(folder / "evaluations.sqlite")
    try:
        (value,) = con.execute("SELECT value FROM meta WHERE name = 'wall_s'").fetchone()
        return float(value)
    finally:
        con.close()


def _main_job(out: Path, landing_opt: str) -> dict[str, Any]:
    shutil.rmtree(out, ignore_errors=True)
    text, wall, cpu = _run([landing_opt, "pareto", "--out", str(out), "--no-progress", "--json"])
    summary = json.loads(text.strip().splitlines()[-1])
    recs, exact = _records(out), _records(out / "exact")
    run_s = _meta_wall(out)  # from the run folder's creation to its summary
    first = min(r["wall_at"] - r["time_s"] for r in recs)
    nsga2_end = max(r["wall_at"] for r in recs)
    exact_s = _meta_wall(out / "exact")
    return {
        "wall_s": wall,
        "cpu_s": cpu,
        "phases_s": {
            "start_up": wall - run_s + first,
            "nsga2_evaluations": nsga2_end - first,
            "exact_front": exact_s,
            "solutions_figures_rest": run_s - nsga2_end - exact_s,
        },
        "exact_evaluations_s": max(r["wall_at"] for r in exact),
        "evaluations": len(recs),
        "ipopt_iterations": sum(r["iterations"] for r in recs),
        "evaluation_cpu_s": sum(r["extra"].get("cpu_s", 0.0) for r in recs),
        "warm_abandoned": sum(1 for r in recs if r["extra"].get("warm_abandoned")),
        "exact_points": len(exact),
        "exact_iterations": sum(r["iterations"] for r in exact),
        "hypervolume": summary["hypervolume"],
        "n_pareto": summary["n_pareto"],
        "anchors": summary["anchors"],
        "igd_to_exact": summary["igd_to_exact"],
    }


def _first_solve(landing_opt: str, scratch: Path) -> dict[str, Any]:
    env = {**os.environ, "LANDING_OPT_CACHE": tempfile.mkdtemp(dir=scratch)}
    text, wall, cpu = _run([sys.executable, "-c", FIRST_SOLVE], env=env)
    row = {**json.loads(text.strip().splitlines()[-1]), "process_wall_s": wall, "cpu_s": cpu}
    env = {**os.environ, "LANDING_OPT_CACHE": tempfile.mkdtemp(dir=scratch)}
    out = scratch / "solve"
    shutil.rmtree(out, ignore_errors=True)
    text, wall, cpu = _run([landing_opt, "solve", "--out", str(out), "--no-plots", "--json"], env)
    s = json.loads(text.strip().splitlines()[-1])
    row["solve_command"] = {"wall_s": wall, "cpu_s": cpu, "J": s["J"], "acc_max": s["acc_max"]}
    return row


def _medians(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The median of every number of ``rows`` (nested dicts likewise)."""
    out: dict[str, Any] = {}
    for k, v in rows[0].items():
        if isinstance(v, bool):
            continue
        if isinstance(v, int | float):
            out[k] = statistics.median(r[k] for r in rows)
        elif isinstance(v, dict):
            out[k] = _medians([r[k] for r in rows])
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=at_least_one, default=2, help="repetitions of each measurement")
    ap.add_argument("--out", default="runs/bench_main_job", help="scratch folder")
    add_json_out(ap)
    ap.add_argument("--skip-main-job", action="store_true")
    ap.add_argument("--skip-first-solve", action="store_true")
    return ap


def main() -> None:
    a = parser().parse_args()
    if a.runs < 1:
        raise SystemExit(f"--runs {a.runs}: need at least 1")
    landing_opt = shutil.which("landing-opt") or str(Path(sys.executable).with_name("landing-opt"))
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    anchors = [machine_anchor_ms()]
    main_rows, first_rows = [], []
    if not a.skip_main_job:  # warm caches: database, compiled model and free-design NLP
        _run(
            [
                landing_opt,
                "pareto",
                "--out",
                str(out / "warmup"),
                "--no-progress",
                "--pop",
                "4",
                "--generations",
                "1",
                "--points",
                "3",
            ]
        )
        shutil.rmtree(out / "warmup", ignore_errors=True)
        for k in range(a.runs):
            main_rows.append(_main_job(out / f"main-{k}", landing_opt))
            print(f"main job run {k + 1}: {main_rows[-1]['wall_s']:.1f} s", file=sys.stderr)
    if not a.skip_first_solve:
        for k in range(a.runs):
            first_rows.append(_first_solve(landing_opt, out))
            print(
                f"first solve run {k + 1}: {first_rows[-1]['before_ipopt_s']:.1f} s before IPOPT",
                file=sys.stderr,
            )
    anchors.append(machine_anchor_ms())
    prov = provenance()
    result: dict[str, Any] = {
        "cpu_model": cpu_model(),
        "cores": os.cpu_count(),
        "machine_anchor_ms": anchors,
        "runs": a.runs,
        "targets": TARGETS,
    }
    print(
        f"machine: {cpu_model()}, {os.cpu_count()} cores; anchor {anchors[0]:.1f} / "
        f"{anchors[1]:.1f} ms (before / after)"
    )
    if main_rows:
        m = _medians(main_rows)
        result["main_job"] = {"median": m, "runs": main_rows}
        ph = m["phases_s"]
        print(
            f"main job (landing-opt pareto, warm caches): median wall {m['wall_s']:.1f} s "
            f"(target {TARGETS['main_job_s']:.0f}), CPU {m['cpu_s']:.1f} s over {a.runs} run(s)"
        )
        print("  phases: " + ", ".join(f"{k} {v:.1f} s" for k, v in ph.items()))
        print(
            f"  {m['evaluations']:.0f} evaluations, {m['ipopt_iterations']:.0f} IPOPT "
            f"iterations, {m['warm_abandoned']:.0f} warm starts abandoned; exact front "
            f"{ph['exact_front']:.1f} s (target {TARGETS['exact_front_s']:.0f}; its "
            f"evaluations {m['exact_evaluations_s']:.1f} s), {m['exact_points']:.0f} points; "
            f"hypervolume {m['hypervolume']:.6f}"
        )
    if first_rows:
        f = _medians(first_rows)
        result["first_solve"] = {"median": f, "runs": first_rows}
        print(
            f"first solve (empty cache): {f['before_ipopt_s']:.1f} s before IPOPT (target "
            f"{TARGETS['before_ipopt_s']:.0f}: imports {f['imports_s']:.1f}, database "
            f"{f['database_s']:.1f}, NLP {f['nlp_build_s']:.1f}), first solve "
            f"{f['first_solve_s']:.1f} s, compilation after it {f['compile_left_s']:.1f} s; "
            f"landing-opt solve {f['solve_command']['wall_s']:.1f} s, "
            f"J = {first_rows[0]['solve_command']['J']!r}"
        )
    save(a.json_out, "bench_main_job", prov, result)


if __name__ == "__main__":
    main()
