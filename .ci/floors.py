"""The lowest declared versions of pyproject.toml's dependencies, as pins for pip.

``python .ci/floors.py`` prints ``name==floor`` for every direct dependency and every
dependency of the ``test`` extra (other extras it names included), one per line; a
dependency without a ``>=`` floor is an error.  ``--record JUNIT OUT`` writes the result
of a test run at those versions (date, commit, installed versions, counts) as JSON.
"""

from __future__ import annotations

import json
import platform
import re
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_REQ = re.compile(r"^([A-Za-z0-9_.-]+)(\[[^\]]*\])?\s*>=\s*([0-9][^,;\s]*)$")


def requirements(project: dict) -> list[str]:
    """The direct requirements and the test extra's, self-references expanded."""
    name = project["name"]
    extras = project.get("optional-dependencies", {})
    out: list[str] = list(project.get("dependencies", []))
    todo, seen = ["test"], set()
    while todo:
        extra = todo.pop()
        if extra in seen:
            continue
        seen.add(extra)
        for req in extras.get(extra, []):
            m = re.match(rf"^{re.escape(name)}\[([^\]]+)\]$", req)
            if m:
                todo.extend(e.strip() for e in m.group(1).split(","))
            else:
                out.append(req)
    return out


def floors(project: dict) -> list[str]:
    """``name[extras]==floor`` of every requirement; ``ValueError`` naming one without."""
    pins = []
    for req in requirements(project):
        spec = req.split(";")[0].strip()
        m = _REQ.match(spec)
        if m is None:
            raise ValueError(f"pyproject.toml: {req!r} has no '>=' floor to test")
        pins.append(f"{m.group(1)}{m.group(2) or ''}=={m.group(3)}")
    return pins


def record(junit: Path, out: Path, pins: list[str]) -> dict:
    """The test run's result at the floors, written to ``out`` (JSON)."""
    suite = ET.parse(junit).getroot()
    suite = suite if suite.tag == "testsuite" else suite.find("testsuite")
    counts = {k: int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped")}
    commit = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    names = [re.split(r"[\[=]", p)[0] for p in pins]
    result = {
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "commit": commit,
        "python": platform.python_version(),
        "machine": {"system": platform.system(), "processor": platform.machine()},
        "floors": pins,
        "installed": {n: metadata.version(n) for n in names},
        "tests": counts,
        "passed": counts["failures"] == 0 and counts["errors"] == 0,
    }
    out.write_text(json.dumps(result, indent=2) + "\n")
    return result


def main(argv: list[str]) -> int:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    try:
        pins = floors(project)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    if argv[:1] == ["--record"] and len(argv) == 3:
        r = record(Path(argv[1]), Path(argv[2]), pins)
        print(f"{argv[2]}: {r['tests']} at the floors, passed = {r['passed']}")
        return 0
    print("\n".join(pins))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
