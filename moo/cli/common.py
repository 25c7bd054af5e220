"""Helpers shared by the ``landing-opt`` subcommand modules: the common options, JSON
printing, scenario loading and one-line error reports.

Only the standard library is imported here (see :mod:`moo.cli` on start-up time).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from ocp.scenario import Scenario

__all__ = [
    "Common",
    "Register",
    "SupportsJson",
    "add_common",
    "add_executor_options",
    "add_json_options",
    "human",
    "json_dict",
    "jsonable",
    "print_json",
    "load_scenario",
    "fail",
    "int_at_least",
    "finite_float",
    "image_path",
    "folder_problem",
    "foreign_out",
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
    """The scenario of the TOML file ``path`` (the built-in default for ``None``), checked
    whole, whichever command reads it: every table
    (:func:`moo.studies.runs.check_tables`) and the files it names
    (:meth:`ocp.scenario.Scenario.check_inputs`); errors name the file."""
    from moo.studies.runs import check_tables  # lazy: ocp imports CasADi (moo.cli)
    from ocp.config import ConfigError
    from ocp.scenario import file_error
    from ocp.scenario import load_scenario as load

    scenario = load(path)
    try:
        check_tables(scenario)
        scenario.check_inputs()
    except ConfigError as exc:
        raise file_error(scenario.source, exc) from None
    return scenario


def fail(prefix: str, message: object) -> int:
    """Report ``prefix: message`` on one stderr line; returns the exit status 2."""
    text = " ".join(str(message).split("\n"))
    print(f"{prefix}: {text}", file=sys.stderr)
    return 2


# ----------------------------------------------------------------------------------------
# argparse ``type=`` functions: a bad value is refused while parsing (exit status 2), before
# any work.
# ----------------------------------------------------------------------------------------


def int_at_least(lo: int) -> Callable[[str], int]:
    """``type=`` of an integer option of at least ``lo``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {lo}, got {text!r}") from None
        if value < lo:
            raise argparse.ArgumentTypeError(
                f"value {value} out of range; allowed an integer >= {lo}"
            )
        return value

    parse.__name__ = f"integer >= {lo}"
    return parse


def finite_float(
    lo: float | None = None, hi: float | None = None, *, lo_open: bool = False
) -> Callable[[str], float]:
    """``type=`` of a finite float option inside ``[lo, hi]`` (``(lo, hi]`` if
    ``lo_open``; ``None``: unbounded)."""
    left = "(" if lo_open else "["
    allowed = f"{left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        below = lo is not None and (value <= lo if lo_open else value < lo)
        if not math.isfinite(value) or below or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"value {text} out of range; allowed {allowed}")
        return value

    parse.__name__ = f"number in {allowed}"
    return parse


def add_executor_options(
    sp: argparse.ArgumentParser, workers_type: Callable[[str], int] | None = None
) -> None:
    """``--workers`` (local processes) and ``--scheduler`` (a Dask address), the options of
    every command that runs on :func:`moo.runtime.executors.make_executor`."""
    sp.add_argument(
        "--workers",
        type=workers_type or int_at_least(1),
        default=None,
        help="local worker processes (default: number of cores; 1 = in this process)",
    )
    sp.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786) instead of local workers",
    )


def image_path(text: str) -> str:
    """``type=`` of a figure file: a path ending in ``.png`` or ``.svg``, not a folder."""
    if Path(text).suffix.lower() not in (".png", ".svg"):
        raise argparse.ArgumentTypeError(f"{text!r}: must end in .png or .svg")
    if Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r}: is a folder, not a figure file")
    return text


def folder_problem(path: str | Path) -> str | None:
    """Why ``path`` cannot be (made) an output folder, or ``None``: a file on the way."""
    p = Path(path)
    for q in (p, *p.parents):
        if q.exists():
            return None if q.is_dir() else f"{q} is a file, not a folder"
    return None


#: Files a ``solve`` / ``simulate`` run folder is known by (and the moo layer's run files).
_MOO_FILES = ("settings.json", "evaluations.sqlite", "comparison.json")


def foreign_out(path: str | Path, kind: str) -> str | None:
    """Why ``--out path`` of a ``kind`` (``"solve"`` or ``"simulate"``) study would damage
    another run, or ``None``: a file, a multiobjective or comparison run, or the other
    kind's folder (``solution.csv`` marks a solve run, a ``summary.json`` without it a
    simulation)."""
    problem = folder_problem(path)
    if problem is not None:
        return problem
    p = Path(path)
    held = [n for n in _MOO_FILES if (p / n).exists()]
    if held:
        return f"{p} holds a multiobjective run ({', '.join(held)})"
    solve = (p / "solution.csv").exists()
    if kind == "simulate" and solve:
        return f"{p} holds a solve run (solution.csv)"
    if kind == "solve" and not solve and (p / "summary.json").exists():
        return f"{p} holds a simulation (summary.json)"
    return None
