"""``landing-opt compare --severity``: every method at every microburst strength.

The list is parsed before any run (bad lists: one line naming ``--severity``, exit status
2, in child processes as the ``landing-opt`` script runs); one strength gives the object
of a one-strength comparison; several give ``{"severities", "by_severity"}``, one
comparison folder per strength; a resumed comparison adds strengths and seeds without
evaluating the finished runs again.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from moo.evaluations.run_store import RunStore
from moo.studies.compare import run_comparison
from moo.studies.severities import (
    parse_severities,
    run_severities,
    severity_folder,
    severity_key,
)
from ocp.scenario import load_scenario
from tests.conftest import TINY

METHODS = ("ocp-nsga2", "ga-baseline")
BUDGET = {"pop": 4, "generations": 1, "evaluations": 4}


def test_parse_severities_known_answers():
    assert parse_severities("0,0.25,0.5,1") == [0.0, 0.25, 0.5, 1.0]
    assert parse_severities(" 2 ") == [2.0]
    assert [severity_key(s) for s in (0.0, 0.25, 1.0, 1.5)] == ["0", "0.25", "1", "1.5"]
    assert severity_folder("c", 0.5) == Path("c") / "severity-0.5"
    for bad, word in [
        ("", "empty"),
        ("0,,1", "empty"),
        ("0,x", "not a number"),
        ("-0.5", "out of range"),
        ("0,inf", "out of range"),
        ("nan", "out of range"),
        ("1,1", "repeated"),
    ]:
        with pytest.raises(ValueError, match=word) as exc:
            parse_severities(bad)
        assert str(exc.value).startswith("--severity: ") and ">= 0" in str(exc.value)


LAUNCH = "import sys, moo.cli; sys.exit(moo.cli.main(sys.argv[1:]))"


def test_bad_severity_lists_exit_2_before_any_run(tmp_path):
    """Each bad list in its own ``landing-opt`` process: one line, status 2, no folder."""
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY)
    bad = ["", "a", "-1", "0,,1", "0.5,0.5", "0,-0.25"]
    extra = [["--no-wind"]]  # --severity and --no-wind together
    argvs = [["--severity", b] for b in bad] + [["--severity", "0", *e] for e in extra]
    procs = []
    for k, a in enumerate(argvs):
        out = tmp_path / f"c{k}"
        cmd = [sys.executable, "-c", LAUNCH, "compare", str(scen), "--out", str(out), *a]
        cmd += ["--no-progress", "--workers", "1"]
        procs.append((out, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)))
    for out, p in procs:
        stdout, stderr = p.communicate(timeout=300)
        lines = stderr.decode().strip().splitlines()
        assert p.returncode == 2, stderr
        assert len(lines) == 1 and lines[0].startswith("landing-opt: --severity"), stderr
        assert not out.exists() and not stdout.strip()


@pytest.fixture
def scenario(tmp_path):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY)
    return load_scenario(str(scen))


def _stamps(folder: Path) -> dict[str, tuple[int, int]]:
    """Every run database under ``folder`` -> (evaluations, mtime in ns)."""
    out = {}
    for db in sorted(folder.rglob("evaluations.sqlite")):
        store = RunStore.open(db.parent, read_only=True)
        try:
            out[str(db.relative_to(folder))] = (len(store.records()), db.stat().st_mtime_ns)
        finally:
            store.close()
    return out


def test_one_strength_is_the_one_strength_object(scenario, tmp_path):
    one = run_severities(
        scenario, tmp_path / "a", [0.0], workers=1, seeds=1, methods=METHODS, **BUDGET
    )
    ref = run_comparison(
        scenario, tmp_path / "b", workers=1, seeds=1, methods=METHODS, wind_scale=0.0, **BUDGET
    )
    assert set(one) == set(ref) and "by_severity" not in one
    assert one["wind_scale"] == 0.0 and one["seeds"] == ref["seeds"] == [0]
    assert one["methods"]["ga-baseline"]["hypervolume"] == pytest.approx(
        ref["methods"]["ga-baseline"]["hypervolume"]
    )
    assert (tmp_path / "a" / "comparison.json").exists()


@pytest.mark.slow
def test_strengths_and_their_resume(scenario, tmp_path):
    out = tmp_path / "c"
    c = run_severities(scenario, out, [0.0, 1.0], workers=1, seeds=1, methods=METHODS, **BUDGET)
    assert c["severities"] == [0.0, 1.0] and list(c["by_severity"]) == ["0", "1"]
    assert json.loads((out / "compare.json").read_text()) == c
    assert (out / "hv_severity.png").stat().st_size > 1000  # the figure across strengths
    assert (out / "best_J_severity.png").stat().st_size > 1000  # best gentle J across strengths
    for key, one in c["by_severity"].items():
        assert one["wind_scale"] == float(key) and one["seeds"] == [0]
        assert set(one["methods"]) == set(METHODS)
        assert (severity_folder(out, float(key)) / "comparison.json").exists()
    # the wind changes the problem: the paper's GA finds different fronts
    hv = {k: v["methods"]["ga-baseline"]["hypervolume"] for k, v in c["by_severity"].items()}
    assert hv["0"] != hv["1"]
    before = _stamps(out)
    assert len(before) == 2 * 2  # 2 strengths x 2 methods x 1 seed
    # resumed with one more strength and one more seed: the finished runs are untouched
    c2 = run_severities(
        scenario, out, [0.0, 0.5, 1.0], workers=1, seeds=2, methods=METHODS, **BUDGET
    )
    after = _stamps(out)
    assert {k: after[k] for k in before} == before
    assert len(after) == 3 * 2 * 2
    assert list(c2["by_severity"]) == ["0", "0.5", "1"]
    assert c2["by_severity"]["1"]["seeds"] == [0, 1]
    # a one-strength folder is not silently turned into several
    with pytest.raises(Exception, match="one strength"):
        run_severities(
            scenario,
            tmp_path / "c" / "severity-0",
            [0.0, 1.0],
            workers=1,
            seeds=1,
            methods=METHODS,
            **BUDGET,
        )
