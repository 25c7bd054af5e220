"""JIT compilation of the per-point model with an on-disk cache of compiled objects.

CasADi's ``jit`` option compiles a Function to C with its "shell" compiler; the
derivative Functions the NLP asks for (lazily) are compiled only when they inherit the
options through ``der_options`` (``jit_options(derivatives=...)``). It recompiles in
every process, which for the landing model costs tens of seconds. Here the compiler
command is a small wrapper (written next to the cache) that hashes the generated C
source together with the compiler flags: a hit copies the cached object file, a miss
runs ``gcc`` and stores the object. The generated code of a Function depends only on its
expression, so the cache key is, in effect, a hash of the model.

Cache folder: ``$LANDING_OPT_CACHE/jit`` or ``~/.cache/landing-opt/jit``.
"""

from __future__ import annotations

import os
import shlex
import shutil
import sys
from pathlib import Path
from typing import Any

__all__ = ["jit_cache_dir", "jit_options", "compiler_available"]

_WRAPPER = r'''#!/usr/bin/env python3
"""landing-opt JIT compiler wrapper: content-addressed cache of object files."""
import hashlib, os, shutil, subprocess, sys
cache = os.path.dirname(os.path.abspath(__file__))
args = sys.argv[1:]
src = next((a for a in args if a.endswith((".c", ".cpp"))), None)
out = args[args.index("-o") + 1] if "-o" in args else None
if src is None or out is None or "-c" not in args:
    sys.exit(subprocess.call(["gcc", *args]))
h = hashlib.sha256()
h.update(" ".join(a for a in args if a not in (src, out)).encode())
with open(src, "rb") as fh:
    h.update(fh.read())
obj = os.path.join(cache, h.hexdigest() + ".o")
if not os.path.exists(obj):
    tmp = obj + f".{os.getpid()}.tmp"
    rc = subprocess.call(["gcc", *[tmp if a == out else a for a in args]])
    if rc != 0:
        sys.exit(rc)
    os.replace(tmp, obj)
shutil.copyfile(obj, out)
'''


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
    import tempfile

    path = Path(tempfile.gettempdir()) / f"landing-opt-jit-{os.getpid()}"
    path.mkdir(parents=True, exist_ok=True)
    return str(path)


def _wrapper() -> Path:
    path = jit_cache_dir() / "cc_cache.py"
    if not path.exists() or path.read_text() != _WRAPPER:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(_WRAPPER)
        os.replace(tmp, path)
    return path


def jit_options(flags: tuple[str, ...] = ("-O1",), derivatives: int = 0) -> dict[str, Any]:
    """CasADi Function options: JIT with the caching compiler wrapper.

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
    cmd = f"{shlex.quote(sys.executable)} {shlex.quote(str(_wrapper()))}"
    opts: dict[str, Any] = {
        "jit": True,
        "compiler": "shell",
        "jit_cleanup": True,
        "jit_options": {
            "compiler": cmd,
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
