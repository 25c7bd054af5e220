"""The moo subcommands of ``landing-opt``: JSON on the last line, exit codes, report."""

from __future__ import annotations

import json

import pytest

import moo.cli.app
from tests.conftest import TINY
from tests.moo.studies.test_report import check_page
from tests.moo.studies.test_runs import SUMMARY_KEYS

RUN_KEYS = set(SUMMARY_KEYS)  # the keys of summary.json and of --json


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


COMPARE_METHOD_KEYS = {
    "hypervolume",
    "hypervolume_iqr",
    "evaluations",
    "wall_s",
    "n_pareto",
    "igd_to_exact",
}


def test_compare_still_air(cli, tmp_path):
    argv = (
        "compare",
        "SCEN",
        "--no-wind",
        "--seeds",
        "2",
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
    code, c, _ = cli(*argv)
    assert code == 0
    assert {"reference_point", "normalization", "scenario", "seeds", "methods"} <= set(c)
    assert c["reference_point"] == [1e8, 10.0] and c["scenario"] == "tiny"
    assert c["seeds"] == [0, 1]
    assert set(c["methods"]) == {
        "exact",
        "ocp-nsga2",
        "eps-sweep",
        "ga-control",
        "ga-baseline",
        "ga-kriging",
    }
    for name, m in c["methods"].items():
        assert COMPARE_METHOD_KEYS <= set(m), name
        q1, q3 = m["hypervolume_iqr"]
        assert q1 <= m["hypervolume"] <= q3
        assert 0.0 <= m["hypervolume_raw"] <= 1.0
    assert c["methods"]["exact"]["igd_to_exact"] == 0.0
    assert c["methods"]["ocp-nsga2"]["seeds"] == [0, 1]
    assert (tmp_path / "c" / "ocp-nsga2" / "seed-1" / "summary.json").exists()
    # the equal-wall-time budget of ga-control is the OCP study's median wall time
    assert c["equal_wall_s"] == pytest.approx(c["methods"]["ocp-nsga2"]["wall_s"])
    assert c["methods"]["exact"]["hypervolume"] > c["methods"]["ga-baseline"]["hypervolume"]
    for f in ("fronts.png", "hv_evaluations.png", "hv_wall_time.png", "comparison.csv"):
        assert (tmp_path / "c" / f).exists()
    code, rep, _ = cli("report", str(tmp_path / "c"), "--json")
    page = (tmp_path / "c" / "report.html").read_text()
    assert code == 0 and "ga-control" in page
    assert "box_lower" not in page and "alpha0 [deg]" in page  # degrees, not radian lists
    # the table of every method shows comparison.json's median hypervolume
    hv = {m: d["hypervolume"] for m, d in c["methods"].items()}
    parsed = check_page(tmp_path / "c" / "report.html", "landing-opt compare: 6 methods", hv)
    assert len(parsed.captions) == parsed.images >= 4  # fronts, 2 HV curves, trajectories
    # a second run resumes every sub-run: nothing is evaluated again
    code, again, _ = cli(*argv)
    assert code == 0 and again["methods"]["exact"] == c["methods"]["exact"]


def test_compare_refuses_bad_seeds(cli, tmp_path):
    code, _, err = cli("compare", "SCEN", "--seeds", "0", "--out", str(tmp_path / "c"))
    assert code == 2 and "--seeds" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c").exists()


def test_benchmark_simulation_json(cli):
    code, b, _ = cli(
        "benchmark",
        "simulation",
        "SCEN",
        "--simulations",
        "8",
        "--repeats",
        "1",
        "--reference",
        "2",
        "--json",
    )
    assert code == 0
    assert {"simulations", "simulations_per_s", "max_dh_vs_cvodes_m", "dt_s", "method"} <= set(b)
    assert b["simulations"] == 8 and b["dt_s"] == 0.5 and b["reference_flights"] == 2
    assert 0.0 <= b["max_dh_vs_cvodes_m"] < 0.5 and b["simulations_per_s"] > 0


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
