"""JIT compilation of the per-point model with an on-disk cache of compiled objects.

CasADi's ``jit`` option compiles a Function to C with its "shell" compiler; the
derivative Functions the NLP asks for (lazily) are compiled only when they inherit the
options through ``der_options`` (``jit_options(derivatives=...)``). It recompiles in
every process, which for the landing model costs tens of seconds. Here the compiler
command is :mod:`ocp.solver.jit_compiler`, which hashes the generated C source together
with the compiler flags: a hit copies the cached object file, a miss runs ``gcc`` and
stores the object (one process at a time per object). The generated code of a Function
depends only on its expression, so the cache key is, in effect, a hash of the model.

:class:`JitFunctions` makes the compiled functions of one build: each is looked up in the
cache first (:func:`is_cached`, from the same generated source); the missing ones are
compiled side by side in the background (:class:`Compilation`, one ``gcc`` process each),
and meanwhile the build either waits for them or, with ``background``, uses the same
functions in CasADi's virtual machine (the same arithmetic: equal results, slower calls).

Cache folder: ``$LANDING_OPT_CACHE/jit`` or ``~/.cache/landing-opt/jit``.
"""

from __future__ import annotations

import atexit
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import casadi as ca

from ocp.solver import jit_compiler
from ocp.solver.jit_compiler import object_key, object_path

__all__ = [
    "jit_cache_dir",
    "jit_options",
    "compiler_available",
    "is_cached",
    "Compilation",
    "JitFunctions",
    "build_compiled",
    "pending_compilations",
]

#: What CasADi's shell compiler passes after the flags: ``-fPIC -c SOURCE -o OBJECT``.
_COMPILE_ARGS = ("-fPIC", "-c")


def jit_cache_dir() -> Path:
    """Folder of the compiled-object cache (created)."""
    base = os.environ.get("LANDING_OPT_CACHE")
    root = Path(base) if base else Path.home() / ".cache" / "landing-opt"
    path = root / "jit"
    path.mkdir(parents=True, exist_ok=True)
    return path


def compiler_available() -> bool:
    """Whether ``gcc`` is on the PATH (JIT needs it)."""
    return shutil.which("gcc") is not None


def _scratch_dir() -> str:
    path = Path(tempfile.gettempdir()) / f"landing-opt-jit-{os.getpid()}"
    path.mkdir(parents=True, exist_ok=True)
    return str(path)


def _compiler_command() -> list[str]:
    """The compiler command: this Python running :mod:`ocp.solver.jit_compiler` on the
    cache folder."""
    return [sys.executable, str(Path(jit_compiler.__file__)), "--cache", str(jit_cache_dir())]


#: The compiler flags of the compiled model when :data:`JIT_FLAGS_ENV` is not set.
DEFAULT_JIT_FLAGS = ("-O1",)

#: Environment variable with the compiler flags (space-separated) of the compiled model:
#: ``-O0`` compiles the large models several times faster and runs them slower (the test
#: suite, which compiles each model once, sets it).
JIT_FLAGS_ENV = "LANDING_OPT_JIT_FLAGS"


def jit_flags() -> tuple[str, ...]:
    """The compiler flags of the compiled model: ``$LANDING_OPT_JIT_FLAGS`` or ``-O1``."""
    flags = tuple(shlex.split(os.environ.get(JIT_FLAGS_ENV, "")))
    return flags or DEFAULT_JIT_FLAGS


def jit_options(flags: Sequence[str] | None = None, derivatives: int = 0) -> dict[str, Any]:
    """CasADi Function options: JIT with the caching compiler command (``flags``: the
    compiler flags, default :func:`jit_flags`).

    ``derivatives``: how many levels of derivative Functions (forward, reverse,
    Jacobian; a Hessian is a derivative of a derivative, level 2) are compiled too
    (CasADi's ``der_options``).  CasADi does not pass ``jit`` on to the derivative
    Functions it generates: without this they run in its SX virtual machine.

    Raises
    ------
    RuntimeError
        When no C compiler is available.
    """
    if not compiler_available():
        raise RuntimeError("JIT compilation requested but gcc is not on the PATH")
    flags = jit_flags() if flags is None else tuple(flags)
    opts: dict[str, Any] = {
        "jit": True,
        "compiler": "shell",
        "jit_cleanup": True,
        "jit_options": {
            "compiler": shlex.join(_compiler_command()),
            "linker": "gcc",
            "flags": list(flags),
            "verbose": False,
            # CasADi's own temporary sources and objects go to a private temp folder,
            # never to the user's working directory; the cache keeps only hashed objects.
            "directory": _scratch_dir(),
        },
    }
    if derivatives > 0:
        opts["der_options"] = jit_options(flags, derivatives - 1)
    return opts


def _levels(options: dict[str, Any]) -> int:
    """Levels of derivative Functions compiled by ``options`` (the ``der_options`` depth)."""
    n, o = 0, options.get("der_options")
    while isinstance(o, dict) and o.get("jit"):
        n, o = n + 1, o.get("der_options")
    return n


def _flags(options: dict[str, Any]) -> list[str]:
    return [str(f) for f in options.get("jit_options", {}).get("flags", [])]


def _source(fn: ca.Function, folder: str) -> Path:
    """Write the C source CasADi's JIT generates for ``fn`` into ``folder``."""
    gen = ca.CodeGenerator(f"{fn.name()}.c", {"prefix": "jit"})
    gen.add(fn)
    return Path(gen.generate(folder.rstrip("/") + "/"))


def _key(source: Path, flags: Sequence[str]) -> str:
    return object_key([*flags, *_COMPILE_ARGS, "-o"], source.read_bytes())


def is_cached(fn: ca.Function, flags: Sequence[str] | None = None) -> bool:
    """Whether the object CasADi's JIT would compile for ``fn`` with ``flags`` (default
    :func:`jit_flags`) is in the cache (``fn`` itself uncompiled: its generated code is
    the key)."""
    flags = jit_flags() if flags is None else flags
    with tempfile.TemporaryDirectory() as folder:
        return object_path(jit_cache_dir(), _key(_source(fn, folder), flags)).exists()


#: Compilations still running in this process (waited for at exit).
_RUNNING: list[Compilation] = []


class Compilation:
    """The objects of ``functions`` (uncompiled Functions) compiled into the cache side by
    side, one ``gcc`` process each (those already cached are skipped), in the background.

    Parameters
    ----------
    functions
        The Functions, and the compiler flags of each.
    """

    def __init__(self, functions: Sequence[tuple[ca.Function, Sequence[str]]]) -> None:
        self._folder = tempfile.mkdtemp(prefix="landing-opt-jit-")
        self.names: list[str] = []
        self._procs: list[subprocess.Popen] = []
        self.started = time.perf_counter()
        cache = jit_cache_dir()
        for fn, flags in functions:
            src = _source(fn, self._folder)
            if object_path(cache, _key(src, flags)).exists():
                continue
            args = [*flags, *_COMPILE_ARGS, str(src), "-o", str(src.with_suffix(".o"))]
            self._procs.append(
                subprocess.Popen(
                    [*_compiler_command(), *args],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
            self.names.append(fn.name())
        _RUNNING.append(self)

    def done(self) -> bool:
        """All compilations finished (successfully or not)."""
        finished = all(p.poll() is not None for p in self._procs)
        if finished:
            self._cleanup()
        return finished

    def wait(self) -> None:
        """Wait for every compilation."""
        for p in self._procs:
            p.wait()
        self._cleanup()

    def _cleanup(self) -> None:
        if self in _RUNNING:
            _RUNNING.remove(self)
            shutil.rmtree(self._folder, ignore_errors=True)


def pending_compilations() -> list[Compilation]:
    """The compilations of this process still running."""
    return [c for c in _RUNNING if not c.done()]


@atexit.register
def _finish() -> None:
    """Let the compilations of an exiting process finish, so that the next process finds
    the objects (and no compiler outlives its caller)."""
    for c in list(_RUNNING):
        c.wait()


class JitFunctions:
    """The Functions of one build that its options compile.

    :meth:`function` makes each one compiled when its object is cached; the missing ones
    are made uncompiled and collected, and :meth:`start` compiles them side by side into
    the cache.  With ``background`` the build keeps the uncompiled Functions (CasADi's
    virtual machine) while they compile; without it :meth:`start` waits and the caller
    builds again (every object then a hit).

    Parameters
    ----------
    background
        Keep the uncompiled Functions while the missing objects compile.
    """

    def __init__(self, background: bool = False) -> None:
        self.background = bool(background)
        self.missing: list[tuple[ca.Function, Sequence[str]]] = []

    def function(
        self,
        name: str,
        inputs: Sequence[Any],
        outputs: Sequence[Any],
        *args: Any,
    ) -> ca.Function:
        """``casadi.Function(name, inputs, outputs, [name_in, name_out,] options)``; with
        JIT options uncompiled when its object (or that of its first reverse derivative,
        when the options compile derivatives) is not cached."""
        *names, options = args if args else ({},)
        opts = dict(options or {})
        if not opts.get("jit"):
            return ca.Function(name, list(inputs), list(outputs), *names, opts)
        plain = ca.Function(name, list(inputs), list(outputs), *names)
        wanted = [(plain, _flags(opts))]
        if _levels(opts) > 0:  # the gradient's reverse sweep, asked for at the NLP build
            wanted.append((plain.reverse(1), _flags(opts["der_options"])))
        missing = [(f, fl) for f, fl in wanted if not is_cached(f, fl)]
        if not missing:
            return ca.Function(name, list(inputs), list(outputs), *names, opts)
        self.missing.extend(missing)
        return plain

    def start(self) -> Compilation | None:
        """Compile the missing objects (``None``: none missing); without ``background``
        wait for them."""
        if not self.missing:
            return None
        job = Compilation(self.missing)
        if not self.background:
            job.wait()
        return job


def build_compiled(
    build: Callable[[JitFunctions], Any], background: bool
) -> tuple[Any, Compilation | None]:
    """``build(functions)`` with its compiled Functions: built once when every object is
    cached; else built uncompiled while the missing objects compile side by side, then
    (without ``background``) once more compiled.  Returns the build and the compilation
    still running (``None`` when the build is compiled)."""
    maker = JitFunctions(background)
    out = build(maker)
    job = maker.start()
    if job is None:
        return out, None
    if background:
        return out, job
    return build(JitFunctions(False)), None
