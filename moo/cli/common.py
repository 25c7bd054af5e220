"""Helpers shared by the ``landing-opt`` subcommand modules: the common options, JSON
printing, scenario loading and one-line error reports.

Only the standard library is imported here (see :mod:`moo.cli` on start-up time).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from ocp.scenario import Scenario

__all__ = [
    "Common",
    "Register",
    "SupportsJson",
    "add_common",
    "add_json_options",
    "human",
    "json_dict",
    "jsonable",
    "print_json",
    "load_scenario",
    "fail",
]

#: Adds the scenario positional, ``--json`` and ``-v`` to a subcommand's parser.
Common = Callable[[argparse.ArgumentParser], None]
#: ``register(subparsers, common)``: adds one group of subcommands to ``landing-opt``.
Register = Callable[[Any, Common], None]


class SupportsJson(Protocol):
    """A typed study result that knows its JSON object."""

    def to_json(self) -> dict[str, Any]: ...


def add_json_options(sp: argparse.ArgumentParser) -> None:
    """``--json`` (one JSON object on the last stdout line) and ``-v``."""
    sp.add_argument("--json", action="store_true", help="print one JSON object last")
    sp.add_argument("-v", "--verbose", action="store_true", help="human output with --json")


def add_common(sp: argparse.ArgumentParser) -> None:
    """The optional scenario TOML positional, then :func:`add_json_options`."""
    sp.add_argument("scenario", nargs="?", default=None, help="scenario TOML (default: built-in)")
    add_json_options(sp)


def human(args: argparse.Namespace) -> bool:
    """Whether to print the human lines: without ``--json``, or with ``-v``."""
    return not args.json or args.verbose


def jsonable(v: Any) -> Any:
    """``json.dumps`` fallback: NumPy scalars and arrays as Python values, else ``str``."""
    np = sys.modules.get("numpy")  # a NumPy value exists only if NumPy is imported
    if np is not None:
        if isinstance(v, np.generic):
            return v.item()
        if isinstance(v, np.ndarray):
            return v.tolist()
    return str(v)


def json_dict(obj: Mapping[str, Any] | SupportsJson) -> dict[str, Any]:
    """The JSON object of a study result: its ``to_json()``, or the mapping itself."""
    if isinstance(obj, Mapping):
        return dict(obj)
    return obj.to_json()


def print_json(obj: Any, default: Callable[[Any], Any] | None = jsonable) -> None:
    """Print ``obj`` as one JSON line (``default`` converts what JSON does not know)."""
    print(json.dumps(obj, default=default))


def load_scenario(path: str | None) -> Scenario:
    """The scenario of the TOML file ``path`` (the built-in default for ``None``)."""
    from ocp.scenario import load_scenario as load  # lazy: ocp imports CasADi (moo.cli)

    return load(path)


def fail(prefix: str, message: object) -> int:
    """Report ``prefix: message`` on one stderr line; returns the exit status 2."""
    print(f"{prefix}: {message}", file=sys.stderr)
    return 2
