"""Reader for USAF Digital DATCOM output (``for006.dat``, the printed report).

Only the longitudinal results the landing problem needs are read, into typed, immutable
dataclasses:

* the static table "CHARACTERISTICS AT ANGLE OF ATTACK AND IN SIDESLIP" (ALPHA, CD, CL, CM,
  CN, CA, XCP, CLA, CMA, CYB, CNB, CLB as printed) and the downwash table that may follow
  it (ALPHA, Q/QINF, EPSLON, D(EPSLON)/D(ALPHA));
* the "DYNAMIC DERIVATIVES" table (ALPHA, CLQ, CMQ, CLAD, CMAD, CLP, ...);
* the "CHARACTERISTICS OF HIGH LIFT AND CONTROL DEVICES" page of a symmetric flap
  (``$SYMFLP``): increments versus deflection (DELTA, D(CL), D(CM), D(CL MAX), D(CD MIN),
  (CLA)D, (CH)A, (CH)D as printed) and the induced-drag increment table D(CDI) over
  alpha x delta.

Every page carries its flight condition (Mach, altitude, ..., reference area and lengths).

DATCOM prints fixed-width columns and leaves a field blank where a value is only printed
at the first alpha (e.g. CLQ, CMQ, CYB).  Values are therefore assigned to columns by
character position: each token goes to the header label whose character span it overlaps
(or, failing that, the nearest label within 3 characters).  Blank fields, ``NA`` (method
not applicable), ``NDM`` (no DATCOM method) and Fortran overflow fields (``****``) become
NaN.  A truncated or corrupted file raises :class:`DatcomParseError` naming the file and
the line.  Angles are in degrees and lengths in the deck's ``DIM`` unit, as printed;
conversion to SI/radians happens in :class:`ocp.aero.sources.DatcomSource`.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ocp.aero.datcom_tables import (
    DatcomOutput,
    DatcomParseError,
    DatcomTable,
    DynamicDerivatives,
    FlightCondition,
    StaticLongitudinal,
    SymmetricFlap,
)

__all__ = [
    "DatcomParseError",
    "DatcomTable",
    "FlightCondition",
    "StaticLongitudinal",
    "DynamicDerivatives",
    "SymmetricFlap",
    "DatcomOutput",
    "read_datcom",
    "parse_datcom",
]

_NAN_TOKENS = {"NA", "NDM"}
_FORTRAN_EXP = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{2,3})$")
_TOKEN = re.compile(r"\S+")
_MAX_GAP = 3  # characters between a value and the nearest label when they do not overlap


def _spans(text: str, start: int = 0) -> list[tuple[int, int, str]]:
    return [(m.start(), m.end(), m.group()) for m in _TOKEN.finditer(text, start)]


def _merge_labels(spans: list[tuple[int, int, str]]) -> list[tuple[int, int, str]]:
    """Join labels split by a space inside parentheses, e.g. ``D(CL MAX)``."""
    out: list[tuple[int, int, str]] = []
    for s, e, t in spans:
        if out and out[-1][2].count("(") > out[-1][2].count(")"):
            s0, _, t0 = out.pop()
            out.append((s0, e, f"{t0} {t}"))
        else:
            out.append((s, e, t))
    return out


class _Reader:
    def __init__(self, text: str, path: str) -> None:
        self.lines = text.splitlines()
        self.path = path

    def error(self, message: str, index: int) -> DatcomParseError:
        return DatcomParseError(message, self.path, index + 1)

    def number(self, token: str, column: str, index: int) -> float:
        if token in _NAN_TOKENS or set(token) == {"*"}:
            return math.nan
        try:
            return float(token)
        except ValueError:
            m = _FORTRAN_EXP.match(token)
            if m:  # Fortran drops the E of 3-digit exponents: 1.234-100
                return float(f"{m.group(1)}e{m.group(2)}")
        raise self.error(f"non-numeric value {token!r} in column {column!r}", index)

    def assign(self, index: int, header: list[tuple[int, int, str]], start: int = 0) -> list[float]:
        """Values of line ``index`` by character position under ``header`` labels."""
        values = [math.nan] * len(header)
        filled = [False] * len(header)
        for s, e, tok in _spans(self.lines[index], start):
            overlap = [min(e, he) - max(s, hs) for hs, he, _ in header]
            best = int(np.argmax(overlap))
            if overlap[best] <= 0:
                gaps = [max(hs - e, s - he) for hs, he, _ in header]
                best = int(np.argmin(gaps))
                if gaps[best] > _MAX_GAP:
                    raise self.error(
                        f"value {tok!r} at columns {s + 1}-{e} lines up with no header column",
                        index,
                    )
            if filled[best]:
                raise self.error(
                    f"two values under column {header[best][2]!r} (second is {tok!r})", index
                )
            filled[best] = True
            values[best] = self.number(tok, header[best][2], index)
        return values

    def is_blank(self, index: int) -> bool:
        return self.lines[index].strip() in ("", "0")

    def is_end(self, index: int) -> bool:
        """A table ends at an empty line, a new page or a non-numeric ``0`` line."""
        line = self.lines[index]
        if not line.strip() or line[0] == "1":
            return True
        if line[0] == "0":
            rest = line[1:].split()
            if not rest:
                return True
            try:
                float(rest[0])
            except ValueError:
                return True
        return False

    def rows(
        self, start: int, header: list[tuple[int, int, str]], what: str, header_index: int
    ) -> tuple[DatcomTable, int]:
        """Read data rows after the header; return the table and the next line index."""
        n = len(self.lines)
        i = start
        while i < n and self.is_blank(i):
            i += 1
        if i >= n:
            raise self.error(
                f"file ends inside the {what} table (header at line "
                f"{header_index + 1}) before any row",
                n - 1,
            )
        rows: list[list[float]] = []
        while i < n and not self.is_end(i):
            row = self.assign(i, header, start=1)
            if math.isnan(row[0]):
                raise self.error(f"{what} table row without a {header[0][2]} value", i)
            rows.append(row)
            i += 1
        if i >= n:
            raise self.error(
                f"file ends inside the {what} table (header at line "
                f"{header_index + 1}); truncated?",
                n - 1,
            )
        if not rows:
            raise self.error(f"{what} table (header at line {header_index + 1}) has no rows", i)
        table = DatcomTable(
            tuple(h[2] for h in header), np.array(rows, dtype=float), header_index + 1
        )
        return table, i

    def find(self, start: int, stop: int, predicate, what: str) -> int:
        for i in range(start, stop):
            if predicate(self.lines[i]):
                return i
        raise self.error(
            f"{what} not found on the page (truncated or unexpected format?)",
            min(stop, len(self.lines)) - 1,
        )

    def page_end(self, start: int) -> int:
        for i in range(start + 1, len(self.lines)):
            if self.lines[i][:1] == "1":
                return i
        return len(self.lines)

    def condition(self, start: int, stop: int, unit: str) -> tuple[FlightCondition, int]:
        h = self.find(
            start, stop, lambda t: "MACH" in t and "ALTITUDE" in t, "flight-condition header"
        )
        if h + 3 >= len(self.lines):
            raise self.error("file ends inside the flight-condition header", len(self.lines) - 1)
        first = _spans(self.lines[h])
        cut = next((s for s, _, t in first if t == "REF."), 10**6)
        labels = [sp for sp in first if sp[0] < cut]
        labels += [sp for sp in _spans(self.lines[h + 1]) if sp[2] != "NUMBER"]
        names = [t for _, _, t in labels]
        if names != [
            "MACH",
            "ALTITUDE",
            "VELOCITY",
            "PRESSURE",
            "TEMPERATURE",
            "REYNOLDS",
            "AREA",
            "LONG.",
            "LAT.",
            "HORIZ",
            "VERT",
        ]:
            raise self.error(f"unexpected flight-condition header {names}", h)
        v = self.assign(h + 3, labels, start=1)
        if math.isnan(v[0]):
            raise self.error("flight condition without a Mach number", h + 3)
        return FlightCondition(*v, length_unit=unit), h + 3

    def title(self, page: int, header: int) -> tuple[str, ...]:
        out = []
        for t in self.lines[page + 1 : header]:
            t = t[1:].strip()
            if t and "FLIGHT CONDITIONS" not in t:
                out.append(t)
        return tuple(out)


def _unit_of(text: str) -> str:
    return "DEGREE" if "PER DEGREE" in text else "RADIAN" if "PER RADIAN" in text else ""


def _static(r: _Reader, page: int, stop: int, unit: str) -> StaticLongitudinal:
    cond, i = r.condition(page, stop, unit)
    h = r.find(
        i + 1,
        stop,
        lambda t: {"ALPHA", "CD", "CL", "CM"} <= set(t[1:].split()),
        "static table header (ALPHA CD CL CM ...)",
    )
    header = _merge_labels(_spans(r.lines[h], 1))
    table, j = r.rows(h + 1, header, "static", h)
    downwash = None
    if j < stop and "Q/QINF" in r.lines[j]:
        downwash, _ = r.rows(j + 1, _merge_labels(_spans(r.lines[j], 1)), "downwash", j)
    return StaticLongitudinal(
        cond, r.title(page, i - 3), page + 1, table, _unit_of(r.lines[h - 1]), downwash
    )


def _dynamic(r: _Reader, page: int, stop: int, unit: str) -> DynamicDerivatives:
    cond, i = r.condition(page, stop, unit)
    h = r.find(
        i + 1,
        stop,
        lambda t: {"ALPHA", "CLQ", "CMQ"} <= set(t[1:].split()),
        "dynamic-derivative header (ALPHA CLQ CMQ ...)",
    )
    u = r.find(i + 1, h, lambda t: "DYNAMIC DERIVATIVES" in t, "dynamic-derivative unit")
    table, _ = r.rows(h + 1, _merge_labels(_spans(r.lines[h], 1)), "dynamic-derivative", h)
    return DynamicDerivatives(cond, r.title(page, i - 3), page + 1, table, _unit_of(r.lines[u]))


def _flap(r: _Reader, page: int, stop: int, unit: str) -> SymmetricFlap:
    cond, i = r.condition(page, stop, unit)
    h = r.find(
        i + 1,
        stop,
        lambda t: t[1:].split()[:2] == ["DELTA", "D(CL)"],
        "flap increment header (DELTA D(CL) ...)",
    )
    header = _merge_labels(_spans(r.lines[h], 1))
    inc, j = r.rows(h + 1, header, "flap increment", h)
    kw: dict = {}
    k = next((k for k in range(j, stop) if "D(CDI)" in r.lines[k]), None)
    if k is not None:
        d = r.find(k + 1, stop, lambda t: "DELTA" in t and "=" in t, "D(CDI) DELTA header")
        line = r.lines[d]
        eq = line.index("=")
        deltas = _spans(line, eq + 1)
        a = r.find(d + 1, min(d + 3, stop), lambda t: t.split() == ["ALPHA"], "D(CDI) ALPHA label")
        alpha_label = _spans(r.lines[a])[0]
        cols = [(s, e, f"DELTA={t}") for s, e, t in deltas]
        table, _ = r.rows(a + 1, [alpha_label, *cols], "D(CDI)", d)
        delta = np.array([r.number(t, "DELTA", d) for _, _, t in deltas])
        if len(delta) != inc.n_rows or not np.allclose(delta, inc["DELTA"]):
            raise r.error(
                f"D(CDI) deflections {delta.tolist()} differ from the increment "
                f"table's {inc['DELTA'].tolist()}",
                d,
            )
        kw = dict(
            cdi_alpha_deg=table.data[:, 0],
            cdi_delta_deg=delta,
            cdi=table.data[:, 1:],
            cdi_line=d + 1,
        )
    return SymmetricFlap(cond, r.title(page, i - 3), page + 1, inc, _unit_of(r.lines[h - 1]), **kw)


def _check_alphas(
    r: _Reader, static: StaticLongitudinal, alpha: np.ndarray, what: str, line: int
) -> None:
    ref = static.alpha_deg
    if alpha.shape != ref.shape or not np.allclose(alpha, ref):
        raise DatcomParseError(
            f"{what} alphas ({alpha.size} rows) differ from the static table's "
            f"({ref.size} rows, header at line {static.table.line})",
            r.path,
            line,
        )


def parse_datcom(text: str, name: str = "<string>") -> DatcomOutput:
    """Parse the text of a DATCOM output file (see :func:`read_datcom`).

    ``name`` is used in error messages.
    """
    r = _Reader(text, name)
    if not any("DIGITAL DATCOM" in t or "VERSION OF DATCOM" in t for t in r.lines[:400]):
        raise DatcomParseError("not a Digital DATCOM output (no DATCOM banner)", name, 1)
    unit = "FT"
    for t in r.lines:
        m = re.search(r"INPUT DIMENSIONS ARE IN (\w+)", t)
        if m:
            unit = m.group(1)
            break
    static: list[StaticLongitudinal] = []
    dynamic: list[DynamicDerivatives] = []
    flaps: list[SymmetricFlap] = []
    end_seen = False
    i = 0
    n = len(r.lines)
    while i < n:
        line = r.lines[i]
        if line[:1] == "1":
            if "END OF JOB" in line:
                end_seen = True
                break
            stop = r.page_end(i)
            kind = " ".join(r.lines[i + 1][1:].split()) if i + 1 < n else ""
            if kind.startswith("CHARACTERISTICS AT ANGLE OF ATTACK"):
                static.append(_static(r, i, stop, unit))
            elif kind == "DYNAMIC DERIVATIVES":
                d = _dynamic(r, i, stop, unit)
                dynamic.append(d)
            elif kind.startswith("CHARACTERISTICS OF HIGH LIFT AND CONTROL DEVICES"):
                flaps.append(_flap(r, i, stop, unit))
            i = stop
        else:
            i += 1
    if not end_seen:
        raise DatcomParseError("file ends without '1 END OF JOB.' (truncated?)", name, n)
    if not static:
        raise DatcomParseError("no static table (CHARACTERISTICS AT ANGLE OF ATTACK)", name, n)
    for d in dynamic:
        s = next((s for s in static if s.condition.same_as(d.condition)), None)
        if s is not None:
            _check_alphas(r, s, d.alpha_deg, "dynamic-derivative", d.table.line)
    for f in flaps:
        s = next((s for s in static if s.condition.same_as(f.condition)), None)
        if s is not None and f.cdi_alpha_deg is not None:
            _check_alphas(r, s, f.cdi_alpha_deg, "D(CDI)", f.cdi_line)
    return DatcomOutput(name, tuple(static), tuple(dynamic), tuple(flaps))


def read_datcom(path: str | Path) -> DatcomOutput:
    """Read a Digital DATCOM output file (``for006.dat``).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DatcomOutput
        Static, dynamic and symmetric-flap pages, each with its flight condition.

    Raises
    ------
    DatcomParseError
        Truncated or corrupted file; the message names the file and the 1-based line.
    """
    path = Path(path)
    text = path.read_text(encoding="latin-1")
    return parse_datcom(text, str(path))
