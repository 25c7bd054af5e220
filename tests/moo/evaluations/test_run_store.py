"""Run store: evaluations committed as they complete, read back, checked, exported."""

from __future__ import annotations

import csv
import gc

import numpy as np
import pytest

from moo.evaluations.run_store import EvalRecord, RunStore, StoreError, design_hash


def _rec(key: str, x, J: float, acc: float, ok: bool = True) -> EvalRecord:
    return EvalRecord(
        key,
        0,
        int(key[-1]),
        np.asarray(x, float),
        J,
        acc,
        "Solve_Succeeded" if ok else "Infeasible_Problem_Detected",
        ok,
        7,
        0.5,
        extra={"pid": 1},
        warm=b"\x00\x01" if ok else None,
    )


def test_put_get_and_reopen(tmp_path):
    run = tmp_path / "run"
    with RunStore.create(run, {"method": "ocp-nsga2"}, "x = 1\n") as st:
        st.put(_rec("g0000-i0000", [0.1, 0.2, 0.3, -0.1, 0.5], 10.0, 2.0))
        st.put(_rec("g0000-i0001", [0.2, 0.2, 0.3, -0.1, 0.5], np.nan, np.nan, ok=False))
        assert st.count() == (2, 1)
    st = RunStore.open(run)
    rec = st.get("g0000-i0000", with_warm=True)
    assert rec.J == 10.0 and rec.iterations == 7 and rec.warm == b"\x00\x01"
    assert rec.extra == {"pid": 1}
    failed = st.get("g0000-i0001")
    assert not failed.success and np.isnan(failed.J)
    assert failed.status == "Infeasible_Problem_Detected"
    assert st.get("g0009-i0000") is None
    assert [r.key for r in st.records()] == ["g0000-i0000", "g0000-i0001"]
    assert (run / "scenario.toml").read_text() == "x = 1\n"
    assert st.settings == {"method": "ocp-nsga2"}
    st.close()


def test_create_refuses_existing_run_and_open_needs_one(tmp_path):
    RunStore.create(tmp_path / "r", {"method": "m"}).close()
    with pytest.raises(StoreError, match="--resume"):
        RunStore.create(tmp_path / "r", {"method": "m"})
    with pytest.raises(StoreError, match="not a run folder"):
        RunStore.open(tmp_path / "nothing")


def test_duplicate_key_is_rejected(tmp_path):
    with RunStore.create(tmp_path / "r", {}) as st:
        st.put(_rec("g0000-i0000", [1.0], 1.0, 1.0))
        with pytest.raises(Exception, match="UNIQUE"):
            st.put(_rec("g0000-i0000", [1.0], 1.0, 1.0))


def test_check_design_detects_changed_settings(tmp_path):
    with RunStore.create(tmp_path / "r", {}) as st:
        st.put(_rec("g0000-i0000", [1.0, 2.0], 1.0, 1.0))
        assert st.check_design("g0000-i0000", np.array([1.0, 2.0])).J == 1.0
        with pytest.raises(StoreError, match="another design"):
            st.check_design("g0000-i0000", np.array([1.0, 2.0 + 1e-12]))
    assert design_hash(np.array([1.0, 2.0])) != design_hash(np.array([2.0, 1.0]))


def test_pareto_csv_holds_only_nondominated_feasible(tmp_path):
    with RunStore.create(tmp_path / "r", {}) as st:
        st.put(_rec("g0000-i0000", [1.0], 10.0, 2.0))
        st.put(_rec("g0000-i0001", [2.0], 20.0, 3.0))  # dominated
        st.put(_rec("g0000-i0002", [3.0], 5.0, 4.0))
        st.put(_rec("g0000-i0003", [4.0], np.nan, np.nan, ok=False))
        path = st.write_pareto_csv(("a",))
    rows = list(csv.DictReader(path.open()))
    assert [r["key"] for r in rows] == ["g0000-i0002", "g0000-i0000"]
    assert float(rows[1]["acc_max"]) == 2.0


def test_wall_time_accumulates_over_sessions(tmp_path):
    st = RunStore.create(tmp_path / "r", {})
    st.close()
    w1 = float(RunStore.open(tmp_path / "r").get_meta("wall_s"))
    st = RunStore.open(tmp_path / "r")
    assert st.wall_s() >= w1
    st.close()


def test_wall_time_of_a_killed_session_is_not_lost(tmp_path):
    """A session killed before closing saved no wall time; its evaluations' wall_at does
    (a wall-time budget would otherwise start again from zero on resume)."""
    st = RunStore.create(tmp_path / "r", {})
    st._wall_before = 100.0  # as if an earlier run of the folder had taken 100 s
    rec = st.put(_rec("g0000-i0000", [0.1, 0.2], 1.0, 1.0))
    assert rec.wall_at >= 100.0
    del st  # killed: close() never ran, no wall_s saved (the connection is dropped)
    gc.collect()
    assert RunStore.open(tmp_path / "r").get_meta("wall_s") is None
    again = RunStore.open(tmp_path / "r")
    assert again.wall_s() >= rec.wall_at
    again.close()


def test_update_many_rewrites_the_measurements_and_keeps_the_rest(tmp_path):
    run = tmp_path / "run"
    with RunStore.create(run, {"method": "ga-baseline"}) as st:
        for i in range(3):
            st.put(_rec(f"g0000-i000{i}", [0.1 * i, 0.2, 0.3, -0.1], 10.0 + i, 2.0))
        st.update_many(
            [
                ("g0000-i0000", 11.0, 2.5, True, "simulated", {"ruler": True}),
                ("g0000-i0002", np.nan, np.nan, False, "infeasible on the ruler", {"ruler": True}),
            ]
        )
    st = RunStore.open(run, read_only=True)
    a, b, c = (st.get(f"g0000-i000{i}", with_warm=True) for i in range(3))
    assert (a.J, a.acc_max, a.success, a.extra) == (11.0, 2.5, True, {"ruler": True})
    assert a.iterations == 7 and a.warm == b"\x00\x01"  # design, times, warm start stay
    assert (b.J, b.success, b.extra) == (11.0, True, {"pid": 1})
    assert np.isnan(c.J) and not c.success and c.status == "infeasible on the ruler"
    assert st.count() == (3, 1)
