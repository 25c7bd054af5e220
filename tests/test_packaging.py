"""pyproject.toml's dependencies: every one has a tested floor, no extra repeats another."""

from __future__ import annotations

import importlib.util
import json
import tomllib
from pathlib import Path

import pytest
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
RESULT = ROOT / "benchmarks" / "results" / "lowest_versions.json"


def _floors_module():
    spec = importlib.util.spec_from_file_location("floors", ROOT / ".ci" / "floors.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _dist(req: str) -> str:
    """The distribution name of a requirement such as ``dask[distributed]>=2024.1``."""
    return req.split(">=")[0].split("[")[0].strip().lower()


def _pins(pins: list[str]) -> dict[str, str]:
    """``{name: version}`` of ``name[extras]==version`` pins."""
    return {_dist(p.split("==")[0]): p.split("==")[1] for p in pins}


def test_every_requirement_has_a_floor() -> None:
    pins = _floors_module().floors(PROJECT)
    assert len(pins) == len(set(pins)) >= len(PROJECT["dependencies"])


def test_a_requirement_without_a_floor_is_named() -> None:
    bad = {**PROJECT, "dependencies": [*PROJECT["dependencies"], "numpy"]}
    with pytest.raises(ValueError, match="'numpy' has no '>=' floor"):
        _floors_module().floors(bad)


def test_no_extra_repeats_a_requirement() -> None:
    extras = PROJECT["optional-dependencies"]
    name = PROJECT["name"]
    seen = {_dist(req): "dependencies" for req in PROJECT["dependencies"]}
    for extra, reqs in extras.items():
        for req in reqs:
            if req.startswith(f"{name}["):
                continue
            dist = _dist(req)
            assert dist not in seen, f"{dist} in {seen[dist]!r} and extra {extra!r}"
            seen[dist] = extra


def _record_problems(record: dict, project: dict) -> list[str]:
    """What makes ``record`` (a ``.ci/lowest-versions`` result) no proof of ``project``'s
    floors: each floor that differs, a version the run installed other than its recorded
    floor, a failed run."""
    declared, recorded = _pins(_floors_module().floors(project)), _pins(record["floors"])
    out = [
        f"{n}: recorded floor {recorded.get(n)}, pyproject.toml {declared.get(n)}"
        for n in sorted(declared.keys() | recorded.keys())
        if recorded.get(n) != declared.get(n)
    ]
    out += [
        f"{n}: installed {v} in the run at the floor {recorded[_dist(n)]}"
        for n, v in record["installed"].items()
        if Version(v) != Version(recorded[_dist(n)])
    ]
    if not (record["passed"] and record["tests"]["tests"] > 500):
        out.append(f"the run did not pass: {record['tests']}")
    return out


def test_the_recorded_run_at_the_floors_passed_at_todays_floors() -> None:
    """``.ci/lowest-versions`` writes this record; a floor changed without a new run fails."""
    problems = _record_problems(json.loads(RESULT.read_text()), PROJECT)
    assert not problems, "re-run .ci/lowest-versions: " + "; ".join(problems)


def test_a_changed_floor_is_named() -> None:
    pins = _floors_module().floors(PROJECT)
    record = {
        "floors": pins,
        "installed": _pins(pins),
        "tests": {"tests": 501, "failures": 0, "errors": 0, "skipped": 0},
        "passed": True,
    }
    assert _record_problems(record, PROJECT) == []
    deps = [d for d in PROJECT["dependencies"] if not d.startswith("numpy")]
    raised = {**PROJECT, "dependencies": [*deps, "numpy>=2.1"]}
    assert _record_problems(record, raised) == ["numpy: recorded floor 2.0, pyproject.toml 2.1"]
    other = {**record, "installed": {**record["installed"], "scipy": "1.17.1"}}
    assert _record_problems(other, PROJECT) == [
        f"scipy: installed 1.17.1 in the run at the floor {_pins(pins)['scipy']}"
    ]
    failed = {**record, "passed": False}
    assert _record_problems(failed, PROJECT)[0].startswith("the run did not pass")
