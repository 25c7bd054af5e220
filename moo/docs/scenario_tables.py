"""The key tables of ``docs/reference/scenario.md``, generated from the tunables' declarations.

Every scenario key is declared once, on the dataclass that uses it
(:func:`ocp.config.tunable`); this module renders those declarations as Markdown tables
(key, default, unit, range, meaning) and keeps ``docs/reference/scenario.md`` in step with them.
The document holds one region per table between marker comments::

    <!-- keys: approach -->
    | key | default | unit | range | meaning |
    ...
    <!-- /keys: approach -->

and everything outside the regions (the prose) is left as written.  Usage::

    python -m moo.docs.scenario_tables            # print every table
    python -m moo.docs.scenario_tables --write    # rewrite the document's regions
    python -m moo.docs.scenario_tables --check    # exit status 1 when the document is stale

The ``[moo]`` table is declared on :class:`moo.studies.runs.RunSettings`, so this module
(and only this one in ``ocp``) imports the ``moo`` layer; nothing in ``ocp`` imports it.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from moo.studies.runs import RunSettings
from ocp.config import Key, schema_of
from ocp.landing.config import ocp_schema, solver_schema
from ocp.landing.design import DesignBox
from ocp.model.objectives import ObjectiveSpec
from ocp.model.wind import MODEL_KEY, WIND_MODELS, wind_schema
from ocp.scenario import AIRCRAFT_SCHEMA, SCENARIO_SCHEMA, AeroSpec, ApproachSpec

__all__ = [
    "DOC_PATH",
    "schemas",
    "markdown_table",
    "markdown_tables",
    "render",
    "main",
]

#: The document this module maintains (repository checkout).
DOC_PATH = Path(__file__).resolve().parents[2] / "docs" / "reference" / "scenario.md"

_REGION = re.compile(
    r"(<!-- keys: (?P<name>[\w.]+) -->\n)(?P<body>.*?)(<!-- /keys: (?P=name) -->)", re.S
)


def schemas() -> dict[str, dict[str, Key]]:
    """The declared keys of every scenario table, by table name.

    Wind models are the tables ``"wind.<model>"`` (their keys besides ``model``; the
    table ``"wind"`` holds ``model`` itself).
    """
    out: dict[str, dict[str, Key]] = {
        "scenario": dict(SCENARIO_SCHEMA),
        "aircraft": dict(AIRCRAFT_SCHEMA),
        "approach": schema_of(ApproachSpec),
        "wind": {"model": MODEL_KEY},
    }
    for model in WIND_MODELS:
        if model != "none":
            out[f"wind.{model}"] = wind_schema(model)
    out.update(
        {
            "objective": schema_of(ObjectiveSpec),
            "aero": schema_of(AeroSpec),
            "ocp": ocp_schema(),
            "solver": solver_schema(),
            "design": schema_of(DesignBox),
            "moo": schema_of(RunSettings),
        }
    )
    return out


def _number(value: float) -> str:
    """``2``, ``0.04``, ``1e5``, ``1e-7``: integers exactly, floats short."""
    if isinstance(value, int):
        return str(value)
    if value != 0.0 and not 1e-3 <= abs(value) < 1e5:
        mantissa, _, exponent = f"{value:e}".partition("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    return f"{value:g}"


def _default(spec: Key) -> str:
    d = spec.default
    if d is None:
        return "required"
    if isinstance(d, bool):
        return f"`{str(d).lower()}`"
    if isinstance(d, str):
        return f'`"{d}"`'
    return _number(d)


def _range(spec: Key) -> str:
    if spec.choices is not None:
        return ", ".join(f"`{c}`" for c in spec.choices)
    if spec.kind in ("str", "bool") or (spec.lo is None and spec.hi is None):
        return ""
    lo = "-inf" if spec.lo is None else _number(spec.lo)
    hi = "inf" if spec.hi is None else _number(spec.hi)
    return f"{'(' if spec.lo_open else '['}{lo}, {hi}]"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def markdown_table(schema: Mapping[str, Key]) -> str:
    """One Markdown table (key, default, unit, range, meaning) of a table's keys.

    Defaults and ranges are in the key's unit (the unit a bare number is read in).
    """
    lines = ["| key | default | unit | range | meaning |", "| --- | --- | --- | --- | --- |"]
    for name, spec in schema.items():
        unit = spec.unit or ""
        cells = [f"`{name}`", _default(spec), unit, _range(spec), spec.doc]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def _heading(table: str) -> str:
    if table.startswith("wind."):
        return f'`[wind]` with `model = "{table.split(".", 1)[1]}"`'
    return f"`[{table}]`"


def markdown_tables() -> str:
    """Every table, each under a ``## [table]`` heading (what ``python -m`` prints)."""
    parts = [f"## {_heading(t)}\n\n{markdown_table(s)}" for t, s in schemas().items()]
    return "\n".join(parts)


def render(text: str, tables: Mapping[str, Mapping[str, Key]] | None = None) -> str:
    """``text`` with every marked region replaced by the generated table.

    Raises
    ------
    ValueError
        A region names an unknown table, or a table has no region.
    """
    tables = schemas() if tables is None else tables
    seen: list[str] = []

    def fill(m: re.Match[str]) -> str:
        name = m["name"]
        if name not in tables:
            raise ValueError(f"docs: region of unknown table {name!r}")
        seen.append(name)
        return m.group(1) + markdown_table(tables[name]) + m.group(4)

    out = _REGION.sub(fill, text)
    missing = [t for t in tables if t not in seen]
    if missing:
        raise ValueError(f"docs: no '<!-- keys: {missing[0]} -->' region for table {missing[0]}")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: print the tables, or ``--write`` / ``--check`` the document."""
    parser = argparse.ArgumentParser(prog="python -m moo.docs.scenario_tables", description=__doc__)
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", action="store_true", help="rewrite the document's tables")
    group.add_argument("--check", action="store_true", help="exit 1 if the document is stale")
    parser.add_argument("--path", type=Path, default=DOC_PATH, help="the document")
    args = parser.parse_args(argv)
    if not (args.write or args.check):
        print(markdown_tables(), end="")
        return 0
    text = args.path.read_text()
    new = render(text)
    if args.check:
        if new != text:
            print(
                f"{args.path}: key tables are stale; "
                "run python -m moo.docs.scenario_tables --write",
                file=sys.stderr,
            )
            return 1
        return 0
    if new != text:
        args.path.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
