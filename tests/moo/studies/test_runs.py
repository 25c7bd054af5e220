"""Multiobjective runs on a small scenario: OCP front beats the paper's GA, failures are
recorded, results do not depend on the number of workers, Dask equals the pool."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest

from moo.evaluations.evaluators import run_task
from moo.evaluations.problems import EvalTask, ProblemSpec
from moo.evaluations.run_store import RunStore
from moo.metrics.fronts import dominates_front, pareto_mask
from moo.studies.runs import RunSettings, RunSummary, make_settings, run_study, run_summary
from ocp.config import ConfigError
from ocp.scenario import load_scenario
from tests.conftest import TINY


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("scen") / "tiny.toml"
    path.write_text(TINY)
    return load_scenario(path)


def _rows(folder):
    with RunStore.open(folder) as st:
        return {
            r.key: (tuple(r.x), r.J, r.acc_max, r.status, r.iterations, r.warm_key)
            for r in st.records()
        }


def _front(folder):
    with RunStore.open(folder) as st:
        return np.array([r.objectives for r in st.records() if r.success])


def _hv_by_hand(F, J_min=1e-4, J_max=1e8, acc_hi=10.0):
    """Hypervolume of raw ``F = [[J, acc_max], ...]`` without moo.metrics.fronts: the staircase
    area up to the reference point (1, 1) of (log10 J from J_min to J_max, acc_max/acc_hi)
    (the documented normalization, defaults of the [moo] hv_* keys)."""
    f1 = np.maximum(np.log10(F[:, 0] / J_min) / np.log10(J_max / J_min), 0.0)
    f2 = F[:, 1] / acc_hi
    area, best = 0.0, 1.0
    for a, b in sorted(zip(f1, f2, strict=True)):
        if a < 1.0 and b < best:
            area += (1.0 - a) * (best - b)
            best = b
    return area


def _non_dominated_keys(folder):
    with RunStore.open(folder) as st:
        recs = [r for r in st.records() if r.success]

    def dominated(r):
        return any(
            o.J <= r.J and o.acc_max <= r.acc_max and (o.J, o.acc_max) != (r.J, r.acc_max)
            for o in recs
        )

    return {r.key for r in recs if not dominated(r)}


# Measured (this repository, CasADi/IPOPT of the dev venv, 2 cores) for TINY, pop 6, 2 generations,
# seed 3.  The tolerance 1e-3 admits J changes of ~3 % on another BLAS/platform; another
# front (another optimum, objective or normalization) moves the value by more.
HV_OCP_NSGA2 = 0.5617505  # trimmed entry, anchors, ruler (0.5395083 before: paper entry)
# the paper's GA with its designs that leave the OCP's path bounds on the ruler infeasible
# (0.1754354 before the ruler checked them)
HV_GA_BASELINE = 0.1445134


@pytest.fixture(scope="module")
def serial_run(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "serial"
    s = run_study(tiny, "ocp-nsga2", out, workers=1, plots=False, pop=6, generations=2, seed=3)
    return out, s


def test_ocp_run_summary_and_warm_starts(serial_run):
    out, s = serial_run
    # 3 anchors (moo.methods.anchors) + 6 x 2 designs
    assert s["evaluations_total"] == 15 and s["evaluations_new"] == 15
    assert s["failed"] == 0
    assert set(s["anchors"]) == {"J_utopia", "acc_nadir", "acc_utopia", "J_nadir"}
    # The stored front (pareto.csv) is the non-dominated set of the evaluations, and the
    # summary's hypervolume is that front's area, recomputed here without moo.metrics.fronts.
    with (out / "pareto.csv").open() as fh:
        front = list(csv.DictReader(fh))
    assert {r["key"] for r in front} == _non_dominated_keys(out)
    assert s["n_pareto"] == len(front) == 3  # the anchors: 12 random gates cost more
    F = np.array([[float(r["J"]), float(r["acc_max"])] for r in front])
    assert s["hypervolume"] == pytest.approx(_hv_by_hand(F), abs=1e-8)  # CSV: 10 digits
    assert s["hypervolume"] == pytest.approx(HV_OCP_NSGA2, abs=1e-3)
    rows = _rows(out)
    # generation 0 warm-started from the anchors, generation 1 from generations < 1
    assert all(r[5].startswith("anchor-") for k, r in rows.items() if k.startswith("g0000"))
    assert all(
        r[5].startswith(("anchor-", "g0000")) for k, r in rows.items() if k.startswith("g0001")
    )
    assert (out / "pareto.csv").exists() and (out / "settings.json").exists()


@pytest.mark.slow
def test_results_do_not_depend_on_workers(serial_run, tiny, tmp_path):
    out, _ = serial_run
    s2 = run_study(
        tiny, "ocp-nsga2", tmp_path / "two", workers=2, plots=False, pop=6, generations=2, seed=3
    )
    assert s2["evaluations_total"] == 15
    assert _rows(tmp_path / "two") == _rows(out)


@pytest.mark.slow
def test_dask_cluster_gives_the_pool_results(serial_run, tiny, tmp_path):
    distributed = pytest.importorskip("distributed")

    out, _ = serial_run
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        s = run_study(
            tiny,
            "ocp-nsga2",
            tmp_path / "dask",
            scheduler=cluster.scheduler_address,
            plots=False,
            pop=6,
            generations=2,
            seed=3,
        )
        with distributed.Client(cluster) as client:
            worker_pids = set(client.run(os.getpid).values())
    assert s["evaluations_total"] == 15
    assert _rows(tmp_path / "dask") == _rows(out)
    # ... and the evaluations really ran on the cluster's worker processes.
    with RunStore.open(tmp_path / "dask") as st:
        pids = {r.extra["pid"] for r in st.records()}
    assert len(worker_pids) == 2 and os.getpid() not in worker_pids
    assert pids <= worker_pids


def test_ocp_front_dominates_the_paper_baseline(serial_run, tiny, tmp_path):
    out, s = serial_run
    b = run_study(
        tiny, "ga-baseline", tmp_path / "ga", workers=1, plots=False, pop=6, generations=2, seed=3
    )
    ocp_F, ga_F = _front(out), _front(tmp_path / "ga")
    assert dominates_front(ocp_F, ga_F) == 1.0
    assert b["hypervolume"] == pytest.approx(_hv_by_hand(ga_F), abs=1e-12)
    assert b["hypervolume"] == pytest.approx(HV_GA_BASELINE, abs=1e-3)
    assert s["hypervolume"] > b["hypervolume"] + 0.3
    assert ocp_F[pareto_mask(ocp_F)][:, 0].min() < 0.01 * ga_F[:, 0].min()


def test_failed_solves_are_recorded_not_fatal(tiny, tmp_path):
    path = tmp_path / "hard.toml"
    path.write_text(TINY + "[solver]\nmax_iter = 3\n")
    sc = load_scenario(path)
    s = run_study(sc, "ocp-nsga2", tmp_path / "hard", workers=1, plots=False, pop=4, generations=1)
    # the anchors fail too (the run keeps the [ocp] normalizations and says so: anchors None)
    assert s["evaluations_total"] == 2 + 4 and s["failed"] == 6 and s["anchors"] is None
    with RunStore.open(tmp_path / "hard") as st:
        statuses = {r.status for r in st.records()}
    assert statuses == {"Maximum_Iterations_Exceeded"}
    assert s["hypervolume"] == 0.0 and s["n_pareto"] == 0


def test_bad_design_becomes_a_failed_evaluation(tiny):
    s = make_settings(tiny, "ocp-nsga2")
    spec = ProblemSpec("ocp", tiny.raw, tiny.source, s.box)
    res = run_task(spec, EvalTask("g0000-i0000", 0, 0, np.array([0.05, 1.5, 0.02, -0.1, 1.0])))
    assert not res.success and res.status.startswith("error") and "mach0" in res.status


def test_sweeps_and_kriging_baseline(tiny, tmp_path):
    e = run_study(tiny, "eps-sweep", tmp_path / "eps", plots=False, evaluations=6)
    assert e["evaluations_total"] == 6 and e["failed"] == 0 and e["n_pareto"] >= 5
    with RunStore.open(tmp_path / "eps") as st:
        recs = {r.key: r for r in st.records()}
    # each epsilon point honours its bound on the ruler (within its 2 % tolerance); the
    # sweep is warm-started along the chain
    for k in ("eps-0000", "eps-0001", "eps-0002", "eps-0003"):
        assert recs[k].acc_max <= recs[k].extra["eps"] * 1.02
    assert recs["eps-0001"].warm_key == "eps-0000"
    w = run_study(tiny, "weighted-sweep", tmp_path / "ws", plots=False, evaluations=4)
    assert w["evaluations_total"] == 3 + 4  # the anchors, then the weights
    k = run_study(
        tiny, "ga-kriging", tmp_path / "kr", workers=1, plots=False, pop=6, evaluations=12
    )
    # 6 LHS samples + 2 rounds of up to 3 infill samples (near-duplicates are skipped)
    assert 6 + 2 <= k["evaluations_total"] <= 12
    with RunStore.open(tmp_path / "kr") as st:
        gens = sorted({r.generation for r in st.records()})
    assert gens == [0, 1, 2]


def test_moo_table_is_validated(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TINY + "pop = 2\n")
    with pytest.raises(ConfigError, match="moo.pop"):
        make_settings(load_scenario(path), "ocp-nsga2")


SUMMARY_KEYS = [
    "run_dir",
    "method",
    "evaluations_total",
    "evaluations_new",
    "failed",
    "n_pareto",
    "hypervolume",
    "wall_s",
    "front_acc_max_at_start",
    "anchors",
    "exact_run_dir",
    "igd_to_exact",
    "dominating_exact",
]
SETTINGS_KEYS = [
    "method",
    "seed",
    "pop",
    "generations",
    "evaluations",
    "wind_scale",
    "w_bounds",
    "box_lower",
    "box_upper",
    "kriging_initial",
    "kriging_infill",
    "kriging_generations",
    "kriging_log_J",
    "sweep_points",
    "hv",
    "fifth",
    "exact_points",
    "exact_starts",
    "exact_front",
    "ga_pop",
    "ga_generations",
    "ga_knots",
    "ga_encoding",
    "ga_dt_s",
    "max_wall_s",
    "max_cpu_s",
    "scenario_source",
    "scenario_doc",
]


def test_run_summary_is_typed_and_keeps_its_json(serial_run):
    out, s = serial_run
    assert list(s) == SUMMARY_KEYS
    assert json.loads((out / "summary.json").read_text()) == s
    with RunStore.open(out) as st:
        summ = run_summary(st)
    assert isinstance(summ, RunSummary) and summ.method == "ocp-nsga2"
    d = summ.to_json()
    assert list(d) == SUMMARY_KEYS and d["evaluations_new"] == 0
    assert {k: v for k, v in d.items() if k not in ("evaluations_new", "wall_s")} == {
        k: v for k, v in s.items() if k not in ("evaluations_new", "wall_s")
    }


def test_settings_json_keeps_its_keys_and_values(serial_run, tiny):
    out, _ = serial_run
    saved = json.loads((out / "settings.json").read_text())
    assert list(saved) == SETTINGS_KEYS
    assert saved["w_bounds"] == [0.0, 1.0] and saved["hv"] == [1e-4, 1e8, 10.0]
    assert (saved["pop"], saved["generations"], saved["seed"]) == (6, 2, 3)
    assert (saved["kriging_initial"], saved["kriging_infill"]) == (6, 3)
    again = RunSettings.from_dict(saved)
    assert json.loads(json.dumps(again.to_dict())) == saved  # resumes write it back unchanged
    assert again == make_settings(tiny, "ocp-nsga2", pop=6, generations=2, seed=3)
    d = RunSettings("eps-sweep", pop=8, w_bounds=(0.1, 0.9)).to_dict()
    assert list(d) == SETTINGS_KEYS and d["w_bounds"] == (0.1, 0.9)
    assert d["hv"] == (1e-4, 1e8, 10.0) and d["kriging_generations"] == 30


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("w_min = 0.8\nw_max = 0.2\n", "moo.w_min: must not exceed moo.w_max"),
        ("hv_J_min = 1e9\n", "moo.hv_J_min: must be below moo.hv_J_max"),
        ("hv_acc_max = '3 m/s'\n", r"moo.hv_acc_max: wrong unit 'm/s'"),
    ],
)
def test_moo_cross_key_checks(tmp_path, table, message):
    path = tmp_path / "bad.toml"
    path.write_text(TINY + "" + table)
    with pytest.raises(ConfigError, match=message):
        make_settings(load_scenario(path), "ocp-nsga2")


def test_design_table_cross_check(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TINY + "[design]\nalpha0_min = 8\n")
    with pytest.raises(ConfigError, match="design.alpha0_min: must be below design.alpha0_max"):
        make_settings(load_scenario(path), "ocp-nsga2")
