"""docs/reference/scenario.md's key tables are generated from the tunables' declarations and must
not drift from them."""

from __future__ import annotations

import pytest

from moo.docs.scenario_tables import (
    DOC_PATH,
    main,
    markdown_table,
    markdown_tables,
    render,
    schemas,
)
from ocp.config import parse_table
from ocp.scenario import _TABLES


def test_docs_scenario_md_matches_the_declarations():
    text = DOC_PATH.read_text()
    assert render(text) == text, (
        "docs/reference/scenario.md key tables are stale: "
        "run python -m moo.docs.scenario_tables --write"
    )


def test_every_scenario_table_has_generated_keys():
    names = {t.split(".")[0] for t in schemas()}
    assert names == set(_TABLES)
    text = DOC_PATH.read_text()
    for table in schemas():
        assert f"<!-- keys: {table} -->" in text


@pytest.mark.parametrize("table", list(schemas()))
def test_declared_defaults_parse(table):
    schema = schemas()[table]
    values = parse_table({}, schema, table)  # every declared default is in its range
    assert set(values) == set(schema)


def test_table_rows_show_default_unit_and_range():
    s = schemas()
    approach = markdown_table(s["approach"])
    assert "| `glide_slope` | 3 | deg | [0, 10] | glide-path angle, descending positive |" in (
        approach
    )
    assert '| `jit` | `"auto"` |  | `auto`, `on`, `off` |' in markdown_table(s["solver"])
    assert "| `eps` | 1 | m/s^2 | [0.001, 100] |" in markdown_table(s["ocp"])
    assert '## `[wind]` with `model = "miele"`' in markdown_tables()


def test_render_rejects_unknown_and_missing_regions():
    with pytest.raises(ValueError, match="unknown table 'nope'"):
        render("<!-- keys: nope -->\n<!-- /keys: nope -->\n")
    with pytest.raises(ValueError, match="no '<!-- keys: scenario -->' region"):
        render("no regions here\n")


def test_cli_check_and_write(tmp_path, capsys):
    doc = tmp_path / "scenario.md"
    stale = DOC_PATH.read_text().replace("| `h0` | 300 |", "| `h0` | 301 |")
    doc.write_text(stale)
    assert main(["--check", "--path", str(doc)]) == 1
    assert main(["--write", "--path", str(doc)]) == 0
    assert doc.read_text() == DOC_PATH.read_text()
    assert main(["--check", "--path", str(doc)]) == 0
    assert main([]) == 0
    assert "## `[approach]`" in capsys.readouterr().out
