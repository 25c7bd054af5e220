"""The ``landing-opt`` parser, built from the subcommand modules, and the dispatch.

Every subcommand accepts an optional scenario TOML (the built-in default otherwise) and
``--json``, which prints one JSON object on the last line of stdout for scripting.
Configuration errors are printed as one line naming the key, value and allowed range,
with exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

from moo.cli import aero, atlas, benchmark, guidance, runs, simulate, solve, validate, wind
from moo.cli.common import Register, add_common, fail

__all__ = ["main", "build_parser"]

#: ``register(subparsers, common)`` of each group of subcommands, in ``--help`` order
#: (tests may replace the list).
_EXTENSIONS: list[Register] = [
    simulate.register,
    solve.register,
    wind.register,
    aero.register,
    benchmark.register,
    validate.register,
    guidance.register,
    atlas.register,
    runs.register,
]


def _first_missing(path: str | None) -> Path | None:
    """The outermost missing folder on the way to ``path`` (``path`` itself when only it
    is missing), ``None`` when ``path`` is unset or exists: what this invocation creates."""
    if not path:
        return None
    p = Path(path).absolute()
    if p.exists():
        return None
    while not p.parent.exists():
        p = p.parent
    return p


def _remove(path: Path | None) -> None:
    """Delete what this invocation created at ``path`` (a folder tree or a file)."""
    if path is None or not path.exists():
        return
    if path.is_dir():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _version() -> str:
    """The installed distribution's version (``unknown`` when run from an uninstalled tree)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("landing-opt")
    except PackageNotFoundError:
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``landing-opt`` (also used to document the CLI)."""
    p = argparse.ArgumentParser(
        prog="landing-opt",
        description="Multiobjective trajectory optimization of landing approaches "
        "through microbursts.",
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    for register in dict.fromkeys(_EXTENSIONS):
        register(sub, add_common)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``landing-opt`` console script."""
    args = build_parser().parse_args(argv)
    from ocp.config import ConfigError  # lazy: ``import ocp`` loads CasADi (see moo.cli)

    created = _first_missing(getattr(args, "out", None) or getattr(args, "output", None))
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        _remove(created)  # a refused run leaves nothing behind
        return fail("landing-opt: configuration error", exc)
    except OSError as exc:  # a path that cannot be read or written: one line, no traceback
        return fail("landing-opt: error", exc)
    except KeyboardInterrupt:
        print("landing-opt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
