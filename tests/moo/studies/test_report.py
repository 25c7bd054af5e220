"""``landing-opt report RUN`` for every kind of run folder: the page's title, scenario
table, results with human names and the numbers of ``summary.json``, a caption for every
figure, the provenance the run recorded; a folder that is no run: one line, status 2.

Each run is the tiny scenario at the cheapest budget (the comparison's page is checked
in tests/cli/test_moo_commands.py with :func:`check_page`)."""

from __future__ import annotations

import json
import math
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

import moo.cli.app
from tests.conftest import TINY

PROVENANCE_ITEMS = (
    "landing-opt version",
    "git commit",
    "date (UTC)",
    "Python",
    "casadi",
    "numpy",
    "scipy",
    "pymoo",
    "matplotlib",
    "jsbsim",
    "platform",
    "processor",
    "cores",
)
SCENARIO_ROWS = (
    "aircraft",
    "approach airspeed",
    "glide slope",
    "initial altitude h0",
    "wind model",
    "wind strength",
    "objective",
    "horizon",
)
#: Raw ``summary.json`` keys that must not show on a page.
RAW_KEYS = ("evaluations_new", "evaluations_total", "resim_max_dh_m", "front_acc_max_at_start")


class Page(HTMLParser):
    """The title, the tables (by class: rows of cell texts), the images with their
    captions and the text of a report."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.title = ""
        self.h1 = ""
        self.tables: list[tuple[str, list[list[str]]]] = []
        self.images = 0
        self.captions: list[str] = []
        self.text: list[str] = []
        self._tag: list[str] = []
        self._cell: list[str] | None = None
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self._tag.append(tag)
        if tag == "table":
            self.tables.append((dict(attrs).get("class") or "", []))
        elif tag == "tr":
            self.tables[-1][1].append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "img":
            self.images += 1
            self._tag.pop()
        elif tag == "figcaption":
            self.captions.append("")

    def handle_endtag(self, tag: str) -> None:
        if self._tag and self._tag[-1] == tag:
            self._tag.pop()
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data: str) -> None:
        self.text.append(data)
        top = self._tag[-1] if self._tag else ""
        if top == "title":
            self.title += data
        elif top == "h1":
            self.h1 += data
        elif top == "figcaption":
            self.captions[-1] += data
        if self._cell is not None:
            self._cell.append(data)

    def table(self, css: str) -> list[list[str]]:
        """The rows of the tables of class ``css``, headings left out."""
        rows = [r for c, t in self.tables if c == css for r in t[1:]]
        assert rows, f"no {css} table"
        return rows

    def value(self, css: str, name: str) -> str:
        """The value cell of the row named ``name`` in the ``css`` tables."""
        found = [r[1] for r in self.table(css) if r and r[0] == name]
        assert found, f"no row {name!r} in the {css} table"
        return found[0]


def check_page(path: Path, title: str, numbers: dict[str, Any]) -> Page:
    """The checks every report passes; ``numbers``: result row name -> the value of
    ``summary.json`` it must show (to 6 significant digits)."""
    page = Page(path.read_text())
    assert title in page.title and page.h1 == page.title
    names = {r[0] for r in page.table("scenario")}
    assert set(SCENARIO_ROWS) <= names, names
    assert float(page.value("scenario", "glide slope")) == pytest.approx(3.0)
    prov = {r[0]: r[1] for r in page.table("provenance")}
    assert set(PROVENANCE_ITEMS) <= set(prov)
    for item in ("landing-opt version", "Python", "numpy", "casadi", "cores", "date (UTC)"):
        assert prov[item] not in ("", "\u2013"), item
    assert "Recorded by the run" in "".join(page.text)
    assert page.images >= 1 and len(page.captions) == page.images
    assert all(len(c) > 40 and not c.endswith(".png") for c in page.captions), page.captions
    text = "".join(page.text)
    assert "None" not in text and "nan" not in text.split()
    for raw in RAW_KEYS:
        assert raw not in text, raw
    for name, want in numbers.items():
        shown = page.value("results", name)
        if want is None:
            assert shown == "\u2013", name
        elif isinstance(want, str):
            assert shown == want, name
        else:
            assert math.isclose(float(shown), want, rel_tol=5e-6, abs_tol=1e-12), name
    return page


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Path:
    """A folder for the module's run folders, with the tiny scenario in it."""
    root = tmp_path_factory.mktemp("report")
    (root / "tiny.toml").write_text(TINY)
    return root


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = moo.cli.main(list(argv))
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _summary(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "summary.json").read_text())


def test_solve_report(runs, capsys) -> None:
    out = runs / "solve"
    code, _, _ = _cli(capsys, "solve", str(runs / "tiny.toml"), "--out", str(out))
    assert code == 0
    code, stdout, _ = _cli(capsys, "report", str(out))
    assert code == 0 and "report.html" in stdout
    s = _summary(out)
    check_page(
        out / "report.html",
        "landing-opt solve",
        {
            "glide-path objective J": s["J"],
            "largest acceleration acc_max": s["acc_max"],
            "J of the fixed trim controls": s["J_fixed_control"],
            "solver status": s["status"],
            "re-simulation within tolerance": "yes",
        },
    )


def test_simulate_report(runs, capsys) -> None:
    out = runs / "simulate"
    code, _, _ = _cli(capsys, "simulate", str(runs / "tiny.toml"), "--out", str(out))
    assert code == 0 and (out / "scenario.toml").exists() and (out / "run.json").exists()
    target = runs / "simulate.html"
    code, _, _ = _cli(capsys, "report", str(out), "--out", str(target))
    assert code == 0
    s = _summary(out)
    check_page(
        target,
        "landing-opt simulate",
        {
            "glide-path objective J": s["J"],
            "largest acceleration acc_max": s["acc_max"],
            "trim angle of attack": s["trim"]["alpha_deg"],
            "still air: glide-path objective J": s["still_air"]["J"],
            "time of ground contact": s["contact_time_s"],
        },
    )


def test_pareto_report(runs, capsys) -> None:
    out = runs / "pareto"
    budget = ("--pop", "4", "--generations", "1", "--workers", "1", "--no-progress")
    code, _, _ = _cli(capsys, "pareto", str(runs / "tiny.toml"), "--out", str(out), *budget)
    assert code == 0
    code, _, _ = _cli(capsys, "report", str(out))
    assert code == 0
    s = _summary(out)
    page = check_page(
        out / "report.html",
        "landing-opt pareto: ocp-nsga2",
        {
            "hypervolume (normalized)": s["hypervolume"],
            "non-dominated designs": float(s["n_pareto"]),
            "anchor: smallest J": s["anchors"]["J_utopia"],
            "IGD to the exact front": None,
        },
    )
    assert float(page.value("scenario", "wind scale")) == 1.0


def test_atlas_report(runs, capsys) -> None:
    out = runs / "atlas"
    code, _, _ = _cli(
        capsys,
        "atlas",
        str(runs / "tiny.toml"),
        "--grid",
        "KW=5:25:2,X1=300:900:2",
        "--no-boundary",
        "--workers",
        "1",
        "--no-progress",
        "--out",
        str(out),
    )
    assert code == 0
    code, _, _ = _cli(capsys, "report", str(out))
    assert code == 0
    s = _summary(out)
    check_page(
        out / "report.html",
        "landing-opt atlas",
        {
            "survivable fraction of the grid": s["survivable_fraction"],
            "grid points solved": float(s["solves"]),
        },
    )


def test_guidance_report(tmp_path, capsys) -> None:
    pytest.importorskip("jsbsim")
    out = tmp_path / "mc"
    code, _, _ = _cli(
        capsys,
        "guidance",
        "montecarlo",
        "--draws",
        "1",
        "--methods",
        "no-reaction,ground-speed",
        "--workers",
        "1",
        "--no-progress",
        "--out",
        str(out),
    )
    assert code == 0
    written_at_run = Page((out / "report.html").read_text()).title
    code, _, _ = _cli(capsys, "report", str(out), "--out", str(tmp_path / "again.html"))
    assert code == 0
    page = check_page(tmp_path / "again.html", "landing-opt guidance Monte Carlo", {})
    assert page.title == written_at_run  # one page builder, at run time and after
    s = _summary(out)
    rows = {r[0]: r for r in page.table("results")}
    for m, stats in s["methods"].items():
        assert float(rows[m][1]) == pytest.approx(stats["p_crash"], rel=5e-6)
        median = stats["J_median"]
        assert (
            rows[m][5] == "\u2013"
            if median is None
            else float(rows[m][5]) == pytest.approx(median, rel=5e-6)
        )


@pytest.mark.parametrize("what", ["empty", "file", "missing"])
def test_a_folder_that_is_no_run_is_one_line_and_status_2(tmp_path, capsys, what) -> None:
    folder = tmp_path / "x"
    if what == "empty":
        folder.mkdir()
    elif what == "file":
        folder.mkdir()
        (folder / "notes.txt").write_text("not a run")
    code, out, err = _cli(capsys, "report", str(folder))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "not a run folder" in err
    assert not (folder / "report.html").exists()
