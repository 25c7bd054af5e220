"""The comparison across microburst strengths: every method of :mod:`moo.studies.compare`
at each wind scale of the scenario's microburst (0 = still air, 1 = the scenario's own
wind), the same seeds, the same budget rule and the same ruler at each.

One comparison folder per strength, ``OUT/severity-S/`` (:func:`severity_folder`);
``OUT/hv_severity.png``, the median hypervolume and its IQR against the strength per
method; ``OUT/best_J_severity.png``, the best J at acc_max <= 1 m/s^2 against the strength
per method; ``OUT/compare.json`` = ``{"severities": [...], "by_severity": {"S": object}}``,
each object the one-strength comparison's.  One strength alone keeps the one-strength
layout and object.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from moo.evaluations.run_store import FOREIGN_FILES, StoreError
from moo.figures.comparison import plot_best_J_by_severity, plot_hv_by_severity
from moo.studies.compare import (
    ACC_LIMIT_BEST_J,
    COMPARED,
    _check_comparison,
    _run_checked,
    run_comparison,
)

__all__ = [
    "run_severities",
    "parse_severities",
    "severity_key",
    "severity_folder",
    "DEFAULT_SEVERITIES",
    "SEVERITY_FILE",
]

#: The microburst strengths (wind scales) of ``landing-opt compare`` without ``--severity``.
DEFAULT_SEVERITIES = (0.0, 0.25, 0.5, 1.0)
#: The file of a comparison across strengths (each strength's folder has its own
#: ``comparison.json``).
SEVERITY_FILE = "compare.json"
#: The figure of the hypervolume against the strength (median and IQR per method).
HV_SEVERITY_FIGURE = "hv_severity.png"
#: The figure of the best J at acc_max <= 1 m/s^2 against the strength per method.
BEST_J_SEVERITY_FIGURE = "best_J_severity.png"


def parse_severities(text: str) -> list[float]:
    """The strengths of ``--severity``: comma-separated wind scales of the scenario's
    microburst (dimensionless; 0 is still air, 1 the scenario's own wind).  Anything else
    (an empty list, a non-number, a negative, infinite or repeated value): ``ValueError``
    naming the option, the value and the allowed range."""
    allowed = "allowed a comma-separated list of distinct numbers >= 0, e.g. 0,0.25,0.5,1"
    items = [t.strip() for t in str(text).split(",")]
    if not text.strip() or any(not t for t in items):
        raise ValueError(f"--severity: value {text!r} has an empty item; {allowed}")
    values: list[float] = []
    for t in items:
        try:
            v = float(t)
        except ValueError:
            raise ValueError(f"--severity: value {t!r} is not a number; {allowed}") from None
        if not np.isfinite(v) or v < 0:
            raise ValueError(f"--severity: value {t!r} out of range; {allowed}")
        if v in values:
            raise ValueError(f"--severity: value {t!r} repeated; {allowed}")
        values.append(v)
    return values


def severity_key(s: float) -> str:
    """The JSON key and folder suffix of the strength ``s``: ``0``, ``0.25``, ``1``."""
    return f"{float(s):g}"


def severity_folder(out: str | Path, s: float) -> Path:
    """The comparison folder of the strength ``s`` in a comparison across strengths."""
    return Path(out) / f"severity-{severity_key(s)}"


def _is_single(out: Path) -> bool:
    """``out`` holds a comparison at one strength (its method folders at the top)."""
    return (out / "comparison.json").exists() or any((out / m).is_dir() for m in COMPARED)


def run_severities(
    scenario,  # noqa: ANN001
    out: str | Path,
    severities: Sequence[float] = DEFAULT_SEVERITIES,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    seeds: int = 5,
    methods: Sequence[str] = COMPARED,
    **overrides: Any,
) -> dict[str, Any]:
    """Every method at every microburst strength of ``severities`` (the wind scale of the
    scenario's microburst): same seeds, same budget, same ruler at each.

    One strength in a new or one-strength folder: :func:`run_comparison` into ``out``
    itself, and its object.  Otherwise one comparison folder per strength
    (:func:`severity_folder`) and ``{"severities": [...], "by_severity": {key: object}}``,
    also written to ``out/compare.json``.  A resumed comparison adds strengths and seeds;
    finished sub-runs are read, not run again.  Every strength is checked before the first
    evaluation."""
    out = Path(out)
    sev = [float(s) for s in severities]
    if not sev:
        raise ValueError("--severity: empty list; allowed a comma-separated list of numbers >= 0")
    if "wind_scale" in overrides and overrides["wind_scale"] is not None:
        raise ValueError("wind_scale: set by the strengths of --severity; give only one")
    multi = len(sev) > 1 or (out / SEVERITY_FILE).exists()
    if not multi:
        return run_comparison(
            scenario,
            out,
            workers,
            scheduler,
            progress,
            seeds,
            methods,
            **{**overrides, "wind_scale": sev[0]},
        )
    if out.exists() and not out.is_dir():
        raise StoreError(f"{out}: is a file, not a folder; choose another --out")
    if _is_single(out):
        raise StoreError(
            f"{out}: holds a comparison at one strength; give it that --severity alone, "
            "or choose another --out for several"
        )
    foreign = [n for n in (*FOREIGN_FILES, "evaluations.sqlite") if (out / n).exists()]
    if foreign:
        raise StoreError(f"{out}: holds another run ({', '.join(foreign)}); choose another --out")
    plans = []
    for s in sev:
        o = {**overrides, "wind_scale": s}
        d = severity_folder(out, s)
        plans.append(
            (s, d, o, _check_comparison(scenario, d, workers, scheduler, seeds, methods, o))
        )
    by: dict[str, Any] = {}
    for s, d, o, seed_list in plans:
        by[severity_key(s)] = _run_checked(
            scenario, d, workers, scheduler, progress, seed_list, methods, o
        )
    result = {"severities": sev, "by_severity": by}
    out.mkdir(parents=True, exist_ok=True)
    (out / SEVERITY_FILE).write_text(json.dumps(result, indent=2))
    title = f"{scenario.name}: hypervolume against the microburst strength"
    plot_hv_by_severity(result, out / HV_SEVERITY_FIGURE, title)
    plot_best_J_by_severity(
        result,
        out / BEST_J_SEVERITY_FIGURE,
        ACC_LIMIT_BEST_J,
        f"{scenario.name}: the best gentle landing against the microburst strength",
    )
    return result
