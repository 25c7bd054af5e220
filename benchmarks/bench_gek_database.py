"""The DATCOM aero database with and without gradient-enhanced Kriging.

Run::

    python benchmarks/bench_gek_database.py [--sizes 15 30 60] [--replicates 5]
        [--n-test 2000] [--json-out benchmarks/results/gek_database.json]

The database of the B-737 Digital DATCOM output (``make_source("datcom", ...)``: Mach 0.2,
alpha -16..19 deg, delta_e -30..30 deg; ``DatcomSource``, PCHIP over the DATCOM tables,
exact derivatives from the same tables) is built by :func:`ocp.aero.build.build_database`
at n = 15, 30 and 60 samples (``n_initial = n_max = n``: the seeded Latin hypercube only,
seeds 0 .. replicates - 1), once with ``gradient="off"`` (ordinary Kriging) and once with
``gradient="auto"`` (ordinary and gradient-enhanced Kriging on the same samples, per
output the lower leave-one-out RMSE). The gradient-enhanced model of the ``"auto"`` build
alone is what ``gradient="on"`` gives (reported as ``gek``). Errors are measured on
``n_test`` independent DATCOM points (uniform in the box, a seed of their own): RMSE and
maximum absolute error in percent of each output's range over those points, for CL, CD
and Cm; the table prints the medians over the replicates.

Writes the per-build figures, the medians and the run's provenance
(``_results.provenance``: date, commit, command, versions, CPU, machine anchor) to
``--json-out``; ``render_results.py`` renders the medians into
``docs/results/benchmarks_kriging.md`` with the same :func:`kriging_tables.format_gek_database`
the script prints. Needs ``../shared/data/datcom/B-737.out`` (relative to the repository).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: one BLAS thread everywhere

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from ocp.aero.build import build_database, make_source  # noqa: E402
from ocp.model.aero_box import COEFFICIENTS  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import RESULTS, ROOT, add_json_out, at_least_one, save, start  # noqa: E402
from kriging_tables import DATABASE_MODES as MODES  # noqa: E402
from kriging_tables import format_gek_database  # noqa: E402

DATCOM_FILE = ROOT.parent / "shared" / "data" / "datcom" / "B-737.out"
DEFAULT_JSON = RESULTS / "gek_database.json"
#: Seed of the independent test points (not one of the design seeds).
TEST_SEED = 20_000
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("threadpoolctl",)


def _errors(pred: np.ndarray, exact: np.ndarray) -> dict[str, dict[str, float]]:
    """RMSE and max abs error per output, percent of the output's range over the points."""
    rng = np.ptp(exact, axis=0)
    err = pred - exact
    rmse = 100.0 * np.sqrt(np.mean(err**2, axis=0)) / rng
    mx = 100.0 * np.max(np.abs(err), axis=0) / rng
    return {
        c: {"rmse_pct": float(rmse[k]), "max_pct": float(mx[k])} for k, c in enumerate(COEFFICIENTS)
    }


def run(sizes: list[int], replicates: int, n_test: int) -> dict:
    """Build the databases and measure them; the JSON document (without provenance)."""
    src, box = make_source("datcom", DATCOM_FILE)
    X = np.random.default_rng(TEST_SEED).uniform(box.lower, box.upper, size=(n_test, 3))
    ex = src.evaluate(X)
    exact = np.column_stack([ex[c] for c in COEFFICIENTS])
    builds = []
    for n in sizes:
        for seed in range(replicates):
            off = build_database(src, box=box, n_initial=n, n_max=n, seed=seed, gradient="off")
            auto = build_database(src, box=box, n_initial=n, n_max=n, seed=seed, gradient="auto")
            if not np.array_equal(off.X, auto.X):
                raise RuntimeError(f"n={n} seed={seed}: the two builds sampled different points")
            sel = auto.selection
            free = np.asarray(auto.free)
            preds = {
                "off": off.predict(X),
                "auto": auto.predict(X),
                "gek": sel.models["gek"].predict(X[:, free]),
            }
            rec = {
                "n": n,
                "seed": seed,
                "choice": dict(zip(COEFFICIENTS, sel.choice, strict=True)),
                "loo_rmse_pct": {
                    name: dict(zip(COEFFICIENTS, v, strict=True))
                    for name, v in sel.loo_rmse_pct.items()
                },
                "build_time_s": {"off": off.build_time_s, "auto": auto.build_time_s},
                "errors": {mode: _errors(preds[mode], exact) for mode in MODES},
            }
            builds.append(rec)
            print(
                f"n={n:3d} seed={seed}: choice {'/'.join(sel.choice)}, build "
                f"{off.build_time_s:.1f} s / {auto.build_time_s:.1f} s",
                flush=True,
            )
    return {
        "source": src.name,
        "box_deg": {
            "alpha": [float(np.degrees(v)) for v in box.alpha],
            "delta_e": [float(np.degrees(v)) for v in box.delta_e],
            "mach": list(box.mach),
        },
        "sizes": sizes,
        "replicates": replicates,
        "n_test": n_test,
        "test_seed": TEST_SEED,
        "builds": builds,
        "medians": _medians(builds, sizes),
    }


def _medians(builds: list[dict], sizes: list[int]) -> dict:
    """Per n, output and mode: median RMSE and max error over the replicates; the number
    of replicates whose LOO choice was GEK; the median ratio auto / off of the RMSE."""
    out: dict = {}
    for n in sizes:
        rows = [b for b in builds if b["n"] == n]
        out[str(n)] = {}
        for c in COEFFICIENTS:
            entry = {
                mode: {
                    q: statistics.median(b["errors"][mode][c][q] for b in rows)
                    for q in ("rmse_pct", "max_pct")
                }
                for mode in MODES
            }
            entry["gek_chosen"] = sum(b["choice"][c] == "gek" for b in rows)
            entry["rmse_ratio_auto_off"] = statistics.median(
                b["errors"]["auto"][c]["rmse_pct"] / b["errors"]["off"][c]["rmse_pct"] for b in rows
            )
            out[str(n)][c] = entry
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[15, 30, 60])
    ap.add_argument("--replicates", type=at_least_one, default=5)
    ap.add_argument("--n-test", type=int, default=2000)
    add_json_out(ap, DEFAULT_JSON)
    return ap


def main() -> int:
    args = parser().parse_args()
    if not DATCOM_FILE.is_file():
        print(f"bench_gek_database: {DATCOM_FILE} not found", file=sys.stderr)
        return 2
    if min(args.sizes) < 3 or args.replicates < 1 or args.n_test < 10:
        print(
            "bench_gek_database: need --sizes >= 3, --replicates >= 1, --n-test >= 10",
            file=sys.stderr,
        )
        return 2
    prov = start(PACKAGES)
    doc = run(args.sizes, args.replicates, args.n_test)
    print()
    print(format_gek_database(doc))
    save(args.json_out, "bench_gek_database", prov, doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
