"""docs/guides/guidance.md's results block is rendered from a Monte Carlo run's JSON."""

from __future__ import annotations

import sys
from pathlib import Path

from moo.evaluations.guidance import FlightRecord, summarize_records

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import guidance_results as gr  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "guidance_seed2027.json"


def _rec(draw: int, method: str, crashed: bool, J: float, solve_ms=None) -> FlightRecord:
    nmpc = None if solve_ms is None else {"solve_ms": solve_ms, "fallbacks": 0, "late": 0}
    return FlightRecord(
        f"{draw:05d}/{method}",
        draw,
        method,
        "ok",
        crashed=crashed,
        stabilized=not crashed,
        h_margin_m=10.0,
        J=J,
        acc_max=1.0,
        nmpc=nmpc,
    )


def _summary(nmpc_crashes: set[int], gs_crashes: set[int], gs_J: float) -> dict:
    recs = [_rec(d, "nmpc", d in nmpc_crashes, 100.0, [10.0, 20.0]) for d in range(20)]
    recs += [_rec(d, "ground-speed", d in gs_crashes, gs_J) for d in range(20)]
    s = summarize_records(recs, ("nmpc", "ground-speed"), 20)
    return {"draws": 20, "seed": 5, "ideal_sensors": False, "failed": 0, **s}


def test_the_verdict_says_where_the_nmpc_loses() -> None:
    lost = gr.render(_summary({1, 2, 3}, {4}, 90.0), "x.json")
    assert "crash probability: **not met**, ground-speed crashes less (0.050 against 0.150" in lost
    assert "survived 1 that ground-speed did not and crashed 3" in lost
    assert "J median: **not met**, ground-speed at or below the NMPC's 100" in lost
    assert "solve time p95: met" in lost
    won = gr.render(_summary({1}, {1, 4, 5}, 150.0), "x.json")
    assert "crash probability: met" in won and "J median: met" in won
    assert "| ground-speed | 0.150 [0.032, 0.379] |" in won
    assert "`landing-opt guidance montecarlo --draws 20 --seed 5 --workers 2`" in won


def test_the_losses_name_the_better_method_and_the_shared_crashes() -> None:
    lost = gr.render(_summary({1, 2, 3}, {4}, 90.0), "x.json")
    assert "**Where the NMPC loses**" in lost
    assert "another method survived a draw the NMPC crashed (ground-speed)" in lost
    # ground-speed crashes on draws 1, 4, 5: the NMPC's one crash (draw 1) is shared, and
    # ground-speed's stabilized fraction is lower, so only the crash line is written.
    won = gr.render(_summary({1}, {1, 4, 5}, 150.0), "x.json")
    assert "stabilized fraction" not in won
    assert "its one crash is a draw that crashed every method (1 such draws)" in won
    s = _summary(set(), {4}, 150.0)
    s["methods"]["ground-speed"]["acc_max_median"] = 0.5
    assert "acc_max median (m/s^2): the NMPC's 1.000 against ground-speed 0.500." in gr.render(
        s, "x.json"
    )
    assert "* nowhere in this table." in gr.render(_summary(set(), {4}, 150.0), "x.json")


def test_a_page_without_the_block_exits_2(tmp_path, capsys) -> None:
    doc = tmp_path / "guidance.md"
    doc.write_text("no block here\n")
    assert gr.main([str(RESULTS), "--doc", str(doc), "--check"]) == 2
    assert capsys.readouterr().err == f"{doc}: no {gr.BEGIN} ... {gr.END} block\n"


def test_docs_guidance_results_match_the_committed_run() -> None:
    assert gr.main([str(RESULTS), "--check"]) == 0
