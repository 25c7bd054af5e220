"""Where a run's numbers came from: the project version, the git commit of the code when
it runs from a checkout, the date, the Python and package versions and the machine.

:func:`provenance` is recorded with every run (in its stamp, :func:`moo.runtime.run_stamp`,
or in ``run.json`` for the runs without one, :func:`write_run_file`) and shown in its
HTML report."""

from __future__ import annotations

import datetime
import functools
import importlib.metadata
import json
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

__all__ = ["PACKAGES", "RUN_FILE", "provenance", "write_run_file"]

#: The packages whose versions shape the numbers (``None`` when one is not installed).
PACKAGES = ("casadi", "numpy", "scipy", "pymoo", "matplotlib", "jsbsim")

#: The file of a run folder without a stamp of its own (``solve``, ``simulate``).
RUN_FILE = "run.json"


def _git_commit() -> str | None:
    """The commit of the checkout the code runs from (``None`` outside one, without git,
    or when git does not answer within two seconds); ``+`` marks local changes."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=2,
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=2,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = head.stdout.strip()
    return commit + ("+" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def _version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def _static() -> dict[str, Any]:
    """What does not change while a process runs (looked up once)."""
    return {
        "version": _version("landing-opt"),
        "commit": _git_commit(),
        "python": platform.python_version(),
        "packages": {p: _version(p) for p in PACKAGES},
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
        },
        "executable": sys.executable,
    }


def provenance() -> dict[str, Any]:
    """``{"version", "commit", "date", "python", "packages", "machine", "executable"}``:
    ``date`` is now (ISO 8601, UTC), ``packages`` maps each of :data:`PACKAGES` to its
    version, ``machine`` is ``{"platform", "processor", "cores"}``."""
    now = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    return {**_static(), "date": now.isoformat()}


def write_run_file(folder: str | Path, kind: str) -> Path:
    """Write ``folder/run.json``, ``{"kind", "provenance"}``: what kind of run wrote the
    folder and :func:`provenance`, for the runs that keep no stamp."""
    path = Path(folder) / RUN_FILE
    path.write_text(json.dumps({"kind": kind, "provenance": provenance()}, indent=2) + "\n")
    return path
