"""What a run folder records of the code and the settings that wrote it, and the check
that refuses to resume it with another version or other settings.

The stamp is ``{"version", "settings_hash", "settings", "provenance"}``: the project
version (``importlib.metadata.version("landing-opt")``), the digest of every setting that
shapes the run's work (:func:`moo.runtime.digest`), those settings as plain JSON, so that a
refusal names the first setting that differs, and where the run came from (commit, date,
package versions, machine: :func:`moo.runtime.provenance.provenance`; shown in the report,
never compared).  A folder's records mean what the code and
settings that wrote them computed; mixing in records of another version or other
settings would silently give a run that no single configuration produced."""

from __future__ import annotations

import importlib.metadata
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from moo.runtime.provenance import provenance
from moo.runtime.spec import canonical, digest

__all__ = ["StampError", "project_version", "run_stamp", "check_stamp", "check_version"]


class StampError(ValueError):
    """A run folder was written by another version or with other settings."""


def project_version() -> str:
    """The installed version of landing-opt."""
    return importlib.metadata.version("landing-opt")


#: Settings keys that say where something was read from, not what it holds: the scenario's
#: content is in the settings (``scenario_doc``), its file's path differs between
#: checkouts and machines, so two runs of the same scenario compare equal without it.
LOCATION_KEYS = frozenset({"scenario_source"})


def _without_locations(plain: Any) -> Any:
    """``plain`` (canonical settings) without the :data:`LOCATION_KEYS`, at any depth."""
    if isinstance(plain, Mapping):
        return {k: _without_locations(v) for k, v in plain.items() if k not in LOCATION_KEYS}
    if isinstance(plain, list):
        return [_without_locations(v) for v in plain]
    return plain


def run_stamp(settings: Any) -> dict[str, Any]:
    """The stamp of a run with ``settings`` (anything :func:`moo.runtime.canonical`
    takes: a spec, a mapping of specs and settings) by this version, with the
    provenance of the process that makes it."""
    plain = canonical(settings)
    return {
        "version": project_version(),
        "settings_hash": digest(_without_locations(plain)),
        "settings": plain,
        "provenance": provenance(),
    }


def _difference(before: Any, now: Any, path: str = "") -> str:
    """The first setting (dotted path) where ``before`` and ``now`` differ, and how."""
    if isinstance(before, Mapping) and isinstance(now, Mapping):
        for k in sorted(set(before) | set(now)):
            where = f"{path}.{k}" if path else str(k)
            if k not in before:
                return f"{where} is new (now {_short(now[k])})"
            if k not in now:
                return f"{where} is gone (was {_short(before[k])})"
            if before[k] != now[k]:
                return _difference(before[k], now[k], where)
        return path or "the settings"
    if isinstance(before, list) and isinstance(now, list) and len(before) == len(now):
        for i, (a, b) in enumerate(zip(before, now, strict=True)):
            if a != b:
                return _difference(a, b, f"{path}[{i}]")
    return f"{path or 'the settings'} was {_short(before)}, now {_short(now)}"


def _short(v: Any, limit: int = 60) -> str:
    text = repr(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_version(where: str | Path, stored: Mapping[str, Any] | None) -> None:
    """Raise :class:`StampError` (one line naming ``where`` and both versions) unless
    the ``stored`` stamp of a run folder is this version's (checked before the run's
    settings are read back: another version's may not even parse)."""
    if not isinstance(stored, Mapping) or "version" not in stored:
        raise StampError(
            f"{where}: the run records no landing-opt version (written by another one); "
            "start a new run"
        )
    version = project_version()
    if stored["version"] != version:
        raise StampError(
            f"{where}: the run was written by landing-opt {stored['version']}, this is "
            f"{version}; start a new run"
        )


def check_stamp(where: str | Path, stored: Mapping[str, Any] | None, settings: Any) -> None:
    """Raise :class:`StampError` (one line naming ``where`` and the difference) unless
    the ``stored`` stamp of a run folder is this version's with ``settings`` (compared
    without the :data:`LOCATION_KEYS`: a run folder resumes from another checkout)."""
    check_version(where, stored)
    assert stored is not None
    now = run_stamp(settings)
    before = _without_locations(stored.get("settings"))
    after = json.loads(json.dumps(_without_locations(now["settings"])))  # as stored: JSON
    if before != after:
        diff = _difference(before, after)
        raise StampError(
            f"{where}: the run's settings differ from those it was written with ({diff}); "
            "start a new run"
        )
