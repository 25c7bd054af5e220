"""The moo subcommands of ``landing-opt``: JSON on the last line, exit codes, report."""

from __future__ import annotations

import json

import pytest
from conftest import TINY

import moo.cli.app

RUN_KEYS = {
    "run_dir",
    "method",
    "evaluations_total",
    "evaluations_new",
    "failed",
    "n_pareto",
    "hypervolume",
    "wall_s",
    "front_acc_max_at_start",
    "anchors",
    "exact_run_dir",
    "igd_to_exact",
    "dominating_exact",
}


@pytest.fixture
def cli(monkeypatch, capsys, tmp_path):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY)

    def run(*argv: str) -> tuple[int, dict | None, str]:
        code = moo.cli.main([a.replace("SCEN", str(scen)) for a in argv])
        cap = capsys.readouterr()
        lines = cap.out.strip().splitlines()
        return code, (json.loads(lines[-1]) if "--json" in argv and lines else None), cap.err

    return run


def test_pareto_baseline_sweep_status_report(cli, tmp_path):
    budget = ["--pop", "4", "--generations", "1", "--workers", "1", "--json", "--no-progress"]
    code, p, _ = cli("pareto", "SCEN", "--out", str(tmp_path / "p"), *budget)
    assert code == 0 and set(p) == RUN_KEYS and p["method"] == "ocp-nsga2"
    assert p["evaluations_total"] == 3 + 4  # the anchors, then the designs
    code, b, _ = cli("baseline", "SCEN", "--out", str(tmp_path / "b"), *budget)
    assert code == 0 and set(b) == RUN_KEYS and b["method"] == "ga-baseline"
    code, k, _ = cli(
        "baseline", "SCEN", "--kriging", "--evaluations", "6", "--out", str(tmp_path / "k"), *budget
    )
    assert code == 0 and k["method"] == "ga-kriging" and k["evaluations_total"] == 6
    code, s, _ = cli("sweep", "SCEN", "--evaluations", "4", "--out", str(tmp_path / "s"), *budget)
    assert code == 0 and set(s) == RUN_KEYS and s["method"] == "eps-sweep"
    code, st, _ = cli("status", str(tmp_path / "p"), "--json")
    assert code == 0 and st == {
        "run_dir": str(tmp_path / "p"),
        "method": "ocp-nsga2",
        "evaluations_done": 7,
        "failed": 0,
        "finished": True,
    }
    # resuming a finished run evaluates nothing new
    code, r, _ = cli("pareto", "--resume", str(tmp_path / "p"), *budget)
    assert code == 0 and r["evaluations_new"] == 0 and r["evaluations_total"] == 7
    code, rep, _ = cli("report", str(tmp_path / "p"), "--json")
    page = (tmp_path / "p" / "report.html").read_text()
    assert code == 0 and rep["report"].endswith("report.html")
    assert "data:image/png;base64," in page and "<table>" in page


def test_compare_still_air(cli, tmp_path):
    code, c, _ = cli(
        "compare",
        "SCEN",
        "--no-wind",
        "--pop",
        "4",
        "--generations",
        "1",
        "--evaluations",
        "4",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "c"),
        "--json",
        "--no-progress",
    )
    assert code == 0
    assert set(c) >= {"reference_point", "scenario", "methods"}
    assert c["reference_point"] == [1e8, 10.0] and c["scenario"] == "tiny"
    assert set(c["methods"]) == {"ocp-nsga2", "eps-sweep", "ga-baseline", "ga-kriging"}
    for m in c["methods"].values():
        assert {"hypervolume", "evaluations", "wall_s", "n_pareto"} <= set(m)
    assert c["methods"]["ocp-nsga2"]["hypervolume"] > c["methods"]["ga-baseline"]["hypervolume"]
    assert (tmp_path / "c" / "fronts.png").exists()
    assert (tmp_path / "c" / "comparison.csv").exists()


def test_errors_exit_2_in_one_line(cli, tmp_path):
    code, _, err = cli("status", str(tmp_path / "none"))
    assert code == 2 and "not a run folder" in err and len(err.strip().splitlines()) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY + "seed = -1\n")
    code, _, err = cli("pareto", str(bad), "--out", str(tmp_path / "x"), "--no-progress")
    assert code == 2 and "moo.seed" in err
    (tmp_path / "p").mkdir()
    code, _, err = cli("pareto", "--resume", str(tmp_path / "p"), "--no-progress")
    assert code == 2 and "not a run folder" in err
