"""Bad command-line input gets one clear line: every subcommand's options, scenarios and
run folders.

In process through ``moo.cli.main`` (and a few in child processes, as the
``landing-opt`` script runs): bad option values, unreadable or bad scenarios, missing,
empty, foreign and corrupted run folders.  Each exits with status 2 and one
``landing-opt...`` line on stderr (argparse's own errors: its usage, then one error
line), no traceback, before any long work (the studies are replaced by a sentinel that
fails the test if reached), and every file under the test's folders is byte-identical
afterwards (none added).  The scenario tables themselves: ``tests/cli/test_bad_scenario_input.py``.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import shutil
import sqlite3
import string
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import moo.cli
from moo.evaluations.run_store import EvalRecord, RunStore
from moo.studies.runs import make_settings
from ocp.model.trajectory import Trajectory
from ocp.scenario import load_scenario
from tests.conftest import TINY

FAST = settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _is_int(text: str) -> bool:
    try:
        int(text)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------------------------------
# The command line
# ----------------------------------------------------------------------------------------


class ExpensiveWork(AssertionError):
    """Raised by the studies' sentinels: a bad input was not refused before the work."""


def _sentinel(*args: Any, **kwargs: Any) -> None:
    raise ExpensiveWork("bad input reached the long work")


_EXPENSIVE = [
    ("moo.studies.runs", "_execute"),
    ("moo.studies.solve", "run_solve_study"),
    ("moo.studies.simulate", "run_simulation_study"),
    ("moo.studies.robustness", "run_robustness"),
    ("moo.studies.validate", "validate_solution"),
    ("ocp.examples.abort_landing", "mesh_convergence"),
    ("ocp.aero.build", "get_database"),
    ("ocp.aero.build", "build_database"),
    ("ocp.scenario", "get_database"),
    ("ocp.plots.wind", "plot_wind_field"),
]


@pytest.fixture(scope="module", autouse=True)
def _no_long_work():
    """Every long study is a sentinel here: bad input must be refused before it."""
    import importlib

    mp = pytest.MonkeyPatch()
    for module, name in _EXPENSIVE:
        mp.setattr(importlib.import_module(module), name, _sentinel)
    yield
    mp.undo()


def run_cli(*argv: str | Path) -> tuple[int, str, str]:
    """``moo.cli.main(argv)`` in process: ``(exit status, stdout, stderr)``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = moo.cli.main([str(a) for a in argv])
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def assert_one_line_error(code: int, err: str, *words: str) -> str:
    """Exit status 2 and one ``landing-opt`` error line (argparse: usage, then its line)."""
    lines = err.strip().splitlines()
    assert code == 2, err
    assert "Traceback" not in err and lines, err
    if lines[0].startswith("usage:"):
        assert lines[-1].startswith("landing-opt") and ": error: " in lines[-1], err
    else:
        assert len(lines) == 1 and lines[0].startswith("landing-opt"), err
    for w in words:
        assert w in lines[-1], err
    return lines[-1]


def tree_digest(root: Path) -> dict[str, str]:
    """Every file and folder under ``root`` -> SHA-1 of its bytes (``"dir"`` for folders)."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        out[rel] = "dir" if p.is_dir() else hashlib.sha1(p.read_bytes()).hexdigest()
    return out


NAMES = ("alpha0", "mach0", "theta0", "delta_e0", "w")


def _moo_run(folder: Path, scenario_path: Path, method: str = "ocp-nsga2") -> Path:
    sc = load_scenario(scenario_path)
    s = make_settings(sc, method, pop=4, generations=1)
    with RunStore.create(folder, s.to_dict(), TINY) as st_:
        for i in range(2):
            x = np.array([0.07, 0.21, 0.02, -0.13, 0.5 + 0.1 * i])
            st_.put(
                EvalRecord(
                    f"g0000-i{i:04d}", 0, i, x, 10.0 + i, 2.0 - i, "Solve_Succeeded", True, 5, 0.1
                )
            )
        st_.write_pareto_csv(NAMES)
        st_.mark_finished()
    return folder


def _solve_run(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "scenario.toml").write_text(TINY)
    n = 5
    tr = Trajectory(np.linspace(0.0, 1.0, n), np.zeros((n, 7)), np.zeros((n, 2)), np.zeros((n, 17)))
    tr.to_csv(folder / "solution.csv")
    (folder / "summary.json").write_text("{}")
    return folder


@pytest.fixture(scope="module")
def world(tmp_path_factory) -> dict[str, Path]:
    """Scenario files and run folders of every kind, good and broken, built cheaply."""
    root = tmp_path_factory.mktemp("world")
    w: dict[str, Path] = {"root": root}
    w["tiny"] = root / "tiny.toml"
    w["tiny"].write_text(TINY)
    for name, data in {
        "binary": b"\xff\xfe\x00\x01garbage",
        "empty_toml": b"",
        "syntax": b"[ocp]\nN = = 1\n",
        "badkey": (TINY + "pop = 'many'\n").encode(),
        "afile": b"x",
        "noaircraft": (TINY + "[aircraft]\nmodel = 'nowhere.toml'\n").encode(),
    }.items():
        w[name] = root / f"{name}.toml"
        w[name].write_bytes(data)
    w["missing"] = root / "missing"
    w["emptydir"] = root / "emptydir"
    w["emptydir"].mkdir()
    w["moo"] = _moo_run(root / "moo_run", w["tiny"])
    w["sweep"] = _moo_run(root / "sweep_run", w["tiny"], "eps-sweep")
    w["solve"] = _solve_run(root / "solve_run")
    w["badcsv"] = _solve_run(root / "badcsv_run")
    (w["badcsv"] / "solution.csv").write_bytes(b"t,h\n0,1\n1\n")
    w["simulate"] = root / "simulate_run"
    w["simulate"].mkdir()
    (w["simulate"] / "summary.json").write_text("{}")
    (w["simulate"] / "trajectory_wind.csv").write_text("t\n0\n")
    w["comparison"] = root / "comparison"
    w["comparison"].mkdir()
    shutil.copytree(w["moo"], w["comparison"] / "ocp-nsga2")
    (w["comparison"] / "comparison.json").write_text(
        json.dumps(
            {
                "reference_point": [1e8, 10.0],
                "scenario": "tiny",
                "wind_scale": 1.0,
                "methods": {
                    "ocp-nsga2": dict.fromkeys(
                        ("hypervolume", "igd", "evaluations", "failed", "wall_s", "n_pareto"), 0
                    )
                },
            }
        )
    )
    w["mixed"] = root / "mixed_comparison"  # a sweep run where ocp-nsga2 belongs
    w["mixed"].mkdir()
    shutil.copytree(w["sweep"], w["mixed"] / "ocp-nsga2")
    (w["mixed"] / "comparison.json").write_text("{}")

    def corrupt(name: str, file: str, data: bytes | None) -> None:
        d = shutil.copytree(w["moo"], root / name)
        if data is None:  # a folder where the file should be
            (d / file).unlink()
            (d / file).mkdir()
        else:
            (d / file).write_bytes(data)
        w[name] = d

    saved = json.loads((w["moo"] / "settings.json").read_text())
    corrupt("settings_garbage", "settings.json", b"{not json")
    corrupt("settings_binary", "settings.json", b"\xff\xfe\x00")
    corrupt("settings_empty", "settings.json", b"")
    corrupt("settings_list", "settings.json", b"[1, 2]")
    corrupt(
        "settings_nokey",
        "settings.json",
        json.dumps({k: v for k, v in saved.items() if k != "pop"}).encode(),
    )
    corrupt("settings_type", "settings.json", json.dumps({**saved, "pop": "x"}).encode())
    corrupt("settings_method", "settings.json", json.dumps({**saved, "method": "zz"}).encode())
    corrupt("settings_box", "settings.json", json.dumps({**saved, "box_lower": [1]}).encode())
    corrupt("settings_extra", "settings.json", json.dumps({**saved, "junk": 1}).encode())
    corrupt("settings_dir", "settings.json", None)
    corrupt("db_garbage", "evaluations.sqlite", b"this is not a database" * 10)
    corrupt("db_empty", "evaluations.sqlite", b"")
    corrupt(
        "db_truncated", "evaluations.sqlite", (w["moo"] / "evaluations.sqlite").read_bytes()[:120]
    )
    corrupt("db_dir", "evaluations.sqlite", None)
    foreign = root / "foreign.sqlite"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE evaluations (a, b)")
    con.commit()
    con.close()
    corrupt("db_foreign", "evaluations.sqlite", foreign.read_bytes())
    corrupt("pareto_binary", "pareto.csv", b"\xff\xfe\x00\x81")
    return w


CORRUPTED = [
    "settings_garbage",
    "settings_binary",
    "settings_empty",
    "settings_list",
    "settings_nokey",
    "settings_type",
    "settings_method",
    "settings_box",
    "settings_extra",
    "settings_dir",
    "db_garbage",
    "db_empty",
    "db_truncated",
    "db_dir",
    "db_foreign",
]
NOT_RUNS = ["missing", "emptydir", "afile", "solve", "simulate", "comparison"]


@contextlib.contextmanager
def unchanged(world: dict[str, Path]) -> Iterator[None]:
    """Every file under the test folders is byte-identical afterwards (none added)."""
    before = tree_digest(world["root"])
    yield
    after = tree_digest(world["root"])
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert not changed, f"files changed: {changed}"


def _argv(world: dict[str, Path], argv: tuple[str, ...]) -> list[str]:
    return [str(world[a[1:]]) if a.startswith("@") else a for a in argv]


@pytest.mark.parametrize("folder", CORRUPTED + NOT_RUNS)
@pytest.mark.parametrize(
    "command",
    [
        ("status",),
        ("report",),
        ("pareto", "--resume"),
        ("baseline", "--resume"),
        ("sweep", "--resume"),
    ],
    ids=lambda c: "-".join(c),
)
def test_run_folder_commands_refuse_bad_folders(world, command, folder):
    if command == ("report",) and folder == "comparison":
        return  # a comparison folder is what `report` also reads
    with unchanged(world):
        code, _, err = run_cli(
            *command, world[folder], "--no-progress" if command[-1] == "--resume" else "--json"
        )
    assert_one_line_error(code, err)


def test_messages_name_the_folder_and_the_problem(world):
    cases = {
        "missing": "not a run folder",
        "emptydir": "not a run folder",
        "solve": "not a run folder",
        "settings_garbage": "corrupted run settings",
        "settings_list": "a JSON object expected",
        "settings_nokey": "no 'pop'",
        "settings_method": "method 'zz' unknown",
        "db_garbage": "not a run database",
        "db_foreign": "not a run database",
        "db_truncated": "not a run database",
    }
    for folder, words in cases.items():
        code, _, err = run_cli("status", world[folder])
        assert_one_line_error(code, err, str(world[folder]), words)


def test_resume_with_the_wrong_subcommand(world):
    with unchanged(world):
        code, _, err = run_cli("pareto", "--resume", world["sweep"], "--no-progress")
        assert_one_line_error(code, err, "eps-sweep", "landing-opt sweep --resume")
        code, _, err = run_cli("baseline", "--resume", world["moo"], "--no-progress")
        assert_one_line_error(code, err, "ocp-nsga2", "landing-opt pareto --resume")


BAD_OUT = {
    "pareto": ["afile", "solve", "simulate", "comparison", "moo"],
    "baseline": ["afile", "solve", "comparison", "moo"],
    "sweep": ["afile", "solve", "moo"],
    "compare": ["afile", "solve", "simulate", "moo", "mixed"],
    "solve": ["afile", "moo", "comparison", "simulate"],
    "simulate": ["afile", "moo", "comparison", "solve"],
}


@pytest.mark.parametrize(
    ("command", "folder"),
    [(c, f) for c, fs in BAD_OUT.items() for f in fs],
    ids=[f"{c}-{f}" for c, fs in BAD_OUT.items() for f in fs],
)
def test_out_folders_of_another_run_are_refused(world, command, folder):
    extra = ["--no-progress", "--workers", "1"] if command not in ("solve", "simulate") else []
    with unchanged(world):
        code, _, err = run_cli(command, world["tiny"], "--out", world[folder], *extra)
    assert_one_line_error(code, err, "--out" if command in ("solve", "simulate") else "")
    if folder == "afile":
        assert "is a file" in err


def test_report_output_and_corrupted_pareto(world):
    with unchanged(world):
        code, _, err = run_cli("report", world["moo"], "--output", world["missing"] / "r.html")
        assert_one_line_error(code, err, "cannot write the report")
        code, _, err = run_cli("report", world["moo"], "--output", world["moo"] / "settings.json")
        assert_one_line_error(code, err, "not an HTML file")
        code, _, err = run_cli("report", world["pareto_binary"])
        assert_one_line_error(code, err, "pareto.csv")
        code, _, err = run_cli("report", world["mixed"])
        assert_one_line_error(code, err, "comparison.json")


@pytest.mark.parametrize(
    "folder", ["missing", "afile", "emptydir", "moo", "simulate", "badcsv", "settings_garbage"]
)
def test_validate_refuses_bad_run_folders(world, folder):
    with unchanged(world):
        code, _, err = run_cli("validate", world[folder], "--no-plots")
    assert_one_line_error(code, err)


def test_validate_out_is_a_file(world):
    with unchanged(world):
        code, _, err = run_cli("validate", world["solve"], "--out", world["afile"])
    assert_one_line_error(code, err, "--out")


SCENARIO_COMMANDS = [
    ("simulate", "--out", "@missing"),
    ("solve", "--out", "@missing"),
    ("wind", "plot", "--out", "@missing"),
    ("benchmark", "robustness", "--n", "1"),
    ("pareto", "--out", "@missing", "--no-progress"),
    ("baseline", "--out", "@missing", "--no-progress"),
    ("sweep", "--out", "@missing", "--no-progress"),
    ("compare", "--out", "@missing", "--no-progress"),
]
BAD_SCENARIOS = ["binary", "empty_toml", "syntax", "badkey", "missing", "emptydir", "noaircraft"]


@pytest.mark.parametrize("scenario", BAD_SCENARIOS)
@pytest.mark.parametrize("command", SCENARIO_COMMANDS, ids=lambda c: "-".join(c[:2]))
def test_unreadable_or_bad_scenarios(world, command, scenario):
    argv = list(command)
    position = 2 if command[0] in ("wind", "benchmark") else 1
    argv.insert(position, f"@{scenario}")
    if command[0] == "wind":
        argv[argv.index("@missing")] = str(world["root"] / "nowhere" / "w.png")
    with unchanged(world):
        code, _, err = run_cli(*_argv(world, tuple(argv)))
    line = assert_one_line_error(code, err)
    name = "nowhere.toml" if scenario == "noaircraft" else str(world[scenario])
    assert name in line, line
    if scenario in ("badkey", "noaircraft"):  # the file, the key and its line
        text = world[scenario].read_text().splitlines()
        key = "pop = 'many'" if scenario == "badkey" else "model = 'nowhere.toml'"
        assert str(world[scenario]) in line and line.endswith(f"(line {text.index(key) + 1})")


def test_an_unknown_nlp_solver_is_one_line(world, tmp_path):
    """``[solver] nlp`` names IPOPT or FATROP; anything else stops before any build."""
    bad = tmp_path / "nlp.toml"
    bad.write_text(TINY + "[solver]\nnlp = 'knitro'\n")
    with unchanged(world):
        code, _, err = run_cli("solve", bad, "--out", tmp_path / "run")
    line = assert_one_line_error(code, err, "solver.nlp", "'knitro'", "'ipopt', 'fatrop'")
    number = bad.read_text().splitlines().index("nlp = 'knitro'") + 1
    assert line.endswith(f"(line {number})")
    assert not (tmp_path / "run").exists()


BAD_OPTIONS = [
    # the multiobjective runs: values argparse takes and the settings refuse, one line
    ("pareto", "@tiny", "--pop", "1"),
    ("pareto", "@tiny", "--pop", "3"),
    ("pareto", "@tiny", "--pop", "20000"),
    ("pareto", "@tiny", "--generations", "0"),
    ("pareto", "@tiny", "--evaluations", "-5"),
    ("pareto", "@tiny", "--seed", "-1"),
    ("pareto", "@tiny", "--workers", "0"),
    ("pareto", "@tiny", "--workers", "-2"),
    ("pareto", "@tiny", "--scheduler", "garbage"),
    ("pareto", "@tiny", "--pop", "abc"),
    ("pareto", "@tiny", "--pop", "4.5"),
    ("baseline", "@tiny", "--method", "zz"),
    ("baseline", "@tiny", "--pop", "1"),
    ("baseline", "@tiny", "--kriging", "--workers", "0"),
    ("sweep", "@tiny", "--kind", "zz"),
    ("sweep", "@tiny", "--evaluations", "-3"),
    ("compare", "@tiny", "--pop", "1"),
    ("compare", "@tiny", "--workers", "0"),
    ("compare", "@tiny", "--scheduler", "garbage"),
    ("compare", "@tiny", "--generations", "-1"),
    ("status",),
    ("report",),
    ("pareto", "--resume"),
    # solve / simulate / wind
    ("simulate", "@tiny", "--out", "@afile"),
    ("solve", "@tiny", "--out", "@afile"),
    ("wind", "plot", "@tiny", "--out", "x.jpg"),
    ("wind", "plot", "@tiny", "--out", "@emptydir"),
    ("wind", "plot", "@tiny", "--kind", "zz"),
    ("solve", "@tiny", "--zz"),
    # benchmarks
    ("benchmark", "robustness", "@tiny", "--n", "0"),
    ("benchmark", "robustness", "@tiny", "--n", "-3"),
    ("benchmark", "robustness", "@tiny", "--n", "abc"),
    ("benchmark", "robustness", "@tiny", "--seed", "-1"),
    ("benchmark", "windshear", "--N", "1"),
    ("benchmark", "windshear", "--N", "abc"),
    ("benchmark", "windshear", "--max-N", "10"),
    ("benchmark", "windshear", "--tol-ft", "0"),
    ("benchmark", "windshear", "--tol-ft", "nan"),
    ("benchmark", "windshear", "--k", "-1"),
    ("benchmark", "windshear", "--k", "6"),
    ("benchmark", "windshear", "--k", "nan"),
    ("benchmark", "windshear", "--transcription", "zz"),
    ("benchmark", "zz"),
    # validate
    ("validate", "@solve", "--engine-command", "zz"),
    # aero: refused before any build
    ("aero", "build", "--n-initial", "0"),
    ("aero", "build", "--n-initial", "abc"),
    ("aero", "build", "--k", "0"),
    ("aero", "build", "--target", "-1"),
    ("aero", "build", "--target", "nan"),
    ("aero", "build", "--seed", "-1"),
    ("aero", "build", "--n-max", "2"),
    ("aero", "build", "--source", "zz"),
    ("aero", "build", "--kernel", "zz"),
    ("aero", "build", "--mach", "-1"),
    ("aero", "build", "--mach", "nan"),
    ("aero", "build", "--alpha-range", "5", "1"),
    ("aero", "build", "--alpha-range", "nan", "1"),
    ("aero", "build", "--delta-range", "1"),
    ("aero", "build", "--source", "datcom"),
    ("aero", "build", "--source", "csv"),
    ("aero", "build", "--source", "datcom", "--file", "@missing"),
    ("aero", "build", "--source", "csv", "--file", "@afile"),
    ("aero", "build", "--source", "datcom", "--file", "@binary"),
    ("aero", "build", "--cache-dir", "@afile"),
    ("aero", "validate", "--n-grid", "1"),
    ("aero", "validate", "--machs", "5"),
    ("aero", "validate", "--machs", "-0.2"),
    ("aero", "validate", "--machs", "abc"),
    ("aero", "plot", "--out", "@afile"),
    ("aero", "plot", "--format", "jpg"),
    ("aero", "plot", "--n-grid", "0"),
    ("aero",),
    ("zz",),
    (),
]


@pytest.mark.parametrize("argv", BAD_OPTIONS, ids=lambda a: "-".join(a) or "none")
def test_bad_options(world, argv):
    extra = (
        ["--no-progress"]
        if argv and argv[0] in ("pareto", "baseline", "sweep", "compare") and len(argv) > 1
        else []
    )
    out = ["--out", str(world["missing"])] if extra and "--out" not in argv else []
    with unchanged(world):
        code, _, err = run_cli(*_argv(world, argv), *extra, *out)
    assert_one_line_error(code, err)


_COUNTS = [
    ("pareto", "--pop", 4),
    ("pareto", "--generations", 1),
    ("pareto", "--seed", 0),
    ("pareto", "--evaluations", 0),
    ("pareto", "--workers", 1),
    ("compare", "--pop", 4),
    ("baseline", "--workers", 1),
]


@pytest.mark.parametrize(
    ("command", "option", "lo"), _COUNTS, ids=[f"{c}{o}" for c, o, _ in _COUNTS]
)
@FAST
@given(
    value=st.one_of(
        st.integers(max_value=-1).map(str),
        st.text(string.printable, min_size=1, max_size=6).filter(
            lambda s: not _is_int(s) and not s.startswith("-")
        ),
    )
)
def test_counts_below_their_minimum_or_not_integers(world, command, option, lo, value):
    with unchanged(world):
        code, _, err = run_cli(
            command, world["tiny"], option, value, "--no-progress", "--out", world["missing"]
        )
    assert_one_line_error(code, err)


# ----------------------------------------------------------------------------------------
# No traceback reaches the terminal (child processes, as ``landing-opt`` runs)
# ----------------------------------------------------------------------------------------


LAUNCH = "import sys, moo.cli; sys.exit(moo.cli.main(sys.argv[1:]))"


def test_child_processes_print_one_line(world):
    """A bad scenario file, a garbage run database and a bad count, each in its own
    process as the ``landing-opt`` script runs it (started together: they take ~4 s each
    to import the studies)."""
    script = Path(sys.executable).with_name("landing-opt")
    runs = [
        [sys.executable, "-c", LAUNCH, "simulate", str(world["binary"])],
        [
            sys.executable,
            "-c",
            LAUNCH,
            "pareto",
            str(world["tiny"]),
            "--pop",
            "1",
            "--out",
            str(world["missing"]),
        ],
        [
            str(script) if script.exists() else sys.executable,
            *([] if script.exists() else ["-c", LAUNCH]),
            "report",
            str(world["db_garbage"]),
        ],
    ]
    with unchanged(world):
        procs = [
            subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for argv in runs
        ]
        errs = [p.communicate(timeout=120)[1] for p in procs]
        results = [(p.returncode, e) for p, e in zip(procs, errs, strict=True)]
    for code, err in results:
        assert code == 2, err
        assert "Traceback" not in err, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("landing-opt:"), err
