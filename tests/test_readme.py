"""The README's Python quick start runs as written and its figures are what it says."""

from __future__ import annotations

import contextlib
import io
import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _quickstart() -> str:
    text = (ROOT / "README.md").read_text()
    block = re.search(
        r"<!-- quickstart:begin -->\s*```python\n(.*?)```\s*<!-- quickstart:end -->", text, re.S
    )
    assert block is not None, "README.md has no quick-start block between the markers"
    return block.group(1)


def test_readme_python_quickstart_runs(tmp_path: Path) -> None:
    code = _quickstart()
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "README.md quick start", "exec"), {"__name__": "__readme__"})
    finally:
        os.chdir(cwd)
    printed = out.getvalue()
    status, J, acc = re.search(r"(\w+): J = ([\d.]+), acc_max = ([\d.]+) m/s\^2", printed).groups()
    assert status == "Solve_Succeeded"
    # The default optimum (docs/guides/ocp.md): J about 8.8, acc_max about 1.96 m/s^2.
    assert 5.0 < float(J) < 15.0 and 1.0 < float(acc) < 3.0
    dh = float(re.search(r"max \|dh\| = ([\d.]+) m", printed).group(1))
    assert dh < 0.5  # the re-simulation tolerance of the solve study
    assert (tmp_path / "approach.png").stat().st_size > 10_000


MAIN_JOB = (
    "python3 -m venv .venv && . .venv/bin/activate && pip install -e . && "
    "landing-opt pareto --out runs/default"
)
TEST_LINE = (
    'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" && '
    "python -m pytest -q"
)


def test_readme_set_up_lines_are_whole_and_match_ci() -> None:
    """The two set-up lines are in the README as single lines, and CI runs the second."""
    lines = (ROOT / "README.md").read_text().splitlines()
    assert MAIN_JOB in lines and TEST_LINE in lines
    ci = (ROOT / ".ci" / "run").read_text()
    install_and_test = TEST_LINE.split("activate && ", 1)[1]
    assert install_and_test.replace("pip install -e", "pip install -q -e") in ci


def test_readme_is_short_and_its_links_exist() -> None:
    """At most 100 lines; every relative link and figure it names exists."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 100
    targets = re.findall(r"\]\(([^)#]+)\)", text)
    assert "docs/reference/cli.md" in targets
    missing = [t for t in targets if not t.startswith("http") and not (ROOT / t).exists()]
    assert not missing, missing
