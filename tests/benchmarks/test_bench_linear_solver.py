"""benchmarks/bench_linear_solver.py's solver specs (no solve, no timing)."""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def bench(monkeypatch):
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))
    path = REPO / "benchmarks" / "bench_linear_solver.py"
    spec = importlib.util.spec_from_file_location("bench_linear_solver", path)
    mod = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "bench_linear_solver", mod)
    spec.loader.exec_module(mod)
    return mod


def test_a_solver_spec_is_a_name_and_its_ipopt_options(bench) -> None:
    assert bench.solver_spec("mumps") == ("mumps", {})
    assert bench.solver_spec("mumps:mumps_pivot_order=5,mumps_permuting_scaling=-1") == (
        "mumps",
        {"mumps_pivot_order": 5, "mumps_permuting_scaling": -1},
    )
    assert bench.solver_spec("spral:spral_ordering=matching") == (
        "spral",
        {"spral_ordering": "matching"},
    )
    for bad in ("mumps:pivot", ":mumps_scaling=0", "mumps:=3"):
        with pytest.raises(argparse.ArgumentTypeError, match="OPTION=VALUE|names no linear"):
            bench.solver_spec(bad)
    args = bench.parser().parse_args(["--runs", "2", "--solvers", "mumps", "spral"])
    assert args.runs == 2 and args.solvers == ["mumps", "spral"]
