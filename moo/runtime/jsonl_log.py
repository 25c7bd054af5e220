"""Append-only JSON-lines logs of results (a run folder's ``flights.jsonl``,
``lines.jsonl``): one record per line, flushed and fsynced as it is written, so that a
killed run loses at most the line it was writing.

:func:`read_jsonl` ignores a torn last line (the run was killed while writing it) and
reports any other bad line with its file and line number; :func:`end_on_newline` makes
the file end on a newline before the next record is appended (a torn last line is cut,
so that its task runs again; a whole record missing only its newline is kept).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import IO, Any, TypeVar

__all__ = ["append_jsonl", "end_on_newline", "read_jsonl"]

T = TypeVar("T")
#: What a record parser raises on a line that is not one of its records.
_BAD = (ValueError, TypeError, KeyError)


def read_jsonl(path: Path, parse: Callable[[Mapping[str, Any]], T], what: str) -> list[T]:
    """The records of ``path`` in file order (none if it does not exist)."""
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    out = []
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            out.append(parse(json.loads(line)))
        except _BAD as exc:
            if i == len(lines):  # torn by a kill: its task runs again
                break
            raise ValueError(f"{path}:{i}: not {what} ({exc})") from None
    return out


def end_on_newline(path: Path, parse: Callable[[Mapping[str, Any]], Any]) -> None:
    """Make ``path`` end on a newline (see the module docstring)."""
    if not path.exists():
        return
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return
    start = data.rfind(b"\n") + 1
    try:  # killed between the record and its newline: keep the record
        parse(json.loads(data[start:]))
        with path.open("ab") as fh:
            fh.write(b"\n")
    except _BAD:
        with path.open("r+b") as fh:
            fh.truncate(start)


def append_jsonl(fh: IO[str], record: Mapping[str, Any]) -> None:
    """Write one record line to the open file ``fh`` and make it durable."""
    fh.write(json.dumps(record) + "\n")
    fh.flush()
    os.fsync(fh.fileno())
