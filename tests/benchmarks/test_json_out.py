"""Every benchmark takes ``--json-out FILE`` and writes its result with the run's provenance.

Each ``benchmarks/bench_*.py`` and each script of :data:`MEASURING` builds its command
line in ``parser()`` with ``_results.add_json_out``; one child process imports them all
(their imports and ``sys.path`` changes stay out of the test process) and reports each
parser's ``--json-out`` option, so a new benchmark without it fails here.
The shared writer ``_results.save`` is checked on a planted result.  No benchmark runs.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
sys.path.insert(0, str(BENCH))
import _results as res  # noqa: E402

#: The scripts besides ``bench_*.py`` that measure what a page reports.
MEASURING = (
    "fatrop_windshear.py",
    "validation_replays.py",
    "aero_validation.py",
    "abort_landing_tables.py",
    "atlas_tables.py",
    "guidance_laws_table.py",
    "robust_plan_tables.py",
    "ruler_mesh.py",
    "ocp_guide_tables.py",
    "aircraft_tables.py",
)
SCRIPTS = sorted([*BENCH.glob("bench_*.py"), *(BENCH / name for name in MEASURING)])

#: Imports every script given on the command line and prints, per script, its parser's
#: ``--json-out`` option (help text, default, parsed value) or the error that stopped it.
PROBE = r"""
import importlib.util, json, sys
from pathlib import Path

out = {}
for path in map(Path, sys.argv[1:]):
    try:
        spec = importlib.util.spec_from_file_location(f"probe_{path.stem}", path)
        mod = sys.modules[spec.name] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        ap = mod.parser()
        action = ap._option_string_actions.get("--json-out")
        if action is None:
            out[path.name] = {"error": "no --json-out option"}
            continue
        parsed = ap.parse_args(["--json-out", "x/result.json"]).json_out
        out[path.name] = {
            "help": action.help,
            "default": None if action.default is None else str(action.default),
            "parsed": [type(parsed).__name__, str(parsed)],
            "in_help": "--json-out" in ap.format_help(),
            "counts": {
                name: getattr(ap._option_string_actions[name].type, "__name__", None)
                for name in ("--runs", "--repeats", "--replicates")
                if name in ap._option_string_actions
            },
        }
    except Exception as e:  # reported per script
        out[path.name] = {"error": f"{type(e).__name__}: {e}"}
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def options() -> dict[str, dict]:
    run = subprocess.run(
        [sys.executable, "-c", PROBE, *map(str, SCRIPTS)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_the_scripts_are_found() -> None:
    names = {p.name for p in SCRIPTS}
    assert {"bench_ocp.py", "bench_moo.py", "fatrop_windshear.py"} <= names
    assert len(names) >= 13


@pytest.mark.parametrize("script", [p.name for p in SCRIPTS])
def test_every_benchmark_takes_json_out(options: dict[str, dict], script: str) -> None:
    opt = options[script]
    assert "error" not in opt, f"{script}: {opt.get('error')}"
    assert opt["in_help"]
    kind, value = opt["parsed"]
    assert kind.endswith("Path") and Path(value) == Path("x/result.json")
    # the shared option (_results.add_json_out), not a copy with its own wording
    assert opt["help"].startswith("write every printed figure and the run's provenance as JSON")


def test_every_count_option_refuses_zero(options: dict[str, dict]) -> None:
    """``--runs``, ``--repeats`` and ``--replicates`` take ``_results.at_least_one``: 0 is
    one line naming the option and exit status 2, not a median of nothing."""
    counts = {f"{s} {k}": t for s, o in options.items() for k, t in o.get("counts", {}).items()}
    assert len(counts) >= 9
    assert {k for k, t in counts.items() if t != "at_least_one"} == set()
    assert res.at_least_one("3") == 3
    for bad, why in (("0", "must be at least 1, not 0"), ("x", "'x' is not an integer")):
        with pytest.raises(res.argparse.ArgumentTypeError, match=why):
            res.at_least_one(bad)


def test_only_the_database_benchmark_writes_by_default(options: dict[str, dict]) -> None:
    defaults = {s: o["default"] for s, o in options.items() if o.get("default") is not None}
    assert defaults == {"bench_gek_database.py": str(res.RESULTS / "gek_database.json")}


def test_save_writes_the_provenance_and_every_figure(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(res, "machine_anchor_ms", lambda: 4.56789)  # the workload takes ~1 s
    prov = res.provenance(["jsbsim"], argv=[str(BENCH / "bench_x.py"), "--runs", "2"])
    figures = {"runs": 2, "rows": [{"solve_s": np.float64(0.25), "iters": np.int64(7)}]}
    path = res.save(tmp_path / "sub" / "x.json", "bench_x", prov, figures)
    assert path == tmp_path / "sub" / "x.json"
    assert capsys.readouterr().out == f"wrote {path}\n"
    got = res.read_result(path)
    assert list(got)[:2] == ["benchmark", "provenance"] and got["benchmark"] == "bench_x"
    assert set(got["provenance"]) == {
        "date",
        "commit",
        "command",
        "python",
        "packages",
        "platform",
        "cpu",
        "cores",
        "machine_anchor_ms",
    }
    assert got["provenance"]["command"] == "python benchmarks/bench_x.py --runs 2"
    assert got["provenance"]["machine_anchor_ms"] == 4.568
    assert set(got["provenance"]["packages"]) == {"casadi", "numpy", "scipy", "jsbsim"}
    assert got["runs"] == 2 and got["rows"] == [{"solve_s": 0.25, "iters": 7}]


def test_start_prints_the_machine_line_of_its_provenance(monkeypatch, capsys) -> None:
    monkeypatch.setattr(res, "machine_anchor_ms", lambda: 1.25)  # the workload takes ~1 s
    prov = res.start(["jsbsim"], argv=[str(BENCH / "bench_x.py")])
    assert prov["command"] == "python benchmarks/bench_x.py" and "jsbsim" in prov["packages"]
    assert capsys.readouterr().out == f"machine: {res.provenance_line(prov)}\n"


def test_save_without_json_out_writes_nothing(tmp_path, capsys) -> None:
    assert res.save(None, "bench_x", {"date": "d"}, {"runs": 1}) is None
    assert capsys.readouterr().out == "" and not any(tmp_path.iterdir())


def test_a_value_json_cannot_write_is_refused(tmp_path) -> None:
    with pytest.raises(TypeError, match="object is not JSON serializable"):
        res.write_result(tmp_path / "x.json", {"x": object()})
