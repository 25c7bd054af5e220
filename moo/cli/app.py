"""The ``landing-opt`` parser, built from the subcommand modules, and the dispatch.

Every subcommand accepts an optional scenario TOML (the built-in default otherwise) and
``--json``, which prints one JSON object on the last line of stdout for scripting.
Configuration errors are printed as one line naming the key, value and allowed range,
with exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``landing-opt`` (also used to document the CLI)."""
    p = argparse.ArgumentParser(
        prog="landing-opt",
        description="Multiobjective trajectory optimization of landing approaches "
        "through microbursts.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    for register in dict.fromkeys(_EXTENSIONS):
        register(sub, add_common)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``landing-opt`` console script."""
    args = build_parser().parse_args(argv)
    from ocp.config import ConfigError  # lazy: ``import ocp`` loads CasADi (see moo.cli)

    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        return fail("landing-opt: configuration error", exc)
    except OSError as exc:  # a path that cannot be read or written: one line, no traceback
        return fail("landing-opt: error", exc)
    except KeyboardInterrupt:
        print("landing-opt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
