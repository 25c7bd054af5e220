"""The command line's manners: ``--version``, ``report --out``, defaults in ``--help``, an
untrimmable airspeed refused in one line with nothing left behind, and progress bars only
on a terminal."""

from __future__ import annotations

import ast
import contextlib
import dataclasses
import io
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

import moo.cli
from moo.cli import runs as cli_runs
from moo.cli.app import build_parser
from moo.studies.settings import RunSettings

ROOT = Path(__file__).resolve().parents[2]
LAUNCH = "import sys, moo.cli; sys.exit(moo.cli.main(sys.argv[1:]))"


def _run(*argv: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``landing-opt ARGV`` in a child process, as the console script runs it."""
    return subprocess.run(
        [sys.executable, "-c", LAUNCH, *argv],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


def test_version_is_the_installed_distributions():
    res = _run("--version")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"landing-opt {version('landing-opt')}"


@pytest.mark.parametrize("flag", ["--out", "--output"])
def test_report_takes_out_and_keeps_output(flag):
    args = build_parser().parse_args(["report", "RUN", flag, "r.html"])
    assert args.output == "r.html" and args.func is cli_runs.cmd_report


def test_budget_help_shows_the_defaults_it_uses():
    """Each study's ``--help`` shows the ``[moo]`` defaults, and those are the defaults
    that ``RunSettings`` declares."""
    declared = {f.name: f.default for f in dataclasses.fields(RunSettings)}
    for key, value in {**cli_runs.BUDGET_DEFAULTS, **cli_runs.GA_CONTROL_DEFAULTS}.items():
        assert declared[key] == value, key
    for command in ("pareto", "baseline", "sweep", "compare"):
        out = io.StringIO()
        with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
            moo.cli.main([command, "--help"])
        text = " ".join(out.getvalue().split())
        for option, shown in (
            ("--pop", "(default: [moo] pop, 16; ga-control: ga_pop, 100)"),
            ("--generations", "(default: [moo] generations, 6; ga-control: ga_generations, 100)"),
            ("--evaluations", "(default: [moo] evaluations, 0 = pop x generations)"),
            ("--seed", "(default: [moo] seed, 0)"),
        ):
            assert option in text and shown in text, (command, option, text)


def test_an_untrimmable_airspeed_is_one_line_and_leaves_no_folder(tmp_path):
    """72 kt is inside ``approach.airspeed``'s range but below what the 737 can fly on the
    glide path: one stderr line naming the key and the value, status 2, no run folder."""
    (tmp_path / "slow.toml").write_text("[approach]\nairspeed = 72\n")
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", LAUNCH, command, "slow.toml", "--out", f"runs/{command}"],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for command in ("solve", "simulate")
    ]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith("landing-opt: configuration error: approach.airspeed: ")
        assert "72 kt" in lines[0] and "cannot be trimmed" in lines[0]
        assert "allowed [60, 400] kt" in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["slow.toml"]


def test_a_refused_run_keeps_an_existing_parent(tmp_path):
    """Only what the invocation created goes: an existing ``runs/`` stays."""
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "keep.txt").write_text("x")
    (tmp_path / "slow.toml").write_text("[approach]\nairspeed = 72\n")
    res = _run("simulate", "slow.toml", "--out", "runs/new/deeper", cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["keep.txt"]


def _tqdm_calls(path: Path) -> list[ast.Call]:
    tree = ast.parse(path.read_text())
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and (getattr(node.func, "id", None) == "tqdm" or getattr(node.func, "attr", None) == "tqdm")
    ]


def test_every_progress_bar_is_drawn_only_on_a_terminal():
    """Each tqdm bar of the CLI and the studies passes ``disable=None`` (tqdm then draws
    only when its file is a terminal), so redirected stderr gets no bar."""
    calls = {
        f"{path.relative_to(ROOT)}:{call.lineno}": call
        for pkg in ("moo", "ocp", "surrogate")
        for path in sorted((ROOT / pkg).rglob("*.py"))
        for call in _tqdm_calls(path)
    }
    assert len(calls) >= 5
    for where, call in calls.items():
        disable = [k for k in call.keywords if k.arg == "disable"]
        assert disable, f"{where}: tqdm without disable="
        value = disable[0].value
        assert (
            isinstance(value, ast.Constant)
            and value.value is None
            or isinstance(value, ast.UnaryOp)
        ), f"{where}: disable= must be None or 'not ....isatty()'"


def test_tqdm_with_disable_none_writes_nothing_to_a_pipe():
    from tqdm import tqdm

    sink = io.StringIO()
    for _ in tqdm(range(3), file=sink, disable=None):
        pass
    assert sink.getvalue() == ""
