"""Equal compute in a comparison: CPU seconds of each run's own processes, not wall time.

The store counts the CPU time of its process and of the evaluations run in workers; the
GA loop and the Kriging-EI loop stop after the generation (round) that passes
``max_cpu_s``; a comparison gives every stochastic method the median CPU time of the
ocp-nsga2 seeds, fixed once for the folder, and reports per method the CPU time and the
evaluations each used.
"""

from __future__ import annotations

import json
import time

import pytest

from moo.evaluations.run_store import RunStore
from moo.studies.compare import BUDGET_FILE, run_comparison
from moo.studies.runs import load_settings, run_study
from ocp.scenario import load_scenario
from tests.conftest import TINY


@pytest.fixture
def scenario(tmp_path):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY + "generations = 1\n")
    return load_scenario(str(scen))


def _busy(seconds: float) -> None:
    t0 = time.process_time()
    while time.process_time() - t0 < seconds:
        sum(i * i for i in range(1000))


def test_store_counts_its_cpu_and_the_workers(tmp_path):
    store = RunStore.create(tmp_path / "r", {"method": "ga-baseline"})
    c0 = store.cpu_s()
    _busy(0.2)
    store.add_worker_cpu(5.0)
    store.add_worker_cpu(-1.0)  # never negative
    c1 = store.cpu_s()
    assert 5.2 <= c1 - c0 < 5.2 + 0.5
    store.close()
    again = RunStore.open(tmp_path / "r", read_only=True)
    try:
        assert again.cpu_s() == pytest.approx(c1, abs=0.05)  # saved, accumulated
    finally:
        again.close()


def test_a_finished_run_keeps_its_times_in_later_sessions(tmp_path):
    """The session that finishes a run counts to its close (the run's outputs are its
    time); a later session (one that only completes them) adds nothing: a comparison's
    budget is the OCP study's CPU time per seed."""
    store = RunStore.create(tmp_path / "r", {"method": "ocp-nsga2"})
    _busy(0.1)
    store.mark_finished()
    _busy(0.2)  # the outputs
    store.mark_finished()  # again: no change
    done = store.cpu_s()
    store.close()
    saved = RunStore.open(tmp_path / "r", read_only=True)
    wall = float(saved.get_meta("wall_s"))
    saved.close()
    later = RunStore.open(tmp_path / "r")
    _busy(0.3)
    later.mark_finished()
    later.close()
    ro = RunStore.open(tmp_path / "r", read_only=True)
    try:
        assert ro.finished and ro.cpu_s() == pytest.approx(done, abs=0.02) and done > 0.3
        assert float(ro.get_meta("wall_s")) == wall
    finally:
        ro.close()


@pytest.mark.parametrize("method", ["ga-baseline", "ga-kriging"])
def test_cpu_budget_stops_the_loop(scenario, tmp_path, method):
    """A budget passed by the first generation (round): nothing after it is evaluated,
    however many generations are allowed."""
    s = run_study(
        scenario, method, tmp_path / "k", plots=False, pop=4, generations=50, max_cpu_s=1e-3
    )
    assert s["evaluations_total"] == 4  # the first generation / the initial samples
    s2 = run_study(scenario, method, tmp_path / "k2", plots=False, pop=4, generations=2)
    assert s2["evaluations_total"] > 4  # without the budget the loop goes on


@pytest.mark.slow
def test_comparison_gives_every_method_the_ocp_cpu_time(scenario, tmp_path):
    methods = ("ocp-nsga2", "ga-baseline", "ga-kriging")
    c = run_comparison(scenario, tmp_path / "c", workers=1, seeds=1, methods=methods, pop=4)
    budget = c["budget"]["cpu_s_per_seed"]
    assert budget == pytest.approx(c["methods"]["ocp-nsga2"]["cpu_s"])
    assert "CPU" in c["budget"]["rule"] and budget > 0
    saved = json.loads((tmp_path / "c" / BUDGET_FILE).read_text())
    assert saved["cpu_s"] == budget
    for m in ("ga-baseline", "ga-kriging"):
        d = c["methods"][m]
        st = load_settings(tmp_path / "c" / m / "seed-0")
        assert st.max_cpu_s == budget and st.generations > 1000  # the budget, not a count
        # stopped after the generation that passed the budget: at or just beyond it
        assert d["cpu_s"] >= budget
        assert d["evaluations_per_seed"][0] == d["evaluations"] > 4
        assert d["cpu_s_per_seed"] == [d["cpu_s"]]
    assert load_settings(tmp_path / "c" / "ocp-nsga2" / "seed-0").max_cpu_s == 0.0


def test_a_run_killed_while_writing_its_outputs_is_completed(tmp_path):
    """A sub-run whose evaluations finished but whose outputs were cut short (killed while
    writing them) is resumed by the comparison: the outputs come back, with no new
    evaluation and the run's CPU time unchanged."""
    import shutil

    from moo.studies.compare import _complete
    from moo.studies.runs import resume_study, run_study
    from ocp.scenario import load_scenario
    from tests.conftest import TINY

    path = tmp_path / "tiny.toml"
    path.write_text(TINY.replace('KW = "15 m/s"', 'KW = "0 m/s"'))
    d = tmp_path / "run"
    run_study(load_scenario(path), "ga-baseline", d, workers=1, plots=False, pop=10, generations=2)
    assert _complete(d)
    with RunStore.open(d, read_only=True) as st:
        count, cpu = st.count(), st.cpu_s()
    for name in ("summary.json", "solution.csv"):
        (d / name).unlink()
    shutil.rmtree(d / "pareto")
    assert not _complete(d)
    resume_study(d, workers=1, plots=False)
    assert _complete(d) and (d / "solution.csv").exists() and any((d / "pareto").iterdir())
    with RunStore.open(d, read_only=True) as st:
        assert st.count() == count and st.cpu_s() == cpu
