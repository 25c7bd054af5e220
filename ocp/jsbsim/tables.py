"""Smoothed JSBSim tables and the XML readers of a JSBSim model file.

JSBSim looks tables up piecewise-linearly and clamps them at their ends.  Here a table
becomes a sum of softplus ramps (``ocp.model.symbolic.softplus_kink``), smooth for the
NLP and equal to the clamped table away from its breakpoints (``docs/reference/aircraft.md``):

* :func:`smooth_table1d` -- a 1-D table ``y(x)``;
* :class:`Table2D` -- a 2-D table ``f(r, c)`` as a tensor product of ramp bases
  (:func:`ramp_basis`);
* :func:`xml_table_1d`, :func:`xml_table_2d` -- the ``<table>`` elements of a model file;
* :func:`model_xml` -- the parsed ``<root>/aircraft/<name>/<name>.xml`` of an aircraft.

The model files are GPL and are read from the installed ``jsbsim`` package at run time.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.model import symbolic as sym

__all__ = [
    "Table2D",
    "model_xml",
    "ramp_basis",
    "smooth_table1d",
    "xml_table_1d",
    "xml_table_2d",
]


def _ramp_coefficients(xs: Sequence[float], ys: Sequence[float]) -> np.ndarray:
    """Coefficients (n+1,) of ``y0 + sum_k c_k ramp(x - x_k)`` for a clamped table."""
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    s = np.diff(ys) / np.diff(xs)
    s_ext = np.concatenate([[0.0], s, [0.0]])
    return np.concatenate([[ys[0]], np.diff(s_ext)])


_FAR = 20.0  # widths: beyond this the softplus ramp equals max(x, 0) to 2e-9 * width


def ramp_basis(
    x: Any,
    xs: Sequence[float],
    width: float,
    used: Sequence[bool],
    domain: tuple[float, float] | None = None,
) -> list[Any]:
    """``[1, ramp(x - x_0), ..., ramp(x - x_{n-1})]`` with softplus ramps (0 where unused).

    With an operating ``domain`` (lo, hi), a knot more than 20 widths below ``lo`` gives
    the exact linear ramp ``x - x_k`` and one more than 20 widths above ``hi`` gives 0:
    identical to the softplus ramp inside the domain (to 2e-9 widths) but far cheaper
    inside an NLP.  Outside the domain the table is then extended linearly instead of
    clamped at those knots.
    """
    out: list[Any] = [1.0]
    for xk, u in zip(xs, used, strict=True):
        if not u:
            out.append(0.0)
        elif domain is not None and xk < domain[0] - _FAR * width:
            out.append(x - xk)
        elif domain is not None and xk > domain[1] + _FAR * width:
            out.append(0.0)
        else:
            out.append(sym.softplus_kink(x - xk, width))
    return out


def smooth_table1d(x: Any, xs: Sequence[float], ys: Sequence[float], width: float) -> Any:
    """Smoothed clamped piecewise-linear table (JSBSim semantics); zero kinks skipped.

    ``width`` is the smoothing width in the units of ``x``.
    """
    return sym.piecewise_linear(x, xs, ys, width, extrapolate=False)


@dataclass(frozen=True)
class Table2D:
    """Smoothed bilinear table ``f(r, c)`` clamped at its edges (JSBSim 2-D lookup).

    Stored as the tensor-product ramp coefficients ``C`` (n_r+1, n_c+1) with
    ``f = b_r(r)^T C b_c(c)``, ``b`` from :func:`ramp_basis`.
    """

    rows: tuple[float, ...]
    cols: tuple[float, ...]
    coef: tuple[tuple[float, ...], ...]
    row_width: float
    col_width: float
    row_domain: tuple[float, float] | None = None
    col_domain: tuple[float, float] | None = None

    @classmethod
    def from_grid(
        cls,
        rows,
        cols,
        values,
        row_width: float,
        col_width: float,
        row_domain: tuple[float, float] | None = None,
        col_domain: tuple[float, float] | None = None,
    ) -> Table2D:
        """Build from breakpoints ``rows`` (n_r,), ``cols`` (n_c,) and values (n_r, n_c).

        ``row_domain``/``col_domain``: operating ranges; see :func:`ramp_basis`.
        """
        V = np.asarray(values, float)
        Ar = np.column_stack([_ramp_coefficients(rows, e) for e in np.eye(len(rows))])
        Ac = np.column_stack([_ramp_coefficients(cols, e) for e in np.eye(len(cols))])
        C = Ar @ V @ Ac.T
        C[np.abs(C) < 1e-15 * max(1.0, np.abs(V).max())] = 0.0
        return cls(
            tuple(map(float, rows)),
            tuple(map(float, cols)),
            tuple(tuple(map(float, r)) for r in C),
            row_width,
            col_width,
            row_domain,
            col_domain,
        )

    def __call__(self, r: Any, c: Any) -> Any:
        """Evaluate at row coordinate ``r`` and column coordinate ``c``."""
        C = np.asarray(self.coef)
        br = ramp_basis(r, self.rows, self.row_width, np.any(C[1:] != 0, axis=1), self.row_domain)
        bc = ramp_basis(
            c, self.cols, self.col_width, np.any(C[:, 1:] != 0, axis=0), self.col_domain
        )
        out: Any = 0.0
        for i, bi in enumerate(br):
            inner: Any = 0.0
            for j, bj in enumerate(bc):
                if C[i, j] != 0.0 and not (isinstance(bj, float) and bj == 0.0):
                    inner = inner + C[i, j] * bj
            if not (isinstance(bi, float) and bi == 0.0):
                out = out + bi * inner
        return out


# ----------------------------------------------------------------------------------------
# XML readers
# ----------------------------------------------------------------------------------------


def _tabledata(table: ET.Element) -> str:
    text = table.findtext("tableData")
    if text is None:
        raise ValueError("JSBSim table without <tableData>")
    return text


def xml_table_1d(table: ET.Element) -> tuple[str, tuple[float, ...], tuple[float, ...]]:
    """``(independent variable, breakpoints, values)`` of a 1-D ``<table>``."""
    ivs = table.findall("independentVar")
    if len(ivs) != 1:
        raise ValueError(f"only 1-D aerodynamic tables are supported, got {len(ivs)}-D")
    data = np.array([float(v) for v in _tabledata(table).split()]).reshape(-1, 2)
    return ivs[0].text.strip(), tuple(data[:, 0]), tuple(data[:, 1])


def xml_table_2d(fn: ET.Element) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Mach rows, density-altitude columns in ft, values)`` of a turbine ``<function>``
    holding a 2-D ``<table>`` of ``velocities/mach`` x ``atmosphere/density-altitude``."""
    table = fn.find("table")
    ivs = [iv.text.strip() for iv in table.findall("independentVar")]
    if ivs != ["velocities/mach", "atmosphere/density-altitude"]:
        raise ValueError(f"turbine table {fn.get('name')}: unsupported variables {ivs}")
    lines = [ln.split() for ln in _tabledata(table).strip().splitlines() if ln.strip()]
    cols = np.array(lines[0], float)
    body = np.array(lines[1:], float)
    return body[:, 0], cols, body[:, 1:]


def model_xml(aircraft: str, root: str | Path | None) -> tuple[Path, ET.Element]:
    """``(JSBSim root folder, parsed <aircraft>.xml)``; root default: the ``jsbsim`` wheel."""
    root_dir = Path(root) if root is not None else Path(jsbsim.get_default_root_dir())
    path = root_dir / "aircraft" / aircraft / f"{aircraft}.xml"
    if not path.is_file():
        raise ValueError(f"aircraft {aircraft!r}: no model file {path}")
    return root_dir, ET.parse(path).getroot()
