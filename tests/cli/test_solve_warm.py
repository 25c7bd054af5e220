"""``landing-opt solve --warm RUN`` on the tiny scenario: the warm start from a run folder,
its ``warm`` report, and the refusals (one line, exit status 2, no run folder)."""

from __future__ import annotations

import json

import pytest

import moo.cli.app
from tests.conftest import TINY


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("solve")
    scen = root / "tiny.toml"
    scen.write_text(TINY)
    out = root / "a"
    assert moo.cli.app.main(["solve", str(scen), "--out", str(out), "--no-plots"]) == 0
    return scen, out


def _solve(capsys, *argv: str) -> tuple[int, dict | None, str]:
    code = moo.cli.app.main(["solve", *argv])
    cap = capsys.readouterr()
    lines = cap.out.strip().splitlines()
    return code, (json.loads(lines[-1]) if "--json" in argv and lines else None), cap.err


def test_solve_warm_from_a_run_folder(first_run, tmp_path, capsys):
    scen, run = first_run
    cold = json.loads((run / "summary.json").read_text())
    assert (run / "solution.npz").is_file() and "warm" not in cold
    out = tmp_path / "b"
    code, s, _ = _solve(capsys, str(scen), "--out", str(out), "--warm", str(run), "--json")
    assert code == 0
    assert s["warm"] == {"from": str(run), "abandoned": None, "iterations": s["iterations"]}
    assert s["iterations"] <= 5 < cold["iterations"]
    assert s["J"] == pytest.approx(cold["J"], rel=1e-6)
    assert json.loads((out / "summary.json").read_text())["warm"] == s["warm"]
    # the file itself, and the human line
    code, _, _ = _solve(capsys, str(scen), "--out", str(out), "--warm", str(run / "solution.npz"))
    assert code == 0


def test_solve_warm_keeps_the_run_mesh(first_run, tmp_path, capsys):
    scen, run = first_run
    coarse = tmp_path / "coarse.toml"
    coarse.write_text(TINY.replace("intervals = 12", "intervals = 10"))
    code, s, _ = _solve(
        capsys, str(coarse), "--out", str(tmp_path / "c"), "--warm", str(run), "--json"
    )
    assert code == 0 and s["warm"]["abandoned"] is None and s["iterations"] <= 5
    summary = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert summary["transcription"] == "hermite-simpson(N=12)"


@pytest.mark.parametrize("case", ["missing", "emptydir", "afile", "radau", "distance"])
def test_solve_warm_refusals(first_run, tmp_path, capsys, case):
    scen, run = first_run
    warm, scenario = str(run), str(scen)
    if case == "missing":
        warm = str(tmp_path / "nowhere")
    elif case == "emptydir":
        (tmp_path / "empty").mkdir()
        warm = str(tmp_path / "empty")
    elif case == "afile":
        (tmp_path / "x.npz").write_text("x")
        warm = str(tmp_path / "x.npz")
    else:
        other = tmp_path / "other.toml"
        key = 'transcription = "radau"' if case == "radau" else 'horizon = "distance"'
        other.write_text(TINY.replace("intervals = 12", f"intervals = 12\n{key}"))
        scenario = str(other)
    out = tmp_path / "out"
    code, _, err = _solve(capsys, scenario, "--out", str(out), "--warm", warm)
    assert code == 2 and not out.exists()
    assert err.count("\n") == 1 and err.startswith("landing-opt: --warm ")
    assert "Traceback" not in err


def test_solve_help_shows_warm(capsys):
    with pytest.raises(SystemExit):
        moo.cli.app.main(["solve", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--warm RUN" in text and "solution.npz" in text
