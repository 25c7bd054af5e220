"""The architecture holds: rooms import only downwards, no import cycles (not even through
imports made for annotations only), imports at the top of each module (but the documented
lazy entry points), modules of at most 600 lines, and the diagram of docs/reference/architecture.md
draws exactly the arrows between rooms that the code has.

The rules are those of docs/reference/architecture.md; each test names the offending module
and line, or the missing or extra arrow.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("surrogate", "ocp", "moo")
MAX_LINES = 600
DIAGRAM = ROOT / "docs" / "reference" / "architecture.md"

# Rooms, bottom to top.  A room may import its own modules and the rooms listed for it
# ("ocp" allows every room of ocp/).
ALLOWED: dict[str, set[str]] = {
    "surrogate": set(),
    "ocp.config": set(),
    "ocp.model": {"ocp.config"},
    "ocp.solver": {"ocp.config"},
    "ocp.jsbsim": {"ocp.config", "ocp.model"},
    "ocp.aero": {"ocp.config", "ocp.model", "ocp.jsbsim", "surrogate"},
    "ocp.scenario": {"ocp.config", "ocp.model", "ocp.aero", "ocp.jsbsim"},
    "ocp.plots": {"ocp.model"},
    "ocp.landing": {
        "ocp.config",
        "ocp.model",
        "ocp.solver",
        "ocp.scenario",
        "ocp.plots",
    },
    "ocp.population": {"ocp.model", "ocp.solver", "ocp.landing"},
    "ocp.validate": {"ocp.config", "ocp.model", "ocp.jsbsim"},
    "ocp.guidance": {
        "ocp.config",
        "ocp.model",
        "ocp.solver",
        "ocp.jsbsim",
        "ocp.validate",
        "ocp.landing",
        "ocp.scenario",
    },
    "ocp.examples": {"ocp.model", "ocp.solver"},
    # moo's inner layers.  The work-unit runtime (with its executors and logs) knows no
    # study, evaluator or model; the metrics work on plain arrays.
    "moo.runtime": set(),
    "moo.metrics": {"surrogate"},
    "moo.evaluations": {"moo.runtime", "moo.metrics", "ocp"},
    "moo.methods": {"moo.evaluations", "moo.metrics", "moo.runtime", "ocp", "surrogate"},
    "moo.figures": {"moo.methods", "moo.evaluations", "moo.metrics", "ocp"},
    "moo.studies": {
        "moo.figures",
        "moo.methods",
        "moo.evaluations",
        "moo.metrics",
        "moo.runtime",
        "ocp",
    },
    "moo.docs": {"moo.studies", "moo.methods", "moo.evaluations", "ocp"},
    "moo.cli": {"moo.studies", "moo.evaluations", "ocp"},
}
# The package entry points re-export names of their rooms.
ENTRY_POINTS = ("ocp", "surrogate", "moo")

# Function-level imports of project modules allowed (documented in docs/reference/architecture.md):
# the command line imports a study only when its subcommand runs, so `landing-opt --help`
# and argument errors stay fast (no CasADi, pymoo or matplotlib import).
LAZY_ALLOWED_PREFIXES = ("moo.cli.",)


@dataclass(frozen=True)
class Import:
    """One import of a project module by another: where, and how it is made."""

    importer: str
    imported: str
    line: int
    top_level: bool
    typing_only: bool = False


def _module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _resolve(name: str, modules: Mapping[str, Path]) -> str | None:
    """The project module ``name`` refers to (a name inside a module resolves to it)."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def _imports(name: str, path: Path, modules: Mapping[str, Path]) -> list[Import]:
    """Every import of a project module in ``path``: at the top, in a function, or under
    ``if TYPE_CHECKING:`` (an import for annotations is an import: it counts for the
    layers and the cycles)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    top = {id(n) for n in tree.body}
    typing_only: set[int] = set()
    for n in tree.body:  # try and if blocks at module level count as top
        if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test):
            typing_only.update(id(c) for c in ast.walk(n))
        if isinstance(n, ast.If | ast.Try):
            top.update(id(c) for c in ast.walk(n))
    out = []
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [f"{mod}.{a.name}" for a in node.names] or [mod]
        for t in targets:
            resolved = _resolve(t, modules)
            if resolved is not None and resolved != name:
                out.append(
                    Import(name, resolved, node.lineno, id(node) in top, id(node) in typing_only)
                )
    return out


@pytest.fixture(scope="module")
def graph() -> list[Import]:
    modules = _modules()
    return [i for name, path in modules.items() for i in _imports(name, path, modules)]


def _room(module: str) -> str:
    best = ""
    for room in ALLOWED:
        if (module == room or module.startswith(room + ".")) and len(room) > len(best):
            best = room
    return best or module.split(".")[0]


def _allowed(importer: str, imported: str) -> bool:
    src, dst = _room(importer), _room(imported)
    if src == dst or importer in ENTRY_POINTS:
        return True
    return any(dst == r or dst.startswith(r + ".") for r in ALLOWED.get(src, set()))


def _cycles(edges: Mapping[str, Iterable[str]]) -> list[str]:
    """Every cycle a depth-first walk of ``edges`` meets, as ``a -> b -> a``."""
    cycles = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(edges.get(m, ())):
            if state.get(n) == 1:
                cycles.append(" -> ".join(stack[stack.index(n) :] + [n]))
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m)
    return cycles


def _module_edges(graph: Iterable[Import]) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for i in graph:
        # A package's __init__ re-exporting its own modules is not a cycle of modules.
        if i.imported.startswith(i.importer + "."):
            continue
        edges.setdefault(i.importer, set()).add(i.imported)
    return edges


def room_arrows(graph: Iterable[Import]) -> set[tuple[str, str]]:
    """The arrows between rooms the code has: ``(importer's room, imported room)`` for every
    import across rooms, lazy and annotation-only ones included; the package entry points
    (``ocp/__init__.py``, ...) re-export and draw none."""
    return {
        (_room(i.importer), _room(i.imported))
        for i in graph
        if i.importer not in ENTRY_POINTS and _room(i.importer) != _room(i.imported)
    }


_NODE = re.compile(r'(?:^|\s|&|>)(\w+)\["([^"]*)"\]')
_SUBGRAPH = re.compile(r"^\s*subgraph\s+(\w+)")


def _node_room(label: str) -> str:
    """The room a diagram node stands for, from the path its label starts with
    (``moo/cli/<br/>...`` is ``moo.cli``, ``ocp/config.py<br/>...`` is ``ocp.config``)."""
    path = re.split(r"<br/>|\s", label, maxsplit=1)[0]
    return path.strip("/").removesuffix(".py").replace("/", ".")


def diagram_arrows(text: str) -> set[tuple[str, str]]:
    """The arrows between rooms of the first mermaid block of ``text``: chains
    ``a --> b --> c`` and fans ``a --> b & c`` between named nodes."""
    block = re.search(r"```mermaid\n(.*?)```", text, re.S)
    assert block is not None, "no mermaid block"
    lines = block.group(1).splitlines()
    containers = {m.group(1) for line in lines if (m := _SUBGRAPH.match(line))}
    rooms = {
        m.group(1): _node_room(m.group(2))
        for line in lines
        for m in _NODE.finditer(line)
        if m.group(1) not in containers
    }
    arrows: set[tuple[str, str]] = set()
    for line in lines:
        if "-->" not in line:
            continue
        stages = [
            [_NODE.sub(r"\1", " " + n).strip() for n in s.split("&")] for s in line.split("-->")
        ]
        for left, right in zip(stages, stages[1:], strict=False):
            for a in left:
                for b in right:
                    for node in (a, b):
                        assert node in rooms, f"arrow from or to an unnamed node {node!r}: {line}"
                    arrows.add((rooms[a], rooms[b]))
    return arrows


def arrow_differences(drawn: set[tuple[str, str]], graph: Iterable[Import]) -> list[str]:
    """What the diagram lacks (an arrow the code has, with one import that makes it) and
    what it draws in excess (an arrow no import makes)."""
    made: dict[tuple[str, str], Import] = {}
    for i in sorted(graph, key=lambda i: (i.importer, i.line)):
        made.setdefault((_room(i.importer), _room(i.imported)), i)
    code = room_arrows(graph)
    out = []
    for a, b in sorted(code - drawn):
        i = made[a, b]
        out.append(f"missing arrow {a} --> {b} ({i.importer} line {i.line} imports {i.imported})")
    for a, b in sorted(drawn - code):
        out.append(f"extra arrow {a} --> {b} (no module of {a} imports {b})")
    return out


def test_layers_import_only_downwards(graph: list[Import]) -> None:
    bad = [
        f"{i.importer} (line {i.line}) imports {i.imported}"
        for i in graph
        if not _allowed(i.importer, i.imported)
    ]
    assert not bad, "imports against the layering of docs/reference/architecture.md:\n" + "\n".join(
        bad
    )


def test_no_import_cycles(graph: list[Import]) -> None:
    """No cycle of modules, counting the imports under ``if TYPE_CHECKING:``."""
    cycles = _cycles(_module_edges(graph))
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_rooms_form_no_cycle(graph: list[Import]) -> None:
    edges: dict[str, set[str]] = {}
    for a, b in room_arrows(graph):
        edges.setdefault(a, set()).add(b)
    cycles = _cycles(edges)
    assert not cycles, "cycles of rooms:\n" + "\n".join(cycles)


def test_project_imports_at_the_top(graph: list[Import]) -> None:
    lazy = [
        f"{i.importer} (line {i.line}) imports {i.imported} inside a function"
        for i in graph
        if not i.top_level and not i.importer.startswith(LAZY_ALLOWED_PREFIXES)
    ]
    assert not lazy, "\n".join(lazy)


def test_modules_are_small() -> None:
    long = [
        f"{name}: {n} lines"
        for name, path in _modules().items()
        if (n := len(path.read_text().splitlines())) > MAX_LINES
    ]
    assert not long, f"modules over {MAX_LINES} lines:\n" + "\n".join(long)


def test_every_module_is_in_a_room() -> None:
    """Each module belongs to a room of ALLOWED (a new folder gets its row first)."""
    homeless = [m for m in _modules() if m not in ENTRY_POINTS and _room(m) not in ALLOWED]
    assert not homeless, "modules in no room of ALLOWED:\n" + "\n".join(homeless)


def test_diagram_draws_the_room_graph(graph: list[Import]) -> None:
    """docs/reference/architecture.md's diagram has exactly the arrows between rooms of the code."""
    diff = arrow_differences(diagram_arrows(DIAGRAM.read_text()), graph)
    assert not diff, (
        "docs/reference/architecture.md's diagram and the imports differ:\n" + "\n".join(diff)
    )


def test_rules_catch_a_violation() -> None:
    """The checks can fail: upward imports are refused, downward ones allowed."""
    assert not _allowed("ocp.model.dynamics", "ocp.landing.problem")
    assert not _allowed("ocp.solver.nlp", "ocp.model.aircraft")
    assert not _allowed("surrogate.kriging", "ocp.config")
    assert not _allowed("ocp.landing.recipe", "moo.evaluations.problems")
    assert not _allowed("ocp.landing.problem", "ocp.population.simulator")
    assert not _allowed("ocp.model.aircraft", "ocp.aero.base")
    assert _allowed("ocp.landing.recipe", "ocp.model.trim")
    assert _allowed("moo.cli.app", "moo.studies.solve")
    assert not _allowed("moo.runtime.executors", "moo.evaluations.evaluators")
    assert not _allowed("moo.runtime.spec", "ocp.config")
    assert not _allowed("moo.runtime.store", "moo.evaluations.run_store")
    assert not _allowed("moo.methods.nsga2", "moo.studies.session")
    assert not _allowed("moo.metrics.fronts", "moo.methods.registry")
    assert not _allowed("moo.evaluations.tasks", "moo.methods.registry")
    assert not _allowed("moo.figures.runs", "moo.studies.runs")
    assert _allowed("moo.studies.atlas", "moo.runtime.store")


def test_an_annotation_only_import_closes_a_cycle(tmp_path: Path) -> None:
    """An import under ``if TYPE_CHECKING:`` is an import: a cycle through it is found."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "a.py").write_text("from pkg.b import B\n")
    (pkg / "b.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.a import A\nB = 1\n"
    )
    modules = {_module_name(p, tmp_path): p for p in sorted(pkg.glob("*.py"))}
    found = [i for name, path in modules.items() for i in _imports(name, path, modules)]
    typing = [i for i in found if i.typing_only]
    assert [(i.importer, i.imported, i.top_level) for i in typing] == [("pkg.b", "pkg.a", True)]
    assert _cycles(_module_edges(found)) == ["pkg.a -> pkg.b -> pkg.a"]


def test_the_diagram_check_names_missing_and_extra_arrows() -> None:
    text = (
        "```mermaid\nflowchart TD\n"
        '    subgraph moo["moo/ — application"]\n'
        '        cli["moo/cli/<br/>app"]\n'
        '        studies["moo/studies/<br/>solve"]\n'
        "    end\n"
        '    model["ocp/model/<br/>dynamics"]\n'
        '    config["ocp/config.py<br/>tunables"]\n'
        "    cli --> studies & model\n"
        "    studies --> config\n"
        "```\n"
    )
    drawn = diagram_arrows(text)
    assert drawn == {
        ("moo.cli", "moo.studies"),
        ("moo.cli", "ocp.model"),
        ("moo.studies", "ocp.config"),
    }
    graph = [
        Import("moo.cli.app", "moo.studies.solve", 3, False),
        Import("moo.studies.solve", "ocp.config", 5, True),
        Import("moo.studies.solve", "ocp.model.trim", 6, True, True),
    ]
    assert arrow_differences(drawn, graph) == [
        "missing arrow moo.studies --> ocp.model (moo.studies.solve line 6 imports ocp.model.trim)",
        "extra arrow moo.cli --> ocp.model (no module of moo.cli imports ocp.model)",
    ]


def test_a_worker_imports_no_figure_or_fitting_library() -> None:
    """A pool or Dask worker imports the evaluators' module before its first task; it
    evaluates fitted models and solves NLPs, so Matplotlib, ``scipy.stats`` and
    ``scipy.interpolate`` (about 1.2 s of imports together) stay out of it: they are
    imported where a figure is drawn, a sample drawn or a table source built."""
    import subprocess
    import sys

    heavy = ("matplotlib", "scipy.stats", "scipy.interpolate")
    code = (
        "import sys, moo.evaluations.evaluators\n"
        f"print(' '.join(m for m in {heavy!r} if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "", f"a worker imports {out.stdout.strip()}"
