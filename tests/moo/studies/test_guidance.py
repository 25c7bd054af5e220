"""The guidance Monte Carlo: methods, records, statistics, the resumable run folder, the
executors (a lost worker is a recorded failure) and the command line's bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from moo.evaluations.guidance import (
    METHODS,
    FlightRecord,
    FlightTask,
    GuidanceSpec,
    fly_task,
    parse_methods,
    summarize_records,
)
from ocp.config import ConfigError


def _rec(draw: int, method: str, crashed: bool, J: float = 1.0, **kw) -> FlightRecord:
    return FlightRecord(
        f"{draw:05d}/{method}",
        draw,
        method,
        kw.pop("status", "ok"),
        crashed=crashed,
        stabilized=not crashed,
        h_margin_m=0.0 if crashed else 15.0,
        J=J,
        acc_max=1.0,
        **kw,
    )


def test_methods_are_the_issues_eight_in_report_order() -> None:
    assert METHODS == (
        "nmpc",
        "open-loop-optimal",
        "robust-plan",
        "constant-pitch",
        "max-alpha",
        "altitude-guidance",
        "ground-speed",
        "no-reaction",
    )
    assert parse_methods("no-reaction, nmpc") == ("nmpc", "no-reaction")
    assert parse_methods(None) == parse_methods("all") == METHODS
    with pytest.raises(ConfigError, match="unknown method 'pid'; allowed nmpc"):
        parse_methods("nmpc,pid")
    with pytest.raises(ConfigError, match="no method given"):
        parse_methods(" , ")


def test_records_round_trip_through_json_with_nan_as_null() -> None:
    r = _rec(3, "nmpc", True, J=math.inf, nmpc={"solve_ms": [1.5, 2.0], "fallbacks": 1})
    d = r.to_json()
    assert d["J"] is None and json.loads(json.dumps(d)) == d
    back = FlightRecord.from_json(d)
    assert back.key == r.key and back.crashed and math.isnan(back.J)
    assert back.nmpc == r.nmpc


def test_summary_counts_crashes_failures_and_lethal_draws() -> None:
    recs = [
        _rec(0, "ground-speed", False, J=2.0),
        _rec(1, "ground-speed", True),
        _rec(2, "ground-speed", False, J=4.0),
        _rec(0, "nmpc", False, J=1.0, nmpc={"solve_ms": [10.0, 20.0, 30.0], "fallbacks": 2}),
        _rec(1, "nmpc", True, nmpc={"solve_ms": [40.0], "fallbacks": 1, "late": 1}),
        _rec(2, "nmpc", False, status="worker process died (exit code 3); 2 attempts"),
        _rec(5, "nmpc", False),  # beyond the draws asked for: not counted
    ]
    s = summarize_records(recs, ("nmpc", "ground-speed"), draws=3)
    gs, nm = s["methods"]["ground-speed"], s["methods"]["nmpc"]
    assert gs["p_crash"] == pytest.approx(1 / 3) and gs["flights"] == 3 and gs["failed"] == 0
    assert gs["J_median"] == 4.0  # the crash counts as infinitely bad
    assert nm["flights"] == 2 and nm["failed"] == 1 and nm["J_median"] is None  # inf -> null
    assert s["nmpc_solve_ms"] == {
        "median": 25.0,
        "p95": pytest.approx(38.5),
        "max": 40.0,
        "solves": 4,
    }
    assert s["nmpc_fallbacks"] == 3 and s["nmpc_late"] == 1
    assert s["lethal_draws"] == [1]  # draw 1 crashed both methods


@pytest.fixture(scope="module")
def spec():
    pytest.importorskip("jsbsim")
    from ocp.scenario import load_scenario

    sc = load_scenario()
    return GuidanceSpec(dict(sc.raw), str(sc.source), seed=0)


def test_every_method_is_compared_with_the_nmpc_on_the_same_draws() -> None:
    recs = [_rec(d, "nmpc", d == 5, J=100.0) for d in range(20)]
    recs += [_rec(d, "ground-speed", d in (1, 2, 3), J=150.0) for d in range(20)]
    recs += [_rec(d, "no-reaction", True) for d in range(10)]  # flew half the draws
    s = summarize_records(recs, ("nmpc", "ground-speed", "no-reaction"), 20)
    gs = s["methods"]["ground-speed"]
    assert "paired_vs_nmpc" not in s["methods"]["nmpc"]
    pv = gs["paired_vs_nmpc"]
    assert (pv["nmpc_better"], pv["nmpc_worse"]) == (3, 1)
    assert pv["p_value"] == pytest.approx(2 * (1 + 4) / 16)  # exact McNemar, 3 against 1
    assert pv["J_ratio_median"] == pytest.approx(1.5) and pv["pairs"] == 16
    nr = s["methods"]["no-reaction"]["paired_vs_nmpc"]
    assert (nr["nmpc_better"], nr["nmpc_worse"], nr["pairs"]) == (9, 0, 0)  # draw 5: both
    assert nr["J_ratio_median"] is None
    lo, hi = gs["p_crash_exact"]
    assert lo == pytest.approx(0.0321, abs=1e-3) and hi == pytest.approx(0.3789, abs=1e-3)


def test_the_draws_sensors_are_the_same_for_every_method(spec) -> None:
    from moo.evaluations.guidance import flight_context
    from ocp.guidance.sensing import SensingModel

    ctx = flight_context(spec)
    assert ctx.sensors(3) == SensingModel().draw(spec.seed, 3)
    assert ctx.sensors(3) != ctx.sensors(4)
    assert not spec.ideal_sensors and spec.nmpc_latency


def test_a_flight_that_cannot_be_flown_is_a_recorded_result(spec) -> None:
    r = fly_task(spec, FlightTask(0, "robust-plan"))  # no plan in this spec
    assert not r.ok and r.status == "error: ValueError: no plan for 'robust-plan' in this run"


def test_a_lost_worker_is_recorded_and_the_others_fly(spec) -> None:
    from moo.runtime.executors import PoolExecutor
    from tests.fault_tasks import faulty_flight

    ex = PoolExecutor(2)
    try:
        tasks = [FlightTask(0, "exit"), FlightTask(1, "no-reaction")]
        out = {r.key: r for r in ex.run(spec, tasks, faulty_flight)}
    finally:
        ex.close()
    assert out["00000/exit"].status.startswith("worker process died (exit code 3)")
    ok = out["00001/no-reaction"]
    assert ok.ok and ok.crashed  # holding the trim through a draw of the prior


def _cli(*argv: str) -> subprocess.CompletedProcess:
    """The ``landing-opt`` console entry point in a fresh process."""
    code = "import sys; from moo.cli.app import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run(
        [sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--methods", "nmpc,pid"], "unknown method 'pid'"),
        (["--methods", ","], "no method given"),
        (["--draws", "0"], "out of range; allowed an integer >= 1"),
        (["--seed", "-1"], "allowed an integer >= 0"),
    ],
)
def test_bad_montecarlo_input_is_one_line_and_status_2(tmp_path, argv, message) -> None:
    p = _cli("guidance", "montecarlo", *argv, "--out", str(tmp_path / "run"))
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and p.stdout == ""
    assert not (tmp_path / "run").exists()  # refused before any work


def test_an_occupied_out_folder_and_a_wrong_resume_are_refused(tmp_path) -> None:
    (tmp_path / "x.txt").write_text("keep me")
    p = _cli("guidance", "montecarlo", "--out", str(tmp_path), "--draws", "1")
    assert p.returncode == 2 and "holds other files" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    p = _cli("guidance", "montecarlo", "--resume", str(tmp_path))
    assert p.returncode == 2 and "not a guidance Monte Carlo" in p.stderr
    p = _cli("guidance", "fly", "--method", "pid", "--out", str(tmp_path / "f"))
    assert p.returncode == 2 and "unknown; allowed nmpc" in p.stderr
    assert (tmp_path / "x.txt").read_text() == "keep me"


def _strip(records: dict) -> dict:
    return {k: {**r.to_json(), "time_s": 0} for k, r in records.items()}


def test_a_killed_run_resumes_to_the_flights_of_an_uninterrupted_one(tmp_path) -> None:
    pytest.importorskip("jsbsim")
    from moo.studies.guidance import read_flights, run_montecarlo
    from ocp.scenario import load_scenario

    sc = load_scenario()
    kw = dict(draws=2, seed=0, methods="no-reaction,ground-speed", workers=1)
    full = run_montecarlo(sc, tmp_path / "full", **kw)
    assert full.flights_new == 4 and full.to_json()["failed"] == 0
    j = full.to_json()
    for key in ("draws", "seed", "methods", "nmpc_solve_ms", "nmpc_fallbacks"):
        assert key in j
    assert j["ideal_sensors"] is False
    assert set(j["methods"]["ground-speed"]) >= {
        "p_crash",
        "p_crash_ci",
        "p_crash_exact",
        "p_stabilized",
        "J_median",
        "acc_max_median",
        "h_margin_p5_m",
    }
    assert (tmp_path / "full" / "report.html").stat().st_size > 10_000
    # a run killed after its first flight, while writing the second line
    lines = (tmp_path / "full" / "flights.jsonl").read_text().splitlines()
    cut = tmp_path / "cut"
    cut.mkdir()
    for name in ("montecarlo.json", "plans.npz", "draws.json"):
        (cut / name).write_bytes((tmp_path / "full" / name).read_bytes())
    (cut / "flights.jsonl").write_text(lines[0] + "\n" + lines[1][:40])
    res = run_montecarlo(None, cut, resume=True, workers=1)
    assert res.flights_new == 3
    assert _strip(read_flights(cut / "flights.jsonl")) == _strip(
        read_flights(tmp_path / "full" / "flights.jsonl")
    )
    assert res.to_json()["methods"] == j["methods"]
    # more draws add flights and keep the earlier ones; another seed is refused
    more = run_montecarlo(None, cut, resume=True, draws=3, workers=1)
    assert more.flights_new == 2 and more.draws == 3
    with pytest.raises(ConfigError, match="flies with real sensing"):
        run_montecarlo(None, cut, resume=True, ideal_sensors=True)
    with pytest.raises(ConfigError, match="the run in .* has seed 0"):
        run_montecarlo(None, cut, resume=True, seed=1)
    with pytest.raises(ConfigError, match="below the run's 3"):
        run_montecarlo(None, cut, resume=True, draws=2)


@pytest.mark.slow
def test_the_monte_carlo_runs_on_a_dask_cluster_with_the_same_flights(tmp_path) -> None:
    """``--scheduler``: the same flights as in this process (LocalCluster on loopback)."""
    distributed = pytest.importorskip("distributed")
    pytest.importorskip("jsbsim")
    from moo.studies.guidance import read_flights, run_montecarlo
    from ocp.scenario import load_scenario

    sc = load_scenario()
    kw = dict(draws=2, seed=5, methods="altitude-guidance")
    local = run_montecarlo(sc, tmp_path / "local", workers=1, **kw)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        remote = run_montecarlo(sc, tmp_path / "dask", scheduler=cluster.scheduler_address, **kw)
    assert remote.workers == 2 and remote.flights_new == 2
    assert _strip(read_flights(tmp_path / "dask" / "flights.jsonl")) == _strip(
        read_flights(tmp_path / "local" / "flights.jsonl")
    )
    assert remote.to_json()["methods"] == local.to_json()["methods"]
