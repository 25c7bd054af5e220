"""Multiobjective runs on a small scenario: OCP front beats the paper's GA, failures are
recorded, results do not depend on the number of workers, Dask equals the pool."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TINY

from moo.metrics import dominates_front, pareto_mask
from moo.problems import EvalTask, ProblemSpec, run_task
from moo.store import RunStore
from moo.studies.runs import make_settings, run_study
from ocp.config import ConfigError
from ocp.scenario import load_scenario


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("scen") / "tiny.toml"
    path.write_text(TINY)
    return load_scenario(path)


def _rows(folder):
    with RunStore.open(folder) as st:
        return {r.key: (tuple(r.x), r.J, r.acc_max, r.status, r.iterations, r.warm_key)
                for r in st.records()}


def _front(folder):
    with RunStore.open(folder) as st:
        return np.array([r.objectives for r in st.records() if r.success])


@pytest.fixture(scope="module")
def serial_run(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "serial"
    s = run_study(tiny, "ocp-nsga2", out, workers=1, plots=False, pop=6, generations=2, seed=3)
    return out, s


def test_ocp_run_summary_and_warm_starts(serial_run):
    out, s = serial_run
    assert s["evaluations_total"] == 12 and s["evaluations_new"] == 12
    assert s["failed"] == 0 and 0.5 < s["hypervolume"] < 1.0
    rows = _rows(out)
    # generation 0 cold, generation 1 warm-started from generation 0 only
    assert all(r[5] is None for k, r in rows.items() if k.startswith("g0000"))
    assert all(r[5].startswith("g0000") for k, r in rows.items() if k.startswith("g0001"))
    assert (out / "pareto.csv").exists() and (out / "settings.json").exists()


@pytest.mark.slow
def test_results_do_not_depend_on_workers(serial_run, tiny, tmp_path):
    out, _ = serial_run
    s2 = run_study(tiny, "ocp-nsga2", tmp_path / "two", workers=2, plots=False, pop=6,
                   generations=2, seed=3)
    assert s2["evaluations_total"] == 12
    assert _rows(tmp_path / "two") == _rows(out)


@pytest.mark.slow
def test_dask_cluster_gives_the_pool_results(serial_run, tiny, tmp_path):
    distributed = pytest.importorskip("distributed")
    from moo.parallel import DaskExecutor
    from moo.studies.runs import RunSettings, Session, run_ga

    out, _ = serial_run
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        s = run_study(tiny, "ocp-nsga2", tmp_path / "dask", scheduler=cluster.scheduler_address,
                      plots=False, pop=6, generations=2, seed=3)
    assert s["evaluations_total"] == 12
    assert _rows(tmp_path / "dask") == _rows(out)
    assert RunSettings and Session and run_ga and DaskExecutor  # public names exist


def test_ocp_front_dominates_the_paper_baseline(serial_run, tiny, tmp_path):
    out, s = serial_run
    b = run_study(tiny, "ga-baseline", tmp_path / "ga", workers=1, plots=False, pop=6,
                  generations=2, seed=3)
    ocp_F, ga_F = _front(out), _front(tmp_path / "ga")
    assert dominates_front(ocp_F, ga_F) == 1.0
    assert s["hypervolume"] > b["hypervolume"] + 0.3
    assert ocp_F[pareto_mask(ocp_F)][:, 0].min() < 0.01 * ga_F[:, 0].min()


def test_failed_solves_are_recorded_not_fatal(tiny, tmp_path):
    path = tmp_path / "hard.toml"
    path.write_text(TINY + "[solver]\nmax_iter = 3\n")
    sc = load_scenario(path)
    s = run_study(sc, "ocp-nsga2", tmp_path / "hard", workers=1, plots=False, pop=4,
                  generations=1)
    assert s["evaluations_total"] == 4 and s["failed"] == 4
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
    # each epsilon point honours its bound; the sweep is warm-started along the chain
    for k in ("eps-0000", "eps-0001", "eps-0002", "eps-0003"):
        assert recs[k].acc_max <= recs[k].extra["eps"] + 1e-4
    assert recs["eps-0001"].warm_key == "eps-0000"
    w = run_study(tiny, "weighted-sweep", tmp_path / "ws", plots=False, evaluations=4)
    assert w["evaluations_total"] == 4
    k = run_study(tiny, "ga-kriging", tmp_path / "kr", workers=1, plots=False, pop=6,
                  evaluations=12)
    assert k["evaluations_total"] == 12
    with RunStore.open(tmp_path / "kr") as st:
        gens = sorted({r.generation for r in st.records()})
    assert gens == [0, 1, 2]  # 6 LHS samples + 2 rounds of 3 infill samples


def test_moo_table_is_validated(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TINY + "[moo]\npop = 2\n")
    with pytest.raises(ConfigError, match="moo.pop"):
        make_settings(load_scenario(path), "ocp-nsga2")
