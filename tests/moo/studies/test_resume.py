"""Resume after a crash: kill ``landing-opt pareto`` mid-run (SIGINT, then SIGKILL), resume,
and check that no finished evaluation is lost or repeated and that the final store equals
an uninterrupted run's."""

from __future__ import annotations

import os
import select
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from moo.evaluations.run_store import RunStore
from tests.conftest import TINY

# The landing-opt command line, in a child process that the test can kill; PAUSED stops
# it at a known number of stored evaluations (tests/paused_cli.py).
LAUNCH = "import sys, moo.cli; sys.exit(moo.cli.main(sys.argv[1:]))"
PAUSED = (
    "import sys; sys.path.insert(1, 'tests'); import paused_cli; "
    "sys.exit(paused_cli.main(sys.argv[1:]))"
)
BUDGET = ["--pop", "6", "--generations", "4", "--seed", "5", "--workers", "1", "--no-progress"]
TOTAL = 3 + 24  # the anchors, then 6 x 4 designs


def _count(db: Path) -> int:
    con = sqlite3.connect(db, timeout=5)
    try:
        return con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
    finally:
        con.close()


def _start(args: list[str], pause_at: int | None = None) -> tuple[subprocess.Popen, int | None]:
    """The command line in a child; with ``pause_at`` it stops once its store holds that
    many evaluations and says so on the returned pipe."""
    code, fds, r = LAUNCH, (), None
    if pause_at is not None:
        r, w = os.pipe()
        code, fds, args = PAUSED, (w,), [str(w), str(pause_at), *args]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        pass_fds=fds,
        cwd=Path(__file__).resolve().parents[3],
    )
    if pause_at is not None:
        os.close(w)  # the child holds the only write end: EOF if it ends without pausing
    return proc, r


def _stop_at(proc: subprocess.Popen, pipe: int, db: Path, sig: int) -> int:
    """Wait until the paused child reports its row count, then send ``sig``."""
    # 600 s: only a guard against a hung child; the first three evaluations are the
    # anchors, the acc-only one a few hundred IPOPT iterations (2 min on a loaded machine)
    ready, _, _ = select.select([pipe], [], [], 600)
    said = os.read(pipe, 64).decode() if ready else ""
    os.close(pipe)
    if not said:
        proc.kill()
        _, err = proc.communicate(timeout=60)
        pytest.fail(f"the run ended or hung before its pause (rc {proc.returncode}): {err}")
    os.killpg(proc.pid, sig)
    proc.wait(timeout=60)
    n = _count(db)
    assert n == int(said)  # every stored evaluation was committed before the signal
    return n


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

    # 1. Ctrl-C after the anchors: exit 130, a resume hint, the store kept.
    p, pipe = _start(["pareto", str(scen), "--out", str(run), *BUDGET], pause_at=3)
    n1 = _stop_at(p, pipe, db, signal.SIGINT)
    err = p.stderr.read()
    assert p.returncode == 130, err
    assert "--resume" in err
    assert n1 == 3
    first = _snapshot(run)
    assert set(first) == {"anchor-J", "anchor-acc", "anchor-nadir"}

    # 2. Resume, then kill -9 after the first generation (no clean-up at all).
    p, pipe = _start(["pareto", "--resume", str(run), *BUDGET], pause_at=n1 + 6)
    n2 = _stop_at(p, pipe, db, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    assert n2 == 9
    second = _snapshot(run)
    assert {k: second[k] for k in first} == first  # nothing lost or changed
    assert set(second) - set(first) == {f"g0000-i{i:04d}" for i in range(6)}

    # 3. Resume to the end.
    p, _ = _start(["pareto", "--resume", str(run), *BUDGET, "--json"])
    out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    import json

    s = json.loads(out.strip().splitlines()[-1])
    assert s["evaluations_total"] == TOTAL and s["evaluations_new"] == TOTAL - n2
    final = _snapshot(run)
    assert {k: final[k] for k in second} == second

    # 4. Same as an uninterrupted run.
    ref = tmp_path / "ref"
    p, _ = _start(["pareto", str(scen), "--out", str(ref), *BUDGET])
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
