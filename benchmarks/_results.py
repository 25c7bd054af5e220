"""Measured results as data: the provenance a benchmark records with its figures, the
result files under ``benchmarks/results/``, and the generated blocks of the pages that
report them.

Every benchmark takes ``--json-out FILE`` (:func:`add_json_out`) and writes
``{"benchmark", "provenance", ...figures}`` there with :func:`save`; :func:`provenance`
says when, from which commit, with which Python and package versions, on which CPU and
at which machine anchor (``_machine.machine_anchor_ms``, so that figures of different runs
compare as ratios) the figures were measured, and by which command; :func:`start` takes
it and prints its line first.

A page keeps each generated block between ``<!-- name:begin -->`` and
``<!-- name:end -->``; :func:`replace_block` puts a rendered block there and refuses a
page without the markers.  A :class:`Block` ties a marker name to its page, its result
file and the function that renders it; ``render_results.py`` lists the blocks and checks
or rewrites the pages.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import re
import shlex
import statistics
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import cpu_model, machine_anchor_ms  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
#: Packages every benchmark records; each adds the ones it uses.
BASE_PACKAGES = ("casadi", "numpy", "scipy")


class BlockError(ValueError):
    """A page without the markers of a block (or with more than one such block)."""


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def command(argv: Sequence[str] | None = None) -> str:
    """The command line of this process as run from the repository root
    (``python benchmarks/bench_ocp.py --runs 3``)."""
    argv = list(sys.argv if argv is None else argv)
    script = Path(argv[0])
    try:
        script = script.resolve().relative_to(ROOT)
    except ValueError:
        pass
    return "python " + shlex.join([script.as_posix(), *argv[1:]])


def provenance(packages: Iterable[str] = (), argv: Sequence[str] | None = None) -> dict[str, Any]:
    """Where a benchmark's figures come from.

    ``{"date", "commit", "command", "python", "packages", "platform", "cpu", "cores",
    "machine_anchor_ms"}``: the date (ISO 8601, UTC) and the git commit (``+`` marks local
    changes) of :func:`moo.runtime.provenance.provenance`, the command line, the versions of
    :data:`BASE_PACKAGES` and ``packages`` (distribution names; ``None`` when one is not
    installed), the CPU model, the core count and the machine anchor, ms, measured now.
    """
    from moo.runtime.provenance import provenance as run_provenance

    run = run_provenance()
    names = dict.fromkeys([*BASE_PACKAGES, *packages])
    return {
        "date": run["date"],
        "commit": run["commit"],
        "command": command(argv),
        "python": run["python"],
        "packages": {p: _version(p) for p in names},
        "platform": run["machine"]["platform"],
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "machine_anchor_ms": round(machine_anchor_ms(), 3),
    }


def provenance_line(prov: Mapping[str, Any]) -> str:
    """One line of a :func:`provenance`: CPU, cores, versions, machine anchor, date, commit."""
    pk = ", ".join(f"{k} {v}" for k, v in prov["packages"].items() if v is not None)
    commit = prov["commit"] or "unknown"
    short = commit[:7] + ("+" if commit.endswith("+") else "")
    date = prov["date"].replace("T", " ").replace("+00:00", " UTC")
    return (
        f"{prov['cpu']}, {prov['cores']} cores; Python {prov['python']}, {pk}; "
        f"machine anchor {prov['machine_anchor_ms']:.1f} ms; {date}, commit {short}"
    )


def start(packages: Iterable[str] = (), argv: Sequence[str] | None = None) -> dict[str, Any]:
    """The :func:`provenance` of a benchmark's run, taken now (after its options are
    checked: the machine anchor is a workload of about a second), with its
    :func:`provenance_line` printed as ``machine: ...``, so that the output names where
    its figures come from before the first of them."""
    prov = provenance(packages, argv)
    print(f"machine: {provenance_line(prov)}", flush=True)
    return prov


def _plain(value: Any) -> Any:
    """A NumPy scalar or array as the Python number or list JSON writes."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def write_result(path: str | Path, payload: Mapping[str, Any]) -> Path:
    """Write one result file (JSON, indented, newline-terminated; NumPy scalars and arrays
    as numbers and lists); returns its path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(payload, indent=1, default=_plain) + "\n")
    return path


def median_time(fn: Callable[[], object], runs: int, warm_up: bool = True) -> float:
    """Median wall time (s) of ``runs`` calls of ``fn``, after one untimed call unless
    ``warm_up`` is false."""
    if warm_up:
        fn()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def at_least_one(text: str) -> int:
    """The argparse ``type`` of a benchmark's count option (``--runs``, ``--repeats``): an
    integer of at least 1 (argparse names the option in its one-line error, exit 2)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def add_json_out(ap: argparse.ArgumentParser, default: Path | None = None) -> None:
    """Give a benchmark's parser the ``--json-out FILE`` option every benchmark takes:
    the file :func:`save` writes (``default`` without the option; ``None``: no file)."""
    where = "" if default is None else f" (default {relative(default)})"
    ap.add_argument(
        "--json-out",
        type=Path,
        default=default,
        metavar="FILE",
        help=f"write every printed figure and the run's provenance as JSON{where}",
    )


def save(
    path: str | Path | None,
    name: str,
    prov: Mapping[str, Any],
    figures: Mapping[str, Any],
) -> Path | None:
    """Write the result ``{"benchmark": name, "provenance": prov, **figures}`` of one run
    to ``path`` (:func:`write_result`) and print ``wrote PATH``; nothing when ``path`` is
    ``None`` (no ``--json-out``).  Returns the path written."""
    if path is None:
        return None
    out = write_result(path, {"benchmark": name, "provenance": prov, **figures})
    print(f"wrote {out}", flush=True)
    return out


def status_counts(solves: Iterable[Any]) -> dict[str, int]:
    """How many of ``solves`` (anything with a ``status``: solver results, evaluation
    records, atlas points) ended with each status, in order of first appearance."""
    return dict(Counter(str(x.status) for x in solves))


def read_result(path: str | Path) -> dict[str, Any]:
    """A result file's payload; :class:`FileNotFoundError` or :class:`ValueError` (one
    line naming the file) when it is absent or not a JSON object."""
    path = Path(path)
    where = relative(path)
    if not path.is_file():
        raise FileNotFoundError(f"{where}: no such result file")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{where}: not JSON ({e.msg}, line {e.lineno})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{where}: not a JSON object")
    return data


def markers(name: str) -> tuple[str, str]:
    """The begin and end markers of the block ``name`` (HTML comments)."""
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def block_names(page: str) -> list[str]:
    """The names of the blocks a page marks, in order."""
    return re.findall(r"<!-- ([\w.-]+):begin -->", page)


def replace_block(page: str, name: str, block: str, where: str = "page") -> str:
    """``page`` with the text between the markers of ``name`` replaced by ``block``.

    Raises :class:`BlockError` (``"<where>: no <!-- name:begin --> ... <!-- name:end -->
    block"``) when the page lacks either marker or has them out of order or twice.
    """
    begin, end = markers(name)
    a, b = page.find(begin), page.find(end)
    if a < 0 or b < a:
        raise BlockError(f"{where}: no {begin} ... {end} block")
    if page.count(begin) > 1 or page.count(end) > 1:
        raise BlockError(f"{where}: more than one {begin} ... {end} block")
    return page[: a + len(begin)] + "\n" + block + "\n" + page[b:]


@dataclass(frozen=True)
class Block:
    """A generated block: its marker ``name``, the ``page`` it sits in, the result file
    ``source`` it is rendered from, and ``render(result, source)`` giving its text
    (``source`` as the page should name it, relative to the repository root)."""

    name: str
    page: Path
    source: Path
    render: Callable[[dict[str, Any], str], str]

    def text(self) -> str:
        """The rendered block (reads its result file); :class:`ValueError` naming the file
        when it lacks a figure the block needs."""
        source = relative(self.source)
        try:
            return self.render(read_result(self.source), source)
        except KeyError as e:
            raise ValueError(f"{source}: no {e.args[0]!r} for the block {self.name}") from None


class Registry:
    """The generated blocks of the pages, registered one function each::

        blocks = Registry()

        @blocks.add("ocp-fatrop", "docs/results/benchmarks_ocp.md", FATROP_JSON)
        def ocp_fatrop(result, source):
            return header(result, source) + "\n\n" + fenced(fatrop_lines(result))

    Paths are relative to the repository root.
    """

    def __init__(self) -> None:
        self.blocks: list[Block] = []

    def add(
        self, name: str, page: str, source: str
    ) -> Callable[[Callable[[dict[str, Any], str], str]], Callable[[dict[str, Any], str], str]]:
        """Register the decorated ``render(result, source)`` as the block ``name``."""

        def register(
            fn: Callable[[dict[str, Any], str], str],
        ) -> Callable[[dict[str, Any], str], str]:
            if any(b.name == name for b in self.blocks):
                raise ValueError(f"block {name} registered twice")
            self.blocks.append(Block(name, ROOT / page, ROOT / source, fn))
            return fn

        return register

    def pages(self) -> dict[Path, list[Block]]:
        """The blocks of each page, in registration order."""
        out: dict[Path, list[Block]] = {}
        for b in self.blocks:
            out.setdefault(b.page, []).append(b)
        return out


def sync_page(path: Path, blocks: Sequence[Block], write: bool) -> list[str]:
    """Render ``blocks`` into the page ``path``: rewrite it (``write``) or compare.

    Returns the names of the blocks whose text on the page differs from their rendering
    (empty when the page is current; after a write, what was rewritten).  Raises
    :class:`BlockError` for missing markers or a marked block no renderer knows,
    :class:`FileNotFoundError` or :class:`ValueError` for a missing or broken result file.
    """
    where = relative(path)
    page = path.read_text()
    known = {b.name for b in blocks}
    unknown = [n for n in block_names(page) if n not in known]
    if unknown:
        raise BlockError(f"{where}: no renderer for the block(s) {', '.join(unknown)}")
    stale = []
    for b in blocks:
        new = replace_block(page, b.name, b.text(), where)
        if new != page:
            stale.append(b.name)
        page = new
    if write and stale:
        path.write_text(page)
    return stale


def relative(path: Path) -> str:
    """``path`` relative to the repository root when it is inside it."""
    try:
        return path.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


def header(result: Mapping[str, Any], source: str) -> str:
    """The first lines of a generated block: the command that wrote its result file and
    the provenance line of that run."""
    prov = result["provenance"]
    return (
        f"Rendered from `{source}`, written by `{prov['command']}`.\nRun: {provenance_line(prov)}."
    )


def fenced(lines: Iterable[str]) -> str:
    """Lines as a Markdown code block (trailing blanks stripped)."""
    return "```\n" + "\n".join(line.rstrip() for line in lines) + "\n```"
