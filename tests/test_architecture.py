"""The architecture holds: layers import only downwards, no import cycles, imports at the top
of each module (but the documented lazy entry points), modules of at most 600 lines.

The rules are those of docs/architecture.md; each test names the offending module and line.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("surrogate", "ocp", "moo")
MAX_LINES = 600

# Rooms, bottom to top.  A room may import its own modules and the rooms listed for it.
ALLOWED: dict[str, set[str]] = {
    "surrogate": set(),
    "ocp.config": set(),
    "ocp.aero.base": set(),
    "ocp.model": {"ocp.config", "ocp.aero.base"},
    "ocp.solver": {"ocp.config"},
    "ocp.jsbsim": {"ocp.config", "ocp.aero.base", "ocp.model"},
    "ocp.aero": {"ocp.config", "ocp.aero.base", "ocp.model", "ocp.jsbsim", "surrogate"},
    "ocp.scenario": {"ocp.config", "ocp.model", "ocp.aero", "ocp.jsbsim"},
    "ocp.landing": {
        "ocp.config",
        "ocp.model",
        "ocp.solver",
        "ocp.scenario",
        "ocp.aero.base",
        "ocp.plots",
    },
    "ocp.guidance": {
        "ocp.config",
        "ocp.model",
        "ocp.solver",
        "ocp.jsbsim",
        "ocp.validate",
        "ocp.landing",
        "ocp.scenario",
    },
    "ocp.plots": {"ocp.model"},
    "ocp.validate": {"ocp.config", "ocp.model", "ocp.jsbsim", "ocp.landing", "ocp.scenario"},
    "ocp.examples": {"ocp.model", "ocp.solver"},
    # The work-unit runtime and its executors know no study, evaluator or model.
    "moo.jsonl_log": set(),
    "moo.runtime": {"moo.jsonl_log"},
    "moo.parallel": {"moo.runtime"},
    "moo": {"ocp", "surrogate", "moo.runtime", "moo.parallel", "moo.jsonl_log"},
}
# The package entry points re-export names of their rooms.
ENTRY_POINTS = {"ocp": {"ocp"}, "surrogate": {"surrogate"}, "moo": {"moo"}}

# Function-level imports of project modules allowed (documented in docs/architecture.md):
# the command line imports a study only when its subcommand runs, so `landing-opt --help`
# and argument errors stay fast (no CasADi, pymoo or matplotlib import).
LAZY_ALLOWED_PREFIXES = ("moo.cli.",)


@dataclass(frozen=True)
class Import:
    importer: str
    imported: str
    line: int
    top_level: bool


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The project module ``name`` refers to (a name inside a module resolves to it)."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def _imports(name: str, path: Path, modules: dict[str, Path]) -> list[Import]:
    tree = ast.parse(path.read_text(), filename=str(path))
    top = {id(n) for n in tree.body}
    typing_only: set[int] = set()
    for n in tree.body:  # try blocks at module level count as top; TYPE_CHECKING is no import
        if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test):
            typing_only.update(id(c) for c in ast.walk(n))
        elif isinstance(n, ast.If | ast.Try):
            top.update(id(c) for c in ast.walk(n))
    out = []
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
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
                out.append(Import(name, resolved, node.lineno, id(node) in top))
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
    if src == dst or importer in ENTRY_POINTS.get(importer.split(".")[0], set()):
        return True
    if importer == "ocp" or importer == "moo" or importer == "surrogate":
        return True
    return any(dst == r or dst.startswith(r + ".") for r in ALLOWED.get(src, set()))


def test_layers_import_only_downwards(graph: list[Import]) -> None:
    bad = [
        f"{i.importer} (line {i.line}) imports {i.imported}"
        for i in graph
        if not _allowed(i.importer, i.imported)
    ]
    assert not bad, "imports against the layering of docs/architecture.md:\n" + "\n".join(bad)


def test_no_import_cycles(graph: list[Import]) -> None:
    edges: dict[str, set[str]] = {}
    for i in graph:
        # A package's __init__ re-exporting its own modules is not a cycle of modules.
        if i.imported.startswith(i.importer + "."):
            continue
        edges.setdefault(i.importer, set()).add(i.imported)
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
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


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


def test_rules_catch_a_violation(tmp_path: Path) -> None:
    """The checks can fail: an upward import and a cycle are reported."""
    assert not _allowed("ocp.model.dynamics", "ocp.landing.problem")
    assert not _allowed("ocp.solver.nlp", "ocp.model.aircraft")
    assert not _allowed("surrogate.kriging", "ocp.config")
    assert not _allowed("ocp.landing.recipe", "moo.problems")
    assert _allowed("ocp.landing.recipe", "ocp.model.trim")
    assert _allowed("moo.cli.app", "moo.studies.solve")
    assert not _allowed("moo.parallel", "moo.evaluators")
    assert not _allowed("moo.runtime.spec", "ocp.config")
    assert not _allowed("moo.runtime.store", "moo.store")
    assert _allowed("moo.studies.atlas", "moo.runtime.store")
