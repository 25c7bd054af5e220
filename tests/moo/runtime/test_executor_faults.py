"""Crashed workers and failing tasks are recorded, retried once, and never stop a run."""

from __future__ import annotations

import numpy as np
import pytest

from moo.evaluations.problems import EvalTask, ProblemSpec
from moo.runtime.executors import DaskExecutor, PoolExecutor, SerialExecutor
from ocp.landing.design import DEFAULT_DESIGN_BOX
from tests.fault_tasks import CRASH_ONCE, EXIT, OK, RAISE, SEGFAULT, SIGKILL, SLOW, faulty


def _spec(folder) -> ProblemSpec:
    # scenario_source carries the folder for the crash-once marker; nothing is evaluated.
    return ProblemSpec("fixed-control", {}, str(folder), DEFAULT_DESIGN_BOX)


def _tasks(modes: list[int]) -> list[EvalTask]:
    return [
        EvalTask(f"g0-i{i}", 0, i, np.array([m, 10.0 + i, 1.0 + i])) for i, m in enumerate(modes)
    ]


def _by_key(results) -> dict:
    out = {}
    for r in results:
        assert r.key not in out, f"{r.key} reported twice"
        out[r.key] = r
    return out


@pytest.mark.parametrize(
    "crash",
    [
        EXIT,
        pytest.param(SIGKILL, marks=pytest.mark.slow),
        pytest.param(SEGFAULT, marks=pytest.mark.slow),
    ],
)
def test_pool_records_a_crashing_design_and_goes_on(tmp_path, crash):
    modes = [OK, crash, OK, OK]
    ex = PoolExecutor(2)
    try:
        res = _by_key(ex.run(_spec(tmp_path), _tasks(modes), fn=faulty))
    finally:
        ex.close()
    assert set(res) == {f"g0-i{i}" for i in range(len(modes))}
    bad = res["g0-i1"]
    assert not bad.success and "worker process died" in bad.status
    assert "2 attempts" in bad.status and bad.extra["crashes"] == 2
    expected = {EXIT: "exit code 3", SIGKILL: "SIGKILL", SEGFAULT: "SIGSEGV"}[crash]
    assert expected in bad.status
    for i in (0, 2, 3):  # innocent neighbours are re-run, not blamed
        r = res[f"g0-i{i}"]
        assert r.success and r.J == 10.0 + i and r.acc_max == 1.0 + i
    assert ex.crashes == 2  # the first crash among others, the isolated retry


def test_pool_retries_a_crash_once_and_keeps_the_second_result(tmp_path):
    ex = PoolExecutor(2)
    try:
        res = _by_key(ex.run(_spec(tmp_path), _tasks([OK, CRASH_ONCE, OK]), fn=faulty))
    finally:
        ex.close()
    assert all(r.success for r in res.values())
    assert (tmp_path / "g0-i1.attempted").exists()
    assert ex.crashes == 1


def test_an_uncaught_task_error_is_a_failed_design(tmp_path):
    for ex in (SerialExecutor(), PoolExecutor(2)):
        try:
            if isinstance(ex, SerialExecutor):
                with pytest.raises(MemoryError):  # in-process: the evaluator's own guard
                    list(ex.run(_spec(tmp_path), _tasks([RAISE]), fn=faulty))
                continue
            res = _by_key(ex.run(_spec(tmp_path), _tasks([OK, RAISE, OK]), fn=faulty))
        finally:
            ex.close()
        assert not res["g0-i1"].success
        assert res["g0-i1"].status == "error: MemoryError: no memory left for this design"
        assert res["g0-i0"].success and res["g0-i2"].success


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    import cloudpickle
    import dask

    from tests import fault_tasks

    cloudpickle.register_pickle_by_value(fault_tasks)  # workers need not import tests/
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster:
            with distributed.Client(cluster) as client:
                yield client


@pytest.mark.slow
def test_dask_lost_worker_and_task_error_are_recorded(tmp_path, dask_client):
    ex = DaskExecutor(client=dask_client)
    res = _by_key(ex.run(_spec(tmp_path), _tasks([OK, EXIT, RAISE, OK]), fn=faulty))
    assert set(res) == {"g0-i0", "g0-i1", "g0-i2", "g0-i3"}
    assert not res["g0-i1"].success and res["g0-i1"].status.startswith("worker lost")
    assert res["g0-i2"].status == "error: MemoryError: no memory left for this design"
    assert res["g0-i0"].success and res["g0-i3"].success
    dask_client.wait_for_workers(2, timeout=300)  # the nanny replaced the lost worker


@pytest.mark.slow
def test_dask_stopping_the_run_cancels_what_is_left(tmp_path, dask_client):
    """Closing the iteration cancels the tasks not yet done.  The cancel travels on the
    client's ordered stream to the scheduler, so a task submitted after it is scheduled
    after it; with lower priority than the 40 slow tasks, it would run after all that are
    left of them (19 s more) had they not been cancelled.  When it is done, nothing else
    is processing, and of the 40 only those had started that ran before the cancel
    arrived: the first, its worker's next one, the other worker's first and next (4,
    measured 4; 6 leaves room for a slow delivery of the cancel)."""
    ex = DaskExecutor(client=dask_client)
    it = ex.run(_spec(tmp_path), _tasks([SLOW] * 40), fn=faulty)  # 20 s of work
    first = next(it)
    assert first.success
    it.close()  # what Ctrl-C (KeyboardInterrupt) in the caller does to the generator
    after = EvalTask("after", 0, 0, np.array([OK, 1.0, 2.0]))
    assert dask_client.submit(faulty, _spec(tmp_path), after, pure=False).result().J == 1.0
    assert not any(dask_client.processing().values()), "tasks still running after the stop"
    started = list(tmp_path.glob("g0-i*.started"))
    assert 1 <= len(started) <= 6, sorted(p.name for p in started)


def _chain_run(executor, folder) -> list[str]:
    """Two chains of three tasks fed to ``executor`` through a live queue: each task is
    queued only when the one before it in its chain has come back (as a chain of warm
    starts does).  The keys in the order they came."""
    from collections import deque

    queue = deque(
        EvalTask(f"{c}-0", 0, 0, np.array([OK, float(i), 0.0])) for i, c in enumerate("ab")
    )
    came = []
    for rec in executor.run(_spec(folder), queue, fn=faulty):
        came.append(rec.key)
        chain, step = rec.key.split("-")
        if int(step) < 2:
            queue.append(EvalTask(f"{chain}-{int(step) + 1}", 0, 0, np.array([OK, 0.0, 0.0])))
    return came


def _in_chain_order(came: list[str]) -> None:
    assert sorted(came) == ["a-0", "a-1", "a-2", "b-0", "b-1", "b-2"]
    for chain in "ab":
        assert [k for k in came if k.startswith(chain)] == [f"{chain}-{i}" for i in range(3)]


@pytest.mark.parametrize("workers", [1, 2])
def test_tasks_queued_while_the_records_come_are_run(tmp_path, workers):
    ex = SerialExecutor() if workers == 1 else PoolExecutor(workers)
    try:
        _in_chain_order(_chain_run(ex, tmp_path))
    finally:
        ex.close()


@pytest.mark.slow
def test_dask_runs_the_tasks_queued_while_the_records_come(tmp_path, dask_client):
    _in_chain_order(_chain_run(DaskExecutor(client=dask_client), tmp_path))
