"""The example of docs/reference/api.md runs as written, on the tiny scenario."""

from __future__ import annotations

import contextlib
import io
import os
import re
from pathlib import Path

from tests.conftest import TINY

ROOT = Path(__file__).resolve().parents[1]


def _example() -> str:
    text = (ROOT / "docs" / "reference" / "api.md").read_text()
    block = re.search(r"<!-- api:begin -->\s*```python\n(.*?)```\s*<!-- api:end -->", text, re.S)
    assert block is not None, "docs/reference/api.md has no example between the markers"
    return block.group(1)


def test_api_example_runs(tmp_path: Path) -> None:
    (tmp_path / "scenario.toml").write_text(TINY)
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(_example(), "docs/reference/api.md", "exec"), {"__name__": "__api__"})
    finally:
        os.chdir(cwd)
    printed = out.getvalue()
    n_cold, J_cold = re.search(r"cold: (\d+) iterations, J = ([\d.]+)", printed).groups()
    n_warm, J_warm, why = re.search(
        r"warm: (\d+) iterations, J = ([\d.]+), abandoned: (\w+)", printed
    ).groups()
    assert int(n_warm) <= 5 < int(n_cold) and J_warm == J_cold and why == "None"
    assert "eps-sweep finished" in printed and "(4, 5) (4, 2)" in printed
    assert (tmp_path / "runs" / "solve" / "solution.npz").is_file()
    assert (tmp_path / "runs" / "sweep" / "summary.json").is_file()
