"""The project's text speaks of the project: no development diary in README, docs or code.

A reader of a docstring or a document needs what a thing does and why, not when or in
which work step it was made, nor on which computer someone once timed it.  This test scans
README.md, docs/**/*.md and every .py file under the packages, tests and benchmarks for
the phrases such diaries are made of (work-step and ticket numbers, the author's computer
and its load, dated measurements: the patterns of ``BANNED``) and fails naming each
file:line.  Dates are allowed only
in benchmark result files (docs/results/benchmarks_*.md) and in the generated blocks of a
page (between ``<!-- name:begin -->`` and ``<!-- name:end -->``, rendered by
``benchmarks/render_results.py``), whose runs are stamped.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: (name, pattern) of the phrases no project text may contain (case-insensitive).
BANNED = (
    # a space is written "[ ]" (the same regular expression), so that this file does not
    # hold the phrases it bans
    ("work-step number", r"\bstops?[ ]\d+"),
    ("ticket number", r"\bissues?[ ]\d+|\bissue-\d+"),
    ("ticket reference", r"\bthe[ ]issue's\b|\bthe[ ]issue[ ](?:asks|quotes|says|wants)\b"),
    ("the author's computer", r"\bthis[ ](?:\d-core[ ]|shared[ ]|quiet[ ])?machine\b"),
    ("machine load", r"\bunder[ ]load\b|\bnothing[ ]else[ ]running\b"),
    ("construction note", r"\bbeing[ ]built\b|\bin[ ]progress\)|\bnext[ ]engineer\b"),
)
#: Only in Markdown: there "session" can only mean the author's working session (in code
#: it is the evaluation session of a run, ``moo.studies.session``).
BANNED_MD = (("working session", r"\b(?:this|previous|last)[ ]session\b"),)
DATE = ("dated note", r"\b20\d\d-\d\d-\d\d\b")
#: Known lines still to be rewritten (file, a fragment of the line).  Keep this short: an
#: entry only excuses the one line it names.
KNOWN: tuple[tuple[str, str], ...] = ()

_COMPILED = [(n, re.compile(p, re.IGNORECASE)) for n, p in BANNED]
_COMPILED_MD = [(n, re.compile(p, re.IGNORECASE)) for n, p in BANNED_MD]
_DATE = (DATE[0], re.compile(DATE[1]))
#: The markers of a page's generated block (``benchmarks/_results.py``).
_BEGIN = re.compile(r"<!-- [\w.-]+:begin -->")
_END = re.compile(r"<!-- [\w.-]+:end -->")


def project_text_files(root: Path = ROOT) -> list[Path]:
    """README.md, docs/**/*.md and the .py files of the packages, tests and benchmarks,
    without this file."""
    files = [root / "README.md", *sorted((root / "docs").rglob("*.md"))]
    for pkg in ("ocp", "moo", "surrogate", "tests", "benchmarks"):
        files += sorted((root / pkg).rglob("*.py"))
    this = Path(__file__).resolve()
    return [f for f in files if f.is_file() and f.resolve() != this]


def dates_allowed(path: Path, root: Path = ROOT) -> bool:
    """Benchmark result files (docs/results/benchmarks_*.md) carry the date of their runs."""
    rel = path.relative_to(root)
    return rel.parts[0] == "docs" and rel.name.startswith("benchmarks_") and rel.suffix == ".md"


def violations(path: Path, root: Path = ROOT) -> list[str]:
    """``file:line: [name] line`` for every banned phrase in ``path``."""
    rules = list(_COMPILED)
    if path.suffix == ".md":
        rules += _COMPILED_MD
    if not dates_allowed(path, root):
        rules.append(_DATE)
    out = []
    text = path.read_text(encoding="utf-8", errors="replace")
    rel = path.relative_to(root).as_posix()
    known = [frag for f, frag in KNOWN if f == rel]
    in_block = False
    for i, line in enumerate(text.splitlines(), 1):
        if path.suffix == ".md" and _BEGIN.search(line):
            in_block = True
        elif path.suffix == ".md" and _END.search(line):
            in_block = False
        if any(frag in line for frag in known):
            continue
        for name, rx in rules:
            if in_block and name == DATE[0]:
                continue  # a generated block carries the date of its run
            if rx.search(line):
                out.append(f"{rel}:{i}: [{name}] {line.strip()[:120]}")
    return out


def test_scan_covers_the_project():
    files = {f.relative_to(ROOT).as_posix() for f in project_text_files()}
    assert "README.md" in files
    assert "docs/reference/design_decisions.md" in files
    assert "ocp/landing/ruler.py" in files
    assert "tests/test_project_text.py" not in files


def test_no_development_diary_in_project_text():
    found = [v for f in project_text_files() for v in violations(f)]
    assert not found, "project text speaks of its own making:\n" + "\n".join(found)


@pytest.mark.parametrize(
    ("name", "line", "expect"),
    [
        # the planted phrases are joined from words: this file holds none of them whole
        ("docs/x.md", " ".join(("measured at", "stop", "23 on the default scenario")), True),
        ("docs/x.md", " ".join(("issue", "14's eight methods")), True),
        ("ocp/x.py", " ".join(('"""Runs on this', 'machine in 2 s."""')), True),
        ("ocp/x.py", " ".join(("# seen under", "load")), True),
        ("ocp/x.py", "# measured (2026-12-21, fresh clone)", True),
        ("docs/x.md", " ".join(("Measured and not kept this", "session: MUMPS")), True),
        ("docs/results/benchmarks_x.md", "Run on 2026-12-12 with", False),
        ("docs/x.md", "`--stop-at-infeasible` stops the line", False),
        ("ocp/x.py", " ".join(("session.evaluate(tasks)  # this", "session's evaluations")), False),
    ],
)
def test_a_planted_violation_is_found(tmp_path, name, line, expect):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"first line\n{line}\n")
    found = violations(path, tmp_path)
    assert bool(found) is expect, found
    if expect:
        assert found[0].startswith(f"{name}:2: ")


def test_a_generated_block_may_carry_its_run_date(tmp_path):
    path = tmp_path / "docs" / "x.md"
    path.parent.mkdir(parents=True)
    stamp = "Run: AMD EPYC, 2 cores; 2026-12-24 05:12:02 UTC, commit d6607eb."
    path.write_text(f"# Page\n<!-- r:begin -->\n{stamp}\n<!-- r:end -->\nmeasured 2026-12-24\n")
    found = violations(path, tmp_path)
    assert found == ["docs/x.md:5: [dated note] measured 2026-12-24"]
    line = " ".join(("run 2026-12-24 of", "stop", "3"))
    path.write_text(f"<!-- r:begin -->\n{line}\n<!-- r:end -->\n")
    assert violations(path, tmp_path) == [f"docs/x.md:2: [work-step number] {line}"]
