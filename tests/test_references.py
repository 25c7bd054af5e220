"""Every module, object, file and command the project's text names exists.

Modules move between packages; a document or docstring that still names the old place
sends its reader nowhere.  This test collects, from README.md, docs/**/*.md,
benchmarks/README.md, the benchmark scripts and the docstrings and comments of the
packages:

* dotted names of project modules and objects (``ocp.landing.ruler``,
  ``:func:`ocp.model.trim.trim_glide```, ``moo.methods.registry.METHOD_REGISTRY``),
  resolved by :func:`importlib.util.find_spec` and, for the objects, ``getattr`` on the
  imported module;
* project file paths (``ocp/landing/ruler.py``, ``docs/guides/ocp.md``, ``benchmarks/x.py``);
* ``landing-opt COMMAND [SUBCOMMAND] --option`` invocations in code, checked against the
  real parser of :func:`moo.cli.app.build_parser` (never run);
* ``python -m MODULE`` and ``python benchmarks/SCRIPT.py`` lines;
* relative Markdown links and images (``[text](../figures/x.png)``), resolved against the
  folder of the page that holds them,

and fails listing every reference that does not resolve, as ``file:line: reference``.
Names of other packages (``casadi.``, ``numpy.``, ``pymoo.``) are not checked.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import io
import re
import tokenize
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("surrogate", "ocp", "moo")
#: Top folders whose files the text may name by path.
PATH_ROOTS = (*PACKAGES, "tests", "benchmarks", "docs")
#: File extensions: ``docs/guides/ocp.md`` is a file, not the attribute ``md`` of ``ocp``.
EXTENSIONS = frozenset(
    "py md toml json jsonl csv png svg html txt npz yaml yml cfg ini xml pdf".split()
)

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
DOTTED = re.compile(rf"(?<![\w./\\-])(?:{'|'.join(PACKAGES)})(?:\.{_NAME})+")
PATH = re.compile(rf"(?<![\w./~$-])(?:{'|'.join(PATH_ROOTS)})/[\w./-]*[\w/]")
#: A path with a placeholder or a wildcard names no one file.
PLACEHOLDER = re.compile(r"[*{}]|<(?!br/?>)|\.\.\.|/(?:X|NAME|name)\b")
PYTHON_M = re.compile(r"\bpython3?\s+-m\s+([\w.]+)")
PYTHON_SCRIPT = re.compile(r"\bpython3?\s+((?:[\w-]+/)*[\w-]+\.py)\b")
COMMAND = re.compile(r"(?:(?<=^)|(?<=[\s`'\"(]))landing-opt(?=\s)")
OPTION = re.compile(r"(?<![\w-])--[A-Za-z0-9][\w-]*")
FENCE = re.compile(r"^\s*(```|~~~)")
#: A Markdown link or image ``[text](target "title")``; group 1 is the target.
LINK = re.compile(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
#: A link target that is no file of the project: a URL, a mail address, an in-page anchor.
EXTERNAL = re.compile(r"^(?:[a-z][a-z0-9+.-]*:|#)", re.I)


@dataclass(frozen=True)
class Ref:
    """One reference: where it is, what it names and which package names the text binds
    to something else there (``ocp = LandingOCP(...)``)."""

    file: str
    line: int
    text: str
    bound: frozenset[str] = frozenset()

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.text}"


@dataclass(frozen=True)
class Chunk:
    """A piece of text of a file and the line it starts on.  ``kind``: ``prose`` (a
    Markdown file without its fenced blocks), ``block`` (a fenced block), ``span`` (an
    inline code span), ``comment`` (an HTML comment) or ``python`` (a docstring or
    comment)."""

    file: str
    line: int
    text: str
    kind: str
    bound: frozenset[str] = frozenset()


# -- the text --------------------------------------------------------------------------


def text_files(root: Path = ROOT) -> tuple[list[Path], list[Path]]:
    """(Markdown files, Python files) whose text is checked."""
    md = [root / "README.md", root / "benchmarks" / "README.md", *sorted(root.glob("docs/**/*.md"))]
    py = sorted((root / "benchmarks").glob("*.py"))
    for pkg in PACKAGES:
        py += sorted((root / pkg).rglob("*.py"))
    return [f for f in md if f.is_file()], py


def _md_bound(block: str) -> frozenset[str]:
    """Package names a code block assigns to (``ocp = ...``)."""
    names = re.findall(rf"^\s*({'|'.join(PACKAGES)})\s*(?::[^=]*)?=(?!=)", block, re.M)
    return frozenset(names)


def markdown_chunks(text: str, name: str) -> Iterator[Chunk]:
    """The prose (fenced blocks blanked, lines kept), each fenced block, each inline code
    span (which may wrap over lines) and each HTML comment of a Markdown text."""
    prose: list[str] = []
    block: list[str] = []
    start = 0
    for i, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            if start:
                code = "\n".join(block)
                yield Chunk(name, start, code, "block", _md_bound(code))
                start, block = 0, []
            else:
                start = i + 1
            prose.append("")
        elif start:
            block.append(line)
            prose.append("")
        else:
            prose.append(line)
    joined = "\n".join(prose)
    yield Chunk(name, 1, joined, "prose")
    for pattern, kind in ((r"(`+)(.+?)\1", "span"), (r"<!--()(.*?)-->", "comment")):
        for m in re.finditer(pattern, joined, re.S):
            yield Chunk(name, joined.count("\n", 0, m.start()) + 1, m.group(2), kind)


def _bound_names(node: ast.AST) -> set[str]:
    """Names a function binds (its arguments, its assignment targets) or, for a module,
    the targets of its top-level statements."""
    names: set[str] = set()
    if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
        a = node.args
        names |= {x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg) if x}
        body: list[ast.AST] = [node.body] if isinstance(node, ast.Lambda) else list(node.body)
    else:
        body = [s for s in getattr(node, "body", []) if not isinstance(s, ast.FunctionDef)]
    for stmt in body:
        for sub in ast.walk(stmt):
            if isinstance(sub, ast.Name) and isinstance(sub.ctx, ast.Store):
                names.add(sub.id)
    return names


def python_chunks(source: str, name: str) -> Iterator[Chunk]:
    """The docstrings (every string statement) and the comments of a Python file, each
    with the package names bound to something else where it stands."""
    tree = ast.parse(source)
    scopes = [(1, len(source.splitlines()) + 1, _bound_names(tree))]
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            scopes.append((node.lineno, node.end_lineno or node.lineno, _bound_names(node)))

    def bound(line: int) -> frozenset[str]:
        names = set().union(*(b for lo, hi, b in scopes if lo <= line <= hi))
        return frozenset(names & set(PACKAGES))

    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Expr)
            and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str)
        ):
            yield Chunk(name, node.lineno, node.value.value, "python", bound(node.lineno))
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            yield Chunk(name, tok.start[0], tok.string, "python", bound(tok.start[0]))


def chunks(root: Path = ROOT) -> list[Chunk]:
    """Every checked piece of text of the project."""
    md, py = text_files(root)
    out: list[Chunk] = []
    for f in md:
        out += markdown_chunks(f.read_text(), str(f.relative_to(root)))
    for f in py:
        out += python_chunks(f.read_text(), str(f.relative_to(root)))
    return out


def _find(chunk: Chunk, pattern: re.Pattern[str], group: int = 0) -> Iterator[Ref]:
    for m in pattern.finditer(chunk.text):
        line = chunk.line + chunk.text.count("\n", 0, m.start())
        yield Ref(chunk.file, line, m.group(group), chunk.bound)


#: The chunks that hold each piece of text once: prose, blocks and docstrings.
WHOLE = ("prose", "block", "python")


# -- dotted names and paths ------------------------------------------------------------


def dotted_refs(cs: Iterable[Chunk]) -> list[Ref]:
    """Dotted project names, without file names such as ``ocp.md``."""
    refs = []
    for c in cs:
        if c.kind in WHOLE:
            refs += [r for r in _find(c, DOTTED) if r.text.rsplit(".", 1)[-1] not in EXTENSIONS]
    return refs


def path_refs(cs: Iterable[Chunk]) -> list[Ref]:
    """Project file paths without placeholders."""
    refs = []
    for c in cs:
        if c.kind not in WHOLE:
            continue
        for m in PATH.finditer(c.text):
            if not (PLACEHOLDER.search(m.group(0)) or PLACEHOLDER.match(c.text, m.end())):
                line = c.line + c.text.count("\n", 0, m.start())
                refs.append(Ref(c.file, line, m.group(0)))
    return refs


@cache
def _spec(name: str) -> importlib.machinery.ModuleSpec | None:
    try:
        return importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None


def _is_package(name: str) -> bool:
    spec = _spec(name)
    return spec is not None and spec.submodule_search_locations is not None


def _has_attribute(obj: object, name: str) -> bool:
    """``obj.name`` exists, or is a field declared on a class (dataclass, annotations)."""
    if hasattr(obj, name):
        return True
    if isinstance(obj, type):
        return any(name in vars(k).get("__annotations__", {}) for k in obj.__mro__)
    return False


@cache
def resolves(name: str) -> bool:
    """``name`` is a project module, or an attribute chain on one."""
    parts = name.split(".")
    module = parts[0]
    if _spec(module) is None:
        return False
    i = 1
    while i < len(parts) and _is_package(module) and _spec(f"{module}.{parts[i]}") is not None:
        module = f"{module}.{parts[i]}"
        i += 1
    obj: object = importlib.import_module(module) if i < len(parts) else None
    for part in parts[i:]:
        if not _has_attribute(obj, part):
            return False
        obj = getattr(obj, part, None)
    return True


@cache
def scenario_keys() -> frozenset[str]:
    """``table.key`` of every scenario key (``ocp.V_min`` is the ``[ocp]`` table's)."""
    from moo.docs.scenario_tables import schemas

    return frozenset(f"{t}.{k}" for t, keys in schemas().items() for k in keys)


def dotted_resolves(ref: Ref) -> bool:
    """A module or object, a scenario key, or ``ocp.solve`` where the text has bound
    ``ocp`` to an object of its own."""
    if resolves(ref.text) or ref.text in scenario_keys():
        return True
    root, _, rest = ref.text.partition(".")
    return root in ref.bound and "." not in rest


def path_exists(path: str, root: Path = ROOT) -> bool:
    return (root / path.rstrip("/")).exists()


def link_refs(cs: Iterable[Chunk]) -> list[Ref]:
    """Relative link and image targets of the Markdown prose (inline code blanked), without
    their ``#anchor``."""
    refs = []
    for c in cs:
        if c.kind != "prose":
            continue
        text = re.sub(r"(`+).+?\1", lambda m: re.sub(r"[^\n]", " ", m.group(0)), c.text, flags=re.S)
        for r in _find(Chunk(c.file, c.line, text, c.kind), LINK, 1):
            if not EXTERNAL.match(r.text) and r.text.split("#", 1)[0]:
                refs.append(Ref(r.file, r.line, r.text.split("#", 1)[0]))
    return refs


def link_resolves(ref: Ref, root: Path = ROOT) -> bool:
    """A relative link resolves from the folder of its page to an existing file."""
    return ((root / ref.file).parent / ref.text).exists()


# -- commands --------------------------------------------------------------------------


def command_refs(cs: Iterable[Chunk]) -> list[Ref]:
    """``landing-opt ...`` invocations in Markdown code and HTML comments: up to the end of
    the code span or line (a ``\\``-continued line goes on), a closing quote, ``;``,
    ``&&``, ``>`` or ``#``."""
    refs = []
    for c in cs:
        if c.kind not in ("block", "span", "comment"):
            continue
        for m in COMMAND.finditer(c.text):
            rest = re.sub(r"\\\n", " ", c.text[m.end() :])
            rest = rest.replace("\n", " ") if c.kind == "span" else rest.split("\n", 1)[0]
            quote = c.text[m.start() - 1] if m.start() and c.text[m.start() - 1] in "'\"" else ""
            stops = [";", "&&", " > ", " #", *([quote] if quote else [])]
            for s in stops:
                rest = rest.split(s, 1)[0]
            line = c.line + c.text.count("\n", 0, m.start())
            refs.append(Ref(c.file, line, "landing-opt " + " ".join(rest.split())))
    return refs


def _subparsers(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _options(p: argparse.ArgumentParser) -> set[str]:
    return {s for a in p._actions for s in a.option_strings}


@cache
def parser() -> argparse.ArgumentParser:
    from moo.cli.app import build_parser

    return build_parser()


def _alternatives(word: str, choices: dict[str, argparse.ArgumentParser]) -> list[str] | None:
    """The (sub)command names a word stands for (``a/b``, ``a|b``; ``COMMAND`` or ``...``
    for any), or ``None`` when the word is no command name (a positional, a bracket)."""
    if word in ("...", "COMMAND", "SUBCOMMAND"):
        return list(choices)
    if re.fullmatch(r"[a-z][a-z-]*(?:[/|][a-z][a-z-]*)*", word):
        return re.split(r"[/|]", word)
    return None


def command_problems(invocation: str, top: argparse.ArgumentParser | None = None) -> list[str]:
    """What in ``landing-opt ...`` the parser does not know (empty when all is known)."""
    top = top or parser()
    words = re.sub(r"\s+/\s+", "/", invocation).split()[1:]
    level = [top]
    problems: list[str] = []
    for _ in range(2):  # a command, then a subcommand
        choices = {k: v for p in level for k, v in _subparsers(p).items()}
        if not choices or not words or words[0].startswith("-"):
            break
        names = _alternatives(words[0], choices)
        if names is None:
            if len(level) == 1 and level[0] is top:
                problems.append(f"no command in {invocation!r}")
            break
        unknown = [n for n in names if n not in choices]
        problems += [f"unknown command {n!r}" for n in unknown]
        level = [choices[n] for n in names if n in choices]
        words = words[1:]
        if unknown or not level:
            return problems
    for option in sorted(set(OPTION.findall(" ".join(words)))):
        if not all(option in _options(p) for p in level):
            problems.append(f"unknown option {option}")
    return problems


# -- python -m and scripts -------------------------------------------------------------


def python_refs(cs: Iterable[Chunk]) -> tuple[list[Ref], list[Ref]]:
    """(``python -m`` project modules, ``python path.py`` scripts)."""
    mods: list[Ref] = []
    scripts: list[Ref] = []
    for c in cs:
        if c.kind not in WHOLE:
            continue
        mods += [r for r in _find(c, PYTHON_M, 1) if r.text.split(".")[0] in PACKAGES]
        scripts += list(_find(c, PYTHON_SCRIPT, 1))
    return mods, scripts


def runnable(module: str) -> bool:
    """``python -m module`` runs something: a module with a main block, or a package with
    ``__main__``."""
    spec = _spec(module)
    if spec is None:
        return False
    if spec.submodule_search_locations is not None:
        return _spec(f"{module}.__main__") is not None
    return spec.origin is not None and "__main__" in Path(spec.origin).read_text()


# -- the checks ------------------------------------------------------------------------


def unresolved(cs: list[Chunk], root: Path = ROOT) -> list[str]:
    """``file:line: reference`` for every reference that does not resolve."""
    bad = [f"{r} (no such module or object)" for r in dotted_refs(cs) if not dotted_resolves(r)]
    bad += [f"{r} (no such file)" for r in path_refs(cs) if not path_exists(r.text, root)]
    for r in command_refs(cs):
        bad += [f"{r} ({p})" for p in command_problems(r.text)]
    mods, scripts = python_refs(cs)
    bad += [f"{r} (python -m: nothing to run)" for r in mods if not runnable(r.text)]
    bad += [f"{r} (no such script)" for r in scripts if not path_exists(r.text, root)]
    bad += [f"{r} (broken link)" for r in link_refs(cs) if not link_resolves(r, root)]
    return sorted(set(bad), key=lambda b: (b.split(":")[0], int(b.split(":")[1]), b))


def test_every_reference_resolves() -> None:
    cs = chunks()
    assert len(dotted_refs(cs)) > 100 and command_refs(cs)  # the collectors see the text
    bad = unresolved(cs)
    assert not bad, f"{len(bad)} references do not resolve:\n" + "\n".join(bad)


def test_made_up_references_are_caught() -> None:
    md = (
        "See `ocp.landing.nonexistent` and :func:`ocp.model.trim.no_such_trim`, the file\n"
        "`ocp/landing/nonexistent.py`, then run\n"
        "```\n"
        "landing-opt solve --no-such-option\n"
        "landing-opt aero nonexistent --json\n"
        "python -m moo.nonexistent\n"
        "python benchmarks/nonexistent.py\n"
        "landing-opt nonexistent --json\n"
        "```\n"
        "An error between `ocp.V_min` and `ocp.no_such_key`.\n"
        "A [missing page](nonexistent.md), [its anchor](nonexistent.md#part), "
        "![a figure](figures/none.png).\n"
    )
    py = '"""Uses :mod:`moo.nonexistent`."""\n# and ocp.model.trim.trim_glide.nothing\n'
    cs = [*markdown_chunks(md, "x.md"), *python_chunks(py, "x.py")]
    bad = "\n".join(unresolved(cs))
    for expected in (
        "x.md:1: ocp.landing.nonexistent",
        "x.md:1: ocp.model.trim.no_such_trim",
        "x.md:2: ocp/landing/nonexistent.py",
        "x.md:4: landing-opt solve --no-such-option (unknown option --no-such-option)",
        "x.md:5: landing-opt aero nonexistent --json (unknown command 'nonexistent')",
        "x.md:6: moo.nonexistent (python -m",
        "x.md:7: benchmarks/nonexistent.py (no such script)",
        "x.md:8: landing-opt nonexistent --json (unknown command 'nonexistent')",
        "x.md:10: ocp.no_such_key",
        "x.md:11: nonexistent.md (broken link)",
        "x.md:11: figures/none.png (broken link)",
        "x.py:1: moo.nonexistent",
        "x.py:2: ocp.model.trim.trim_glide.nothing",
    ):
        assert expected in bad, f"{expected!r} not reported in:\n{bad}"


def test_real_references_pass() -> None:
    md = (
        "`ocp.landing.ruler`, :mod:`moo.runtime.executors`, :func:`ocp.model.trim.trim_glide`,"
        "\n:class:`~ocp.guidance.nmpc.NMPC`, `moo.methods.registry.METHOD_REGISTRY`, "
        "`casadi.Function`, `docs/guides/ocp.md`, `ocp/landing/ruler.py`\n"
        "`landing-opt solve --out DIR --json`, `landing-opt aero build/validate/plot --json`,"
        " `landing-opt pareto / baseline / sweep [--pop N --seed S]`, `ocp.V_min`\n"
        "[the guide](docs/guides/ocp.md#formulation), [a site](https://example.org), "
        "`[not a link](nowhere.md)`\n"
        "```python\n"
        "ocp = LandingOCP(dyn, objective, options, HermiteSimpson(50))\n"
        "sol = ocp.solve(ocp.params(x0))\n"
        "```\n"
    )
    py = 'def refine(ocp: object) -> None:\n    """Re-solve ``ocp.params(...)``."""\n'
    assert unresolved([*markdown_chunks(md, "x.md"), *python_chunks(py, "x.py")]) == []
