"""Resume after a crash: kill ``landing-opt pareto`` mid-run (SIGINT, then SIGKILL), resume,
and check that no finished evaluation is lost or repeated and that the final store equals
an uninterrupted run's."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import TINY

from moo.store import RunStore

# The landing-opt command line, in a child process that the test can kill.
LAUNCH = "import sys, moo.cli; sys.exit(moo.cli.main(sys.argv[1:]))"
# 10 generations: with the faster solves of stop 23 a run of 4 could finish between two
# polls of the store, before the interrupt it is meant to receive.
BUDGET = ["--pop", "6", "--generations", "10", "--seed", "5", "--workers", "1", "--no-progress"]
TOTAL = 3 + 60  # the anchors, then 6 x 10 designs


def _count(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        con = sqlite3.connect(db, timeout=5)
        n = con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
        con.close()
        return n
    except sqlite3.OperationalError:
        return 0


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", LAUNCH, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=Path(__file__).resolve().parents[1],
    )


def _stop_after(proc: subprocess.Popen, db: Path, n: int, sig: int) -> int:
    t0 = time.monotonic()
    # 600 s: the first three evaluations are the anchors, the acc-only one a few hundred
    # IPOPT iterations (2 min on a loaded 2-core machine)
    while _count(db) < n and proc.poll() is None and time.monotonic() - t0 < 600:
        time.sleep(0.02)
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
    proc.wait(timeout=60)
    return _count(db)


def _snapshot(folder: Path) -> dict:
    with RunStore.open(folder) as st:
        return {
            r.key: (tuple(r.x), r.J, r.acc_max, r.status, r.iterations, r.warm_key)
            for r in st.records()
        }


@pytest.mark.slow
def test_kill_and_resume_loses_and_repeats_nothing(tmp_path):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY)
    run = tmp_path / "run"
    db = run / "evaluations.sqlite"

    # 1. Ctrl-C after a few evaluations: exit 130, a resume hint, the store kept.
    p = _start(["pareto", str(scen), "--out", str(run), *BUDGET])
    n1 = _stop_after(p, db, 3, signal.SIGINT)
    assert p.returncode == 130, p.stderr.read()
    assert "--resume" in p.stderr.read()
    assert 3 <= n1 < TOTAL
    first = _snapshot(run)

    # 2. Resume, then kill -9 mid-run (no clean-up at all).
    p = _start(["pareto", "--resume", str(run), *BUDGET])
    n2 = _stop_after(p, db, n1 + 6, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    assert n1 < n2 < TOTAL
    second = _snapshot(run)
    assert {k: second[k] for k in first} == first  # nothing lost or changed

    # 3. Resume to the end.
    p = _start(["pareto", "--resume", str(run), *BUDGET, "--json"])
    out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    import json

    s = json.loads(out.strip().splitlines()[-1])
    assert s["evaluations_total"] == TOTAL and s["evaluations_new"] == TOTAL - n2
    final = _snapshot(run)
    assert {k: final[k] for k in second} == second

    # 4. Same as an uninterrupted run.
    ref = tmp_path / "ref"
    p = _start(["pareto", str(scen), "--out", str(ref), *BUDGET])
    p.communicate(timeout=300)
    assert p.returncode == 0
    assert final == _snapshot(ref)
    status = subprocess.run(
        [sys.executable, "-c", LAUNCH, "status", str(run), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    st = json.loads(status.stdout.strip().splitlines()[-1])
    assert st == {
        "run_dir": str(run),
        "method": "ocp-nsga2",
        "evaluations_done": TOTAL,
        "failed": 0,
        "finished": True,
    }
