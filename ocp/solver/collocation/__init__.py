"""Direct-collocation transcriptions: one small module per method, one shared base."""

from __future__ import annotations

from ocp.solver.collocation.base import Transcription, mesh_from_fractions
from ocp.solver.collocation.hermite_simpson import HermiteSimpson
from ocp.solver.collocation.radau import Radau, radau_points
from ocp.solver.collocation.trapezoidal import Trapezoidal

__all__ = [
    "Transcription",
    "HermiteSimpson",
    "Trapezoidal",
    "Radau",
    "radau_points",
    "mesh_from_fractions",
    "make_transcription",
]


def make_transcription(name: str, n_intervals: int, degree: int = 3) -> Transcription:
    """Transcription by name: ``"hermite-simpson"``, ``"trapezoidal"`` or ``"radau"``."""
    if name == "hermite-simpson":
        return HermiteSimpson(n_intervals)
    if name == "trapezoidal":
        return Trapezoidal(n_intervals)
    if name == "radau":
        return Radau(n_intervals, degree=degree)
    raise ValueError(
        f"transcription {name!r} unknown; allowed 'hermite-simpson', 'trapezoidal', 'radau'"
    )
