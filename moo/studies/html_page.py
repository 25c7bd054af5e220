"""The pieces of the self-contained HTML reports: a figure inlined as base64 PNG with a
caption saying what it shows, a table, and the page around them (one style, one title
line, for every report: the run folders' :mod:`moo.studies.report` and the guidance
Monte Carlo's :mod:`moo.studies.guidance_report`)."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

__all__ = ["DASH", "cell_text", "html_figure", "html_page", "html_table"]

#: What a table shows for a missing value (``None``, NaN).
DASH = "\u2013"

_STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:1em 0;font-size:12px}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}"
    "th{background:#f2f2f2}img{max-width:100%}"
    "figure{margin:1em 0}figcaption{font-size:13px;color:#333;margin-top:.3em}"
    ".provenance td:first-child,.scenario td:first-child{font-weight:bold}"
)


def html_figure(path: Path, caption: str) -> str:
    """The PNG at ``path`` inlined, under ``caption`` (what the figure shows)."""
    data = base64.b64encode(path.read_bytes()).decode()
    text = html.escape(caption)
    return (
        f'<figure><img alt="{text}" src="data:image/png;base64,{data}">'
        f"<figcaption>{text}</figcaption></figure>"
    )


def cell_text(v: Any) -> str:
    """A value as a table shows it (unescaped): floats with 6 significant digits, ``yes``
    / ``no`` for booleans, :data:`DASH` for ``None`` and NaN."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return DASH
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def html_table(rows: list[list[Any]], head: list[str], css: str = "") -> str:
    """A table (:func:`cell_text` of each value, everything escaped); ``css``: its class."""
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join(
        "<tr>" + "".join(f"<td>{html.escape(cell_text(v))}</td>" for v in r) + "</tr>" for r in rows
    )
    cls = f' class="{html.escape(css)}"' if css else ""
    return f"<table{cls}><tr>{h}</tr>{b}</table>"


def html_page(title: str, parts: list[str]) -> str:
    """The whole page: ``title`` as its title and first heading, then ``parts``."""
    t = html.escape(title)
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{t}"
        f"</title><style>{_STYLE}</style></head><body><h1>{t}</h1>{''.join(parts)}"
        "</body></html>"
    )
