"""The trajectory's CSV file: its exact text, and what reading it back gives."""

from __future__ import annotations

import csv

import numpy as np

from ocp.model.dynamics import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
from ocp.model.trajectory import SERIES_UNITS, Trajectory


def _trajectory() -> Trajectory:
    rng = np.random.default_rng(5)
    n = 41
    scale = 10.0 ** rng.integers(-9, 6, size=(n, 1))
    outputs = rng.normal(size=(n, len(OUTPUT_NAMES))) * scale
    outputs[3, 0], outputs[4, 1], outputs[5, 2] = np.nan, -0.0, np.inf
    return Trajectory(
        t=np.linspace(0.0, 2.0, n),
        states=rng.normal(size=(n, len(STATE_NAMES))) * scale,
        controls=rng.normal(size=(n, len(CONTROL_NAMES))),
        outputs=outputs,
    )


def test_csv_text_is_ten_significant_digits_per_value_with_units(tmp_path) -> None:
    """Header ``name [unit]``, then every value as ``%.10g`` (nan, inf and -0 included),
    comma-separated, CRLF line ends: the text the csv module writes value by value."""
    tr = _trajectory()
    path = tr.to_csv(tmp_path / "sub" / "flight.csv")
    expected = tmp_path / "expected.csv"
    with expected.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{n} [{SERIES_UNITS[n]}]" for n in tr.names])
        for i in range(len(tr)):
            w.writerow([f"{tr[n][i]:.10g}" for n in tr.names])
    assert path.read_bytes() == expected.read_bytes()
    assert b"nan" in path.read_bytes() and b",-0," in path.read_bytes()


def test_csv_reads_back_to_ten_digits(tmp_path) -> None:
    tr = _trajectory()
    back = Trajectory.from_csv(tr.to_csv(tmp_path / "flight.csv"))
    assert back.label == "flight" and len(back) == len(tr)
    for got, want in ((back.states, tr.states), (back.outputs, tr.outputs), (back.t, tr.t)):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=0.0, equal_nan=True)
