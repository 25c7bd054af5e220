"""pyproject.toml's dependencies: every one has a floor to test, no extra repeats another."""

from __future__ import annotations

import importlib.util
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _floors_module():
    spec = importlib.util.spec_from_file_location("floors", ROOT / ".ci" / "floors.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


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
    seen: dict[str, str] = {}
    for extra, reqs in extras.items():
        for req in reqs:
            if req.startswith(f"{name}["):
                continue
            dist = req.split(">=")[0].split("[")[0].strip().lower()
            assert dist not in seen, f"{dist} in extras {seen[dist]!r} and {extra!r}"
            seen[dist] = extra
