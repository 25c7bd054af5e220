"""The compiler command of the JIT cache (``ocp.solver.jit_cache``): a content-addressed
cache of object files in front of ``gcc``.

CasADi's "shell" JIT compiler runs ``<command> FLAGS -fPIC -c SOURCE -o OBJECT``.  This
script hashes the arguments (all but the source and object paths) with the source text
(:func:`object_key`): a hit copies the cached object ``<cache>/<key>.o``, a miss runs
``gcc`` and stores the object.  One process compiles a given object at a time (a lock file
beside it): a second process asking for the same object waits for the first and copies
its result, so workers started together never compile the same code twice.

Run as a script, with ``--cache DIR`` before the compiler arguments; it imports nothing
but the standard library, so that each call starts fast.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

__all__ = ["object_key", "object_path", "main"]


def object_key(args: list[str], source: bytes) -> str:
    """The cache key of compiling ``source`` with the compiler arguments ``args`` (the
    source and output paths left out), hex."""
    h = hashlib.sha256()
    h.update(" ".join(args).encode())
    h.update(source)
    return h.hexdigest()


def object_path(cache: str | Path, key: str) -> Path:
    """The cached object file of ``key`` in the folder ``cache``."""
    return Path(cache) / f"{key}.o"


def _locked(lock_path: Path):  # noqa: ANN202 - a file object or None
    """An exclusive lock on ``lock_path`` (held until the returned file is closed;
    ``None`` where the platform has no ``fcntl``)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return None
    fh = open(lock_path, "a")  # noqa: SIM115 - closed by the caller
    fcntl.flock(fh, fcntl.LOCK_EX)
    return fh


def main(argv: list[str]) -> int:
    """``--cache DIR`` then the compiler arguments; the exit status of the compilation."""
    if len(argv) < 2 or argv[0] != "--cache":
        print("usage: --cache DIR then the compiler arguments", file=sys.stderr)
        return 2
    cache, args = argv[1], argv[2:]
    src = next((a for a in args if a.endswith((".c", ".cpp"))), None)
    out = args[args.index("-o") + 1] if "-o" in args else None
    if src is None or out is None or "-c" not in args:
        return subprocess.call(["gcc", *args])
    with open(src, "rb") as fh:
        key = object_key([a for a in args if a not in (src, out)], fh.read())
    obj = object_path(cache, key)
    lock = _locked(obj.with_suffix(".lock")) if not obj.exists() else None
    try:
        if not obj.exists():
            tmp = obj.with_suffix(f".{os.getpid()}.tmp")
            rc = subprocess.call(["gcc", *[str(tmp) if a == out else a for a in args]])
            if rc != 0:
                return rc
            os.replace(tmp, obj)
    finally:
        if lock is not None:
            # a process waiting on the lock finds the object once it holds it
            Path(lock.name).unlink(missing_ok=True)
            lock.close()
    shutil.copyfile(obj, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
