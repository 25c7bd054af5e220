"""Named, unit-documented time series of a flight: the result of a simulation or an OCP.

A :class:`Trajectory` holds the time grid, the states, the controls and the dynamics'
outputs as read-only arrays, accessed by name (``traj["h"]``, ``traj["alpha"]``).  It
exports to CSV (one column per series, units in the header) and is what the objectives
(:mod:`ocp.model.objectives`) and the plots consume, whether it came from a time-series
simulation or from a collocation solution.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ocp.model.dynamics import (
    CONTROL_NAMES,
    CONTROL_UNITS,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    STATE_UNITS,
)

__all__ = ["Trajectory", "SERIES_UNITS"]

SERIES_UNITS: dict[str, str] = {
    "t": "s",
    **dict(zip(STATE_NAMES, STATE_UNITS, strict=True)),
    **dict(zip(CONTROL_NAMES, CONTROL_UNITS, strict=True)),
    **dict(zip(OUTPUT_NAMES, OUTPUT_UNITS, strict=True)),
}


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Trajectory:
    """Time series of a longitudinal flight.

    Attributes
    ----------
    t
        Time, s, shape (n,).
    states
        Shape (n, 7), columns :data:`ocp.model.dynamics.STATE_NAMES`.
    controls
        Shape (n, 2), columns :data:`ocp.model.dynamics.CONTROL_NAMES`.
    outputs
        Shape (n, n_y), columns :data:`ocp.model.dynamics.OUTPUT_NAMES`.
    label
        Short description (legend text).
    """

    t: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    outputs: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0]
        for name, arr, width in (
            ("states", self.states, len(STATE_NAMES)),
            ("controls", self.controls, len(CONTROL_NAMES)),
            ("outputs", self.outputs, len(OUTPUT_NAMES)),
        ):
            if np.shape(arr) != (n, width):
                raise ValueError(f"Trajectory.{name}: shape {np.shape(arr)}, expected {(n, width)}")
        for name in ("t", "states", "controls", "outputs"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def names(self) -> tuple[str, ...]:
        """All series names, in CSV column order."""
        return ("t", *STATE_NAMES, *CONTROL_NAMES, *OUTPUT_NAMES)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        if name in STATE_NAMES:
            return self.states[:, STATE_NAMES.index(name)]
        if name in CONTROL_NAMES:
            return self.controls[:, CONTROL_NAMES.index(name)]
        if name in OUTPUT_NAMES:
            return self.outputs[:, OUTPUT_NAMES.index(name)]
        raise KeyError(f"unknown series {name!r}; available: {', '.join(self.names)}")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def final_state(self) -> np.ndarray:
        """State at the last time, shape (7,)."""
        return self.states[-1]

    def to_csv(self, path: str | Path) -> Path:
        """Write all series to CSV (:meth:`csv_text`); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            fh.write(self.csv_text())
        return path

    def csv_text(self) -> str:
        """All series as CSV text, header ``name [unit]``, CRLF line ends (what
        :meth:`to_csv` writes)."""
        data = np.column_stack([self[n] for n in self.names])
        # one %-format a row: the bytes csv.writer wrote value by value ("%.10g", CRLF)
        # in a third of the time (a run writes hundreds of these files)
        fmt = ",".join(["%.10g"] * data.shape[1]) + "\r\n"
        head = io.StringIO(newline="")
        csv.writer(head).writerow([f"{n} [{SERIES_UNITS[n]}]" for n in self.names])
        return head.getvalue() + "".join(fmt % tuple(row) for row in data.tolist())

    @classmethod
    def from_csv(cls, path: str | Path, label: str = "") -> Trajectory:
        """Read a CSV written by :meth:`to_csv`."""
        path = Path(path)
        with path.open(newline="") as fh:
            rows = list(csv.reader(fh))
        if not rows:
            raise ValueError(f"{path}: empty trajectory file")
        header = [h.split(" [")[0] for h in rows[0]]
        try:
            data = np.array([[float(v) for v in r] for r in rows[1:]], dtype=float)
        except ValueError as exc:
            raise ValueError(f"{path}: non-numeric value ({exc})") from None
        col = {n: i for i, n in enumerate(header)}
        missing = [n for n in ("t", *STATE_NAMES, *CONTROL_NAMES, *OUTPUT_NAMES) if n not in col]
        if missing:
            raise ValueError(f"{path}: missing column {missing[0]!r}")
        return cls(
            t=data[:, col["t"]],
            states=data[:, [col[n] for n in STATE_NAMES]],
            controls=data[:, [col[n] for n in CONTROL_NAMES]],
            outputs=data[:, [col[n] for n in OUTPUT_NAMES]],
            label=label or path.stem,
        )
