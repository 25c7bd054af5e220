"""The work-unit runtime: spec keys cover every field, one context per spec and process,
failed records built from the task, read-only stores."""

from __future__ import annotations

import math
from dataclasses import fields, is_dataclass, replace
from typing import Any

import numpy as np
import pytest

from moo.evaluations.atlas import AtlasLine, AtlasSpec, AtlasTask
from moo.evaluations.guidance import FlightRecord, FlightTask, GuidanceSpec, PlanArrays
from moo.evaluations.run_store import EvalRecord, RunStore, StoreError
from moo.evaluations.tasks import EvalTask, ProblemSpec
from moo.runtime import RecordLog, Spec, context, failed_result, unit_of_work
from ocp.landing.design import DEFAULT_DESIGN_BOX, DesignBox

_DOC = {"ocp": {"entry": "trimmed"}, "wind": {"KW": 10.0}}
_PLAN = PlanArrays(np.arange(3.0), np.ones((3, 2)), np.zeros((3, 1)), np.zeros((3, 1)), "p")
_BOX = DesignBox(DEFAULT_DESIGN_BOX.lower, (*DEFAULT_DESIGN_BOX.upper[:3], 0.21))

#: Each concrete spec with, for every one of its fields, another value; nested
#: dataclasses (the prior, the NMPC settings, the plans) are also changed field by field.
SPECS: list[tuple[Spec, dict[str, Any]]] = [
    (
        ProblemSpec("ocp", _DOC, "a.toml", DEFAULT_DESIGN_BOX),
        {
            "kind": "exact",
            "scenario_doc": {"ocp": {"entry": "trimmed"}, "wind": {"KW": 11.0}},
            "scenario_source": "b.toml",
            "box": _BOX,
            "w_bounds": (0.0, 0.5),
            "wind_scale": 2.0,
            "fifth": "eps",
            "eps_bounds": (0.0, 3.0),
            "ga_knots": 9,
            "ga_encoding": "increments",
            "ga_dt_s": 0.25,
        },
    ),
    (
        GuidanceSpec(_DOC, "a.toml", 0, plans={"robust-plan": _PLAN}),
        {
            "scenario_doc": {"ocp": {"entry": "paper"}},
            "scenario_source": "b.toml",
            "seed": 1,
            "prior": None,  # nested: field by field below
            "nmpc": None,
            "plans": {"open-loop-optimal": _PLAN},
            "margin_s": 16.0,
            "sensing": None,  # nested: field by field below
            "nmpc_latency": False,
        },
    ),
    (
        AtlasSpec(_DOC, "a.toml", {"KW": (5.0, 10.0), "X1": (300.0,)}),
        {
            "scenario_doc": {"wind": {"KW": 12.0}},
            "scenario_source": "b.toml",
            "grid": {"KW": (5.0, 11.0), "X1": (300.0,)},
            "objective": "acc_max",
            "boundary": False,
            "stop_at_infeasible": True,
        },
    ),
]

#: Other values of the nested settings' text fields (any other text is refused).
_TEXT = {
    "transcription": "hermite-simpson",
    "wind_mode": "extrapolate",
    "solver": "rti",
    "rti_qp": "hpipm",
}


def _other(name: str, v: Any) -> Any:
    """Another valid value of a nested setting ``name`` whose value is ``v``."""
    if isinstance(v, bool):
        return not v
    if isinstance(v, int):
        return v + 1
    if isinstance(v, float):
        return v + 0.01
    if v is None:
        return 5.0
    if isinstance(v, str):
        return _TEXT.get(name, v + "-other")
    if isinstance(v, tuple):
        return (v[0] + 0.01, *v[1:])
    if isinstance(v, np.ndarray):
        return v + 1.0
    raise AssertionError(f"no other value for {name} = {v!r}")


def _nested_variants(obj: Any):
    """Copies of the dataclass ``obj`` with one field changed each: ``(name, copy)``."""
    for f in fields(obj):
        yield f.name, replace(obj, **{f.name: _other(f.name, getattr(obj, f.name))})


@pytest.mark.parametrize("spec, others", SPECS, ids=lambda v: type(v).__name__)
def test_changing_any_field_of_a_spec_changes_its_key(spec: Spec, others: dict) -> None:
    assert set(others) == {f.name for f in fields(spec)}, "a field without another value"
    keys = {spec.key}
    for name, value in others.items():
        current = getattr(spec, name)
        if value is None:  # a nested dataclass: each of its fields
            assert is_dataclass(current)
            for sub, changed in _nested_variants(current):
                k = replace(spec, **{name: changed}).key
                assert k not in keys, f"{type(spec).__name__}.{name}.{sub} left the key as it was"
                keys.add(k)
            continue
        k = replace(spec, **{name: value}).key
        assert k not in keys, f"{type(spec).__name__}.{name} left the key as it was"
        keys.add(k)
    assert replace(spec).key == spec.key  # an equal spec: the same key


def test_the_plans_arrays_are_in_the_guidance_key() -> None:
    spec = SPECS[1][0]
    for name, plan in _nested_variants(_PLAN):
        other = replace(spec, plans={"robust-plan": plan})
        assert other.key != spec.key, f"plan {name} left the key as it was"


def _built(spec: Spec) -> dict:
    return {"spec": spec, "id": object()}


def test_one_context_per_spec_and_process() -> None:
    a = SPECS[2][0]
    b = replace(a, objective="acc_max")
    ca = context(a, _built)
    assert context(a, _built) is ca
    assert context(replace(a), _built) is ca  # equal specs share it
    assert context(b, _built) is not ca and context(b, _built)["spec"] == b


def test_failed_records_come_from_their_tasks() -> None:
    ev = failed_result(EvalTask("g0-i0", 0, 0, np.zeros(5)), "error: boom\nmore", 1.5, crashes=2)
    assert (ev.key, ev.status, ev.success, ev.time_s) == ("g0-i0", "error: boom", False, 1.5)
    assert ev.extra["crashes"] == 2 and "pid" in ev.extra and math.isnan(ev.J)
    fl = failed_result(FlightTask(3, "nmpc"), "x" * 300)
    assert isinstance(fl, FlightRecord) and fl.key == "00003/nmpc" and len(fl.status) == 200
    line = failed_result(AtlasTask(2, ((0, 0),)), "", 0.5)
    assert isinstance(line, AtlasLine) and line.status == "failed" and not line.ok


@unit_of_work
def _raises(spec: Spec, task: FlightTask) -> FlightRecord:
    raise RuntimeError(f"cannot fly {task.method}")


def test_a_task_function_that_raises_returns_the_failed_record() -> None:
    rec = _raises(SPECS[1][0], FlightTask(0, "nmpc"))
    assert rec.status == "error: RuntimeError: cannot fly nmpc" and not rec.ok


def test_a_read_only_run_store_writes_nothing(tmp_path) -> None:
    rec = EvalRecord("g0-i0", 0, 0, np.zeros(2), 1.0, 2.0, "ok", True)
    with RunStore.create(tmp_path / "r", {}) as st:
        st.put(rec)
    wall = RunStore.open(tmp_path / "r", read_only=True).get_meta("wall_s")
    ro = RunStore.open(tmp_path / "r", read_only=True)
    assert [r.key for r in ro.records()] == ["g0-i0"]
    with pytest.raises(StoreError, match="read-only"):
        ro.put(replace(rec, key="g0-i1"))
    with pytest.raises(StoreError, match="read-only"):
        ro.set_meta("finished", "1")
    ro.close()
    with RunStore.open(tmp_path / "r", read_only=True) as again:
        assert again.get_meta("wall_s") == wall and again.count() == (1, 0)


def test_a_record_log_keeps_the_last_record_of_a_key(tmp_path) -> None:
    path = tmp_path / "flights.jsonl"
    with RecordLog(path, FlightRecord.from_json, "a flight record") as log:
        log.put(FlightRecord("00000/nmpc", 0, "nmpc", "error"))
        log.put(FlightRecord("00000/nmpc", 0, "nmpc", "ok", J=3.0))
    with path.open("a") as fh:
        fh.write('{"key": "00001/nm')  # torn by a kill
    ro = RecordLog(path, FlightRecord.from_json, "a flight record", read_only=True)
    assert [(r.key, r.status, r.J) for r in ro.records()] == [("00000/nmpc", "ok", 3.0)]
    with pytest.raises(RuntimeError, match="read-only"):
        ro.put(FlightRecord("00002/nmpc", 2, "nmpc", "ok"))
    RecordLog(path, FlightRecord.from_json, "a flight record").close()  # cuts the torn line
    assert path.read_text().endswith("}\n")


def test_the_records_of_every_unit_follow_the_record_protocol() -> None:
    from moo.runtime import Record

    ev = EvalRecord("g0-i0", 0, 0, np.zeros(2), 1.0, 2.0, "ok", False)
    fl = FlightRecord("00000/nmpc", 0, "nmpc", "ok")
    line = AtlasLine("line00000", 0, "error: x")
    assert all(isinstance(r, Record) for r in (ev, fl, line))
    assert (ev.ok, fl.ok, line.ok) == (False, True, False)
