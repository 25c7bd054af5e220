"""The batched time-series simulation of the GA methods: its error to CVODES per step and
its throughput, the measured figures of ``docs/reference/ga_simulation.md``.

Runs :func:`moo.studies.sim_benchmark.benchmark_simulation` (what ``landing-opt benchmark
simulation`` runs) on the default scenario::

    python benchmarks/bench_simulation.py [--dts 0.1,0.25,0.5,0.6,0.75] [--json-out FILE]

* For each step of ``--dts``: :data:`ACCURACY` (random ``ga-control`` designs flown in
  one batch, some of them again by CVODES): the largest altitude difference to CVODES up
  to the ground contact, as ``landing-opt benchmark simulation --dt DT --simulations 24
  --reference 12 --seed 1``.
* Throughput at the GA methods' step (:data:`THROUGHPUT`, as ``landing-opt benchmark
  simulation``'s defaults): flights per second of wall time, median of the repeats, and
  the error to CVODES of its reference flights.

The tables (:func:`accuracy_table`, :func:`throughput_lines`) are printed at the end and
rendered into the page from the result file by ``render_results.py``.  Lengths m, times s.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/bench_simulation.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: The steps of the accuracy table, s.
DTS = (0.1, 0.25, 0.5, 0.6, 0.75)
#: ``benchmark_simulation`` arguments of the accuracy runs (one per step).
ACCURACY = {"simulations": 24, "reference": 12, "seed": 1, "repeats": 1}
#: ``benchmark_simulation`` arguments of the throughput run (the command's defaults).
THROUGHPUT = {"simulations": 400, "dt": 0.5, "repeats": 3, "reference": 6, "seed": 0}


def measure(dts: tuple[float, ...]) -> dict[str, Any]:
    """The accuracy runs at each step of ``dts`` and the throughput run."""
    from moo.studies.sim_benchmark import benchmark_simulation
    from ocp.scenario import load_scenario

    scenario = load_scenario()
    accuracy = []
    for dt in dts:
        print(f"accuracy at dt = {dt:g} s", flush=True)
        accuracy.append(benchmark_simulation(scenario, dt=dt, **ACCURACY).to_json())
    print("throughput", flush=True)
    return {
        "scenario": scenario.name,
        "accuracy_settings": ACCURACY,
        "accuracy": accuracy,
        "throughput_settings": THROUGHPUT,
        "throughput": benchmark_simulation(scenario, **THROUGHPUT).to_json(),
    }


def _dh(x: float) -> str:
    return f"{x:.2g}"


def accuracy_table(result: Mapping[str, Any]) -> list[str]:
    """Largest altitude difference to CVODES per step (a Markdown table)."""
    rows = result["accuracy"]
    return [
        "| dt (s) | " + " | ".join(f"{r['dt_s']:g}" for r in rows) + " |",
        "| --- |" + " --- |" * len(rows),
        "| max abs dh (m) | " + " | ".join(_dh(r["max_dh_vs_cvodes_m"]) for r in rows) + " |",
        "| flights vs CVODES | " + " | ".join(str(r["reference_flights"]) for r in rows) + " |",
    ]


def throughput_lines(result: Mapping[str, Any]) -> list[str]:
    """The throughput run: flights per second and the error to CVODES."""
    b = result["throughput"]
    return [
        f"{b['simulations']} flights of {b['duration_s']:g} s per batch ({b['steps']} steps of "
        f"{b['dt_s']:g} s), median of {b['repeats']} batches: {b['median_s']:.3f} s, "
        f"{b['simulations_per_s']:.0f} flights/s on {b['threads']} threads; max |dh| to "
        f"CVODES {_dh(b['max_dh_vs_cvodes_m'])} m over {b['reference_flights']} flights.",
    ]


def _dts(text: str) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not a comma-separated list of steps") from None
    if not all(0.0 < v <= 2.0 for v in out):
        raise argparse.ArgumentTypeError(f"{text!r}: every step must lie in (0, 2] s")
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--dts",
        type=_dts,
        default=DTS,
        help="steps of the accuracy table, s (default 0.1,0.25,0.5,0.6,0.75)",
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    prov = provenance(PACKAGES)
    result = measure(args.dts)
    for lines in (accuracy_table(result), throughput_lines(result)):
        print("\n" + "\n".join(lines))
    save(args.json_out, "bench_simulation", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
