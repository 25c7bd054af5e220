"""The pieces of the self-contained HTML reports: a figure inlined as base64 PNG, a
table, and the page around them (one style for every report)."""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

__all__ = ["html_figure", "html_page", "html_table"]

_STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:auto}"
    "table{border-collapse:collapse;margin:1em 0;font-size:12px}"
    "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}"
)


def html_figure(path: Path) -> str:
    """The PNG at ``path`` inlined, with its file name as the caption."""
    data = base64.b64encode(path.read_bytes()).decode()
    return (
        f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{html.escape(path.name)}</figcaption></figure>"
    )


def html_table(rows: list[list[Any]], head: list[str]) -> str:
    """A table; floats with 6 significant digits, everything escaped."""

    def cell(v: Any) -> str:
        return f"{v:.6g}" if isinstance(v, float) else html.escape(str(v))

    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def html_page(title: str, parts: list[str]) -> str:
    """The whole page."""
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
        f"</title><style>{_STYLE}</style></head><body>{''.join(parts)}</body></html>"
    )
