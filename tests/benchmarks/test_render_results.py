"""The result pages' generated blocks match their result files (benchmarks/render_results.py).

The pages' measured tables are rendered from ``benchmarks/results/*.json``; these tests
run the renderer's ``--check`` on every page (no benchmark runs) and check the block
mechanism of ``benchmarks/_results.py`` on planted pages.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import _results as res  # noqa: E402
import render_results as rr  # noqa: E402

PAGES = sorted(p.relative_to(ROOT).as_posix() for p in rr.BLOCKS.pages())


def test_the_result_pages_are_covered() -> None:
    assert "docs/results/benchmarks_ocp.md" in PAGES
    assert "docs/results/benchmarks_kriging.md" in PAGES
    assert "docs/results/validation.md" in PAGES
    assert "docs/guides/aero_database.md" in PAGES
    assert "docs/guides/abort_landing.md" in PAGES
    assert "docs/guides/atlas.md" in PAGES
    assert "docs/guides/guidance.md" in PAGES
    assert "docs/guides/moo.md" in PAGES
    assert "docs/guides/ocp.md" in PAGES
    assert "docs/reference/ga_simulation.md" in PAGES
    assert "docs/reference/aircraft.md" in PAGES


@pytest.mark.parametrize("page", PAGES)
def test_page_matches_its_result_files(page: str) -> None:
    assert rr.main(["--page", page, "--check"]) == 0


def test_every_block_names_its_command_and_run() -> None:
    for b in rr.BLOCKS.blocks:
        if b.name == "guidance-results":  # the Monte Carlo's summary has its own header
            continue
        text = b.text()
        prov = res.read_result(b.source)["provenance"]
        if "command" not in prov:  # written before its script recorded the command line
            assert b.name == "moo-main-job", b.name
            assert f"`{res.relative(b.source)}`, written by `python benchmarks/" in text
            assert f"commit {prov['commit'][:7]}." in text and prov["date"][:10] in text
            continue
        assert f"written by `{prov['command']}`" in text, b.name
        assert res.provenance_line(prov) in text, b.name


def test_a_page_without_markers_is_refused_with_one_line() -> None:
    with pytest.raises(res.BlockError) as e:
        res.replace_block("# A page\n\nprose only\n", "ocp-anchor", "new", "docs/x.md")
    want = "docs/x.md: no <!-- ocp-anchor:begin --> ... <!-- ocp-anchor:end --> block"
    assert str(e.value) == want
    begin, end = res.markers("b")
    with pytest.raises(res.BlockError, match="no <!-- b:begin -->"):
        res.replace_block(f"{end}\nx\n{begin}\n", "b", "new")  # out of order
    with pytest.raises(res.BlockError, match="more than one"):
        res.replace_block(f"{begin}\n{end}\n{begin}\n{end}\n", "b", "new")


def test_the_block_is_replaced_between_its_markers() -> None:
    begin, end = res.markers("b")
    page = f"intro\n{begin}\nold\n{end}\nafter\n"
    assert res.replace_block(page, "b", "new") == f"intro\n{begin}\nnew\n{end}\nafter\n"


def _planted(tmp_path: Path, value: float) -> tuple[res.Registry, Path, Path]:
    source = tmp_path / "r.json"
    res.write_result(source, {"value": value})
    begin, end = res.markers("v")
    page = tmp_path / "page.md"
    page.write_text(f"# Page\n\n{begin}\nstale\n{end}\n\nprose\n")
    blocks = res.Registry()

    @blocks.add("v", str(page), str(source))
    def v(result: dict, src: str) -> str:
        return f"value {result['value']:.2f}"

    return blocks, page, source


def test_drift_is_found_and_write_removes_it(tmp_path: Path) -> None:
    blocks, page, source = _planted(tmp_path, 1.5)
    (bl,) = blocks.pages()[page]
    assert res.sync_page(page, [bl], write=False) == ["v"]
    assert "stale" in page.read_text()
    assert res.sync_page(page, [bl], write=True) == ["v"]
    assert "value 1.50\n" in page.read_text() and page.read_text().endswith("\nprose\n")
    assert res.sync_page(page, [bl], write=False) == []
    res.write_result(source, {"value": 2.0})
    assert res.sync_page(page, [bl], write=False) == ["v"]


def test_bad_pages_and_result_files_name_the_problem(tmp_path: Path) -> None:
    blocks, page, source = _planted(tmp_path, 1.0)
    (bl,) = blocks.pages()[page]
    begin, end = res.markers("w")
    page.write_text(page.read_text() + f"{begin}\n{end}\n")
    with pytest.raises(res.BlockError, match="no renderer for the block"):
        res.sync_page(page, [bl], write=False)
    source.write_text(json.dumps({"other": 1}))
    with pytest.raises(ValueError, match=r"r\.json: no 'value' for the block v$"):
        bl.text()
    source.unlink()
    with pytest.raises(FileNotFoundError, match=r"r\.json: no such result file$"):
        bl.text()
    with pytest.raises(ValueError, match="registered twice"):
        blocks.add("v", str(page), str(source))(lambda r, s: "")


def test_the_cli_exits_1_on_drift_and_2_on_a_page_without_markers(
    tmp_path: Path, monkeypatch, capsys
) -> None:
    blocks, page, _ = _planted(tmp_path, 1.0)
    monkeypatch.setattr(rr, "BLOCKS", blocks)
    assert rr.main(["--check"]) == 1
    assert "block(s) v differ from their result files" in capsys.readouterr().err
    assert rr.main(["--write"]) == 0 and rr.main(["--check"]) == 0
    page.write_text("# Page\n\nno block\n")
    capsys.readouterr()
    assert rr.main(["--check"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.endswith("no <!-- v:begin --> ... <!-- v:end --> block\n")


def test_the_renderer_refuses_an_unknown_page(capsys) -> None:
    assert rr.main(["--page", "README.md", "--check"]) == 2
    assert capsys.readouterr().err.strip().endswith("README.md: no generated blocks")


def test_provenance_records_where_the_figures_come_from(monkeypatch) -> None:
    monkeypatch.setattr(res, "machine_anchor_ms", lambda: 12.3456)  # the workload takes ~1 s
    prov = res.provenance(["smt"], argv=[str(ROOT / "benchmarks" / "x.py"), "--runs", "3"])
    assert prov["command"] == "python benchmarks/x.py --runs 3"
    assert set(prov["packages"]) == {"casadi", "numpy", "scipy", "smt"}
    assert prov["machine_anchor_ms"] == 12.346 and prov["cpu"] and prov["date"].endswith("+00:00")
    line = res.provenance_line({**prov, "commit": "0123456789abcdef+", "cores": 2})
    assert ", 2 cores; Python " in line and line.endswith("commit 0123456+")
    assert f"casadi {prov['packages']['casadi']}" in line
