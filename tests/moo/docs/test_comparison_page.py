"""docs/results/comparison.md is rendered from a comparison's JSON: the numbers and verdicts come
from it, and ``--check`` fails when the page and the JSON disagree (a small generated JSON,
not a real run)."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from moo.docs.comparison_page import load_comparison, main, render, verdicts


def _method(hv: float, reasons: dict | None = None, evals: float = 20.0) -> dict:
    return {
        "hypervolume": hv,
        "hypervolume_iqr": [hv * 0.9, hv * 1.1],
        "hypervolume_raw": hv / 2,
        "hypervolume_at_equal_wall": hv,
        "evaluations": evals,
        "wall_s": 3.25,
        "n_pareto": 4.0,
        "igd_to_exact": 0.1,
        "igd": 0.2,
        "failed": float(sum((reasons or {}).values())),
        "seeds": [0, 1],
        "cpu_s": 2.5,
        "cpu_s_search": 2.25,
        "cpu_s_per_seed": [2.4, 2.6],
        "evaluations_per_seed": [evals, evals],
        "hypervolume_at_equal_cpu": hv,
        "ruler_infeasible": 0.0,
        "igd_exact": 0.125,
        "failure_reasons": reasons or {},
    }


def _strength(scale: float, paper: float, kriging: float) -> dict:
    return {
        "scenario": "small",
        "seeds": [0, 1],
        "wind_scale": scale,
        "equal_wall_s": 3.0,
        "budget": {"rule": "x", "cpu_s_per_seed": 2.5},
        "exact_reference": {"ideal": [1.0, 0.1], "nadir": [9.0, 2.0], "nadir_solved": True},
        "methods": {
            "exact": _method(0.6125),
            "ocp-nsga2": _method(0.5625),
            "ga-control": _method(0.3125, {"ruler: airspeed": 7}),
            "ga-baseline": _method(paper, {"ruler: alpha": 30, "crashed": 2} if not paper else {}),
            "ga-kriging": _method(kriging),
        },
    }


DATA = {
    "severities": [0.0, 1.0],
    "by_severity": {"0": _strength(0.0, 0.5875, 0.1), "1": _strength(1.0, 0.0, 0.55)},
}


def test_verdicts_are_rules_on_the_numbers():
    calm, strong = (verdicts(DATA["by_severity"][k]) for k in ("0", "1"))
    assert calm[0].startswith("**Best front: exact**")
    assert any("ga-baseline is competitive" in v and "104%" in v for v in calm)
    assert any("The project loses here" in v and "ga-baseline" in v for v in calm)
    assert any("ga-kriging falls behind" in v and "18%" in v for v in calm)
    fails = [v for v in strong if "ga-baseline fails" in v]
    assert fails and "ruler: alpha (30)" in fails[0] and "crashed (2)" in fails[0]
    assert any("ga-kriging is competitive" in v for v in strong)
    assert not any("project loses" in v for v in strong)
    assert any("held" in v for v in calm if "ga-kriging falls behind" in v)
    assert not any("loses plans on the ruler" in v for v in strong)
    lossy = json.loads(json.dumps(DATA["by_severity"]["1"]))
    lossy["methods"]["ocp-nsga2"]["failure_reasons"] = {"ruler: power": 5, "solver: x": 1}
    lost = [v for v in verdicts(lossy) if "ocp-nsga2 loses plans on the ruler" in v]
    assert lost and "ruler: power (5)" in lost[0] and "solver" not in lost[0]


def test_page_carries_every_number_and_the_command(tmp_path):
    page = render(DATA, "c/compare.json", "landing-opt compare x --seeds 2")
    assert page.splitlines()[0].endswith("command: landing-opt compare x --seeds 2 -->")
    for s in ("## Severity 0 (wind x0)", "## Severity 1 (wind x1)", "0.6125", "0.5875"):
        assert s in page
    assert "| ga-baseline | 0.5875 | 0.0000 |" in page  # the summary across strengths
    assert f"[{0.5875 * 0.9:.4f}, {0.5875 * 1.1:.4f}]" in page  # an IQR
    assert "CPU budget per seed: 2.5 s" in page


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_check_fails_when_page_and_json_disagree(tmp_path):
    js = tmp_path / "compare.json"
    js.write_text(json.dumps(DATA))
    code, page, _ = _run(str(js), "--command", "landing-opt compare small")
    assert code == 0
    doc = tmp_path / "comparison.md"
    doc.write_text(page)
    assert _run(str(js), "--check", str(doc))[0] == 0
    # a number of the JSON changes: the page is stale
    other = json.loads(json.dumps(DATA))
    other["by_severity"]["1"]["methods"]["ga-kriging"]["hypervolume"] = 0.5
    js2 = tmp_path / "other.json"
    js2.write_text(json.dumps(other))
    code, _, err = _run(str(js2), "--check", str(doc))
    assert code == 1 and "disagrees" in err and len(err.strip().splitlines()) == 1
    # an edited page is stale too
    doc.write_text(page.replace("0.5875", "0.5876", 1))
    assert _run(str(js), "--check", str(doc))[0] == 1


def test_one_strength_json_is_its_own_strength(tmp_path):
    one = tmp_path / "comparison.json"
    one.write_text(json.dumps(_strength(0.5, 0.25, 0.25)))
    data = load_comparison(one)
    assert list(data["by_severity"]) == ["0.5"] and data["severities"] == [0.5]
    assert "## Severity 0.5 (wind x0.5)" in render(data, str(one), "c")


@pytest.mark.parametrize("bad", ["{not json", "[]"])
def test_unreadable_json_is_one_line(tmp_path, bad):
    js = tmp_path / "bad.json"
    js.write_text(bad)
    code, _, err = _run(str(js))
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_figures_are_copied_under_the_page_names(tmp_path):
    from moo.docs.comparison_page import copy_figures

    run = tmp_path / "run"
    for key in ("0", "1"):
        (run / f"severity-{key}").mkdir(parents=True)
        (run / f"severity-{key}" / "fronts.png").write_bytes(key.encode())
    (run / "hv_severity.png").write_bytes(b"hv")
    done = copy_figures(run, DATA, tmp_path / "fig")
    assert sorted(p.name for p in done) == [
        "compare_fronts_severity-0.png",
        "compare_fronts_severity-1.png",
        "compare_hv_severity.png",
    ]
    assert (tmp_path / "fig" / "compare_fronts_severity-1.png").read_bytes() == b"1"
    page = render(DATA, "x", "c")
    assert all(f"figures/{p.name}" in page for p in done)


def test_the_committed_page_is_rendered_from_the_committed_json():
    """docs/results/comparison.md is the page of docs/results/comparison.json (the run it shows)."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    code, _, err = _run(
        str(root / "docs" / "results" / "comparison.json"),
        "--check",
        str(root / "docs" / "results" / "comparison.md"),
    )
    assert code == 0, err


def test_the_best_gentle_landing_has_a_table_and_a_verdict():
    data = json.loads(json.dumps(DATA))
    for key, vals in (("0", (10.0, 20.0, None)), ("1", (None, 40.0, None))):
        ms = data["by_severity"][key]["methods"]
        for name, j in zip(("exact", "ocp-nsga2", "ga-baseline"), vals, strict=True):
            ms[name]["J_best_acc1"] = j
            ms[name]["J_best_acc1_per_seed"] = [j, None] if j is None else [j, j]
    page = render(data, "c/compare.json", "landing-opt compare x")
    assert "| ocp-nsga2 | 20 (2/2) | 40 (2/2) |" in page
    assert "| ga-baseline | none (0/2) | none (0/2) |" in page
    assert "compare_best_J_severity.png" in page
    calm = verdicts(data["by_severity"]["0"])
    gentle = [v for v in calm if v.startswith("**Best gentle landing")]
    assert gentle and "exact**" in gentle[0] and "ocp-nsga2 20 (2x)" in gentle[0]
    assert "none in most seeds: ga-baseline" in gentle[0]
    assert not any("Best gentle" in v for v in verdicts(DATA["by_severity"]["0"]))
