"""Bad scenario input gets one clear line: every scenario table and key, and TOML files.

Property-based (hypothesis): wrong types, out-of-range values below and above, NaN and
infinities, wrong and unknown units, unknown keys and tables, tables that are not tables,
inconsistent pairs of keys, arbitrary documents and arbitrary file contents.  Each raises
:class:`ConfigError` with one line naming the key (or the file), the value and the
allowed range; values at the ends of a range are accepted.  The command line's side
(exit status 2, run folders untouched) is ``tests/cli/test_bad_options.py``.
"""

from __future__ import annotations

import math
import string
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moo.docs.scenario_tables import schemas
from moo.studies.runs import make_settings, moo_config
from ocp.config import UNIT_TO_SI, ConfigError, Key, key_text, parse_table, show_value
from ocp.landing.config import ocp_config
from ocp.landing.design import design_box_from_config
from ocp.scenario import _TABLES, load_scenario, scenario_from_dict

FAST = settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
SCHEMAS = schemas()
#: (table, key, Key) of every declared scenario key; wind models as ``wind.<model>``.
KEYS = [(t, k, spec) for t, s in SCHEMAS.items() for k, spec in s.items()]
NUMERIC = [(t, k, s) for t, k, s in KEYS if s.kind in ("float", "int")]
CHOICES = [(t, k, s) for t, k, s in KEYS if s.kind == "str" and s.choices is not None]
FREE_STR = [(t, k, s) for t, k, s in KEYS if s.kind == "str" and s.choices is None]
BOOLS = [(t, k, s) for t, k, s in KEYS if s.kind == "bool"]


def _ids(cases: list) -> list[str]:
    return [f"{t}.{k}" for t, k, _ in cases]


def _full_key(table: str, key: str) -> str:
    """The key as messages name it: wind model keys are ``wind.<key>``."""
    return f"wind.{key}" if table.startswith("wind.") else f"{table}.{key}"


def _doc(table: str, values: Any) -> dict[str, Any]:
    if table.startswith("wind."):
        return {"wind": {"model": table[5:], **values}}
    return {table: values}


def parse_all(doc: Any) -> None:
    """Every parser of a scenario document: the scenario, [ocp]/[solver], [design], [moo]."""
    sc = scenario_from_dict(doc)
    ocp_config(sc)
    design_box_from_config(sc.raw.get("design"))
    moo_config(sc)
    make_settings(sc, "ocp-nsga2")


def _config_error(doc: Any) -> str:
    """The message of the ConfigError ``doc`` raises (any other outcome fails)."""
    with pytest.raises(ConfigError) as e:
        parse_all(doc)
    msg = str(e.value)
    assert "\n" not in msg and msg.strip() == msg and msg
    return msg


# ----------------------------------------------------------------------------------------
# Bad values of one key
# ----------------------------------------------------------------------------------------

_FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=64)
_UNIT_CHARS = string.ascii_letters + "/*^-_"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _not_a_number_text(text: str) -> bool:
    parts = text.split()
    return len(parts) != 2 or not _is_number(parts[0])


def _bad_numbers(spec: Key) -> st.SearchStrategy[tuple[Any, str]]:
    """``(raw, fragment)``: a bad TOML value of a numeric key and the text of it the
    message must show."""
    unit = spec.unit or "-"
    dim = UNIT_TO_SI[unit][0]
    wrong_units = sorted(u for u, (d, _) in UNIT_TO_SI.items() if d != dim)
    shown = lambda raw: (raw, show_value(raw)[:40])  # noqa: E731
    options = [
        st.booleans().map(shown),
        st.lists(st.integers(-5, 5), max_size=3).map(shown),
        st.dictionaries(
            st.sampled_from(["val", "Value", "unit", "x"]), st.integers(0, 9), max_size=2
        ).map(shown),
        st.fixed_dictionaries({"value": st.text(max_size=5), "unit": st.just(unit)}).map(shown),
        st.sampled_from([math.nan, math.inf, -math.inf]).map(shown),
        st.tuples(_FLOATS, st.sampled_from(wrong_units)).map(lambda t: shown(f"{t[0]!r} {t[1]}")),
        st.tuples(_FLOATS, st.text(_UNIT_CHARS, min_size=1, max_size=8))
        .filter(lambda t: t[1] not in UNIT_TO_SI)
        .map(lambda t: shown(f"{t[0]!r} {t[1]}")),
        st.text(max_size=20).filter(_not_a_number_text).map(shown),
        st.sampled_from(["nan", "inf", "-inf"]).map(lambda v: (f"{v} {unit}", v)),
    ]
    if spec.kind == "int":
        if spec.lo is not None:
            options.append(st.integers(max_value=int(spec.lo) - 1).map(shown))
        if spec.hi is not None:
            options.append(st.integers(min_value=int(spec.hi) + 1).map(shown))
        lo = -1e6 if spec.lo is None else spec.lo
        hi = 1e6 if spec.hi is None else spec.hi
        options.append(st.floats(lo, hi).filter(lambda v: not v.is_integer()).map(shown))
    else:
        if spec.lo is not None:
            below = st.floats(
                max_value=spec.lo,
                exclude_max=not spec.lo_open,
                allow_nan=False,
                allow_infinity=False,
            )
            options.append(below.map(shown))
            if unit != "-":
                options.append(below.map(lambda v: (f"{v!r} {unit}", repr(v))))
        if spec.hi is not None:
            above = st.floats(
                min_value=spec.hi, exclude_min=True, allow_nan=False, allow_infinity=False
            )
            options.append(above.map(shown))
            if unit != "-":
                options.append(above.map(lambda v: (f"{v!r} {unit}", repr(v))))
    return st.one_of(options)


_NOT_STRINGS = st.one_of(
    st.integers(),
    _FLOATS,
    st.booleans(),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


@pytest.mark.parametrize(("table", "key", "spec"), NUMERIC, ids=_ids(NUMERIC))
@FAST
@given(data=st.data())
def test_numeric_key_bad_values(table, key, spec, data):
    raw, fragment = data.draw(_bad_numbers(spec))
    msg = _config_error(_doc(table, {key: raw}))
    assert _full_key(table, key) in msg, msg
    assert fragment in msg, msg
    assert spec.range_text() in msg, msg


@pytest.mark.parametrize(("table", "key", "spec"), CHOICES, ids=_ids(CHOICES))
@FAST
@given(raw=st.one_of(_NOT_STRINGS, st.text(max_size=15)))
def test_choice_key_bad_values(table, key, spec, raw):
    if raw in spec.choices:
        return
    msg = _config_error(_doc(table, {key: raw}))
    assert _full_key(table, key) in msg and show_value(raw)[:40] in msg, msg
    assert spec.range_text() in msg, msg


@pytest.mark.parametrize(("table", "key", "spec"), BOOLS + FREE_STR, ids=_ids(BOOLS + FREE_STR))
@FAST
@given(raw=_NOT_STRINGS)
def test_bool_and_string_keys_refuse_other_types(table, key, spec, raw):
    if spec.kind == "bool" and isinstance(raw, bool):
        return
    msg = _config_error(_doc(table, {key: raw}))
    assert _full_key(table, key) in msg and show_value(raw)[:40] in msg, msg
    assert ("true or false" if spec.kind == "bool" else "expected a string") in msg, msg


@FAST
@given(
    raw=st.one_of(
        st.text(max_size=12).filter(
            lambda s: s not in ("alpha0", "glide_slope") and _not_a_number_text(s)
        ),
        st.tuples(_FLOATS, st.sampled_from(["kg", "m", "furlong", "DEG", "s"])).map(
            lambda t: f"{t[0]!r} {t[1]}"
        ),
        st.floats(min_value=15.001, allow_infinity=True).map(lambda v: f"{v!r} deg"),
        st.floats(max_value=-1e-9, allow_infinity=True).map(lambda v: f"{v!r} deg"),
        st.just("nan deg"),
    )
)
def test_reference_angle_bad_strings(raw):
    msg = _config_error({"objective": {"reference_angle": raw}})
    assert "objective.reference_angle" in msg and show_value(raw)[:40] in msg
    assert "allowed" in msg


@pytest.mark.parametrize("table", list(SCHEMAS), ids=list(SCHEMAS))
@FAST
@given(name=st.text(min_size=1, max_size=12))
def test_unknown_keys_are_named(table, name):
    known = set(SCHEMAS[table])
    if table.startswith("wind"):  # [wind] alone is the default model's table
        known |= {"model", *SCHEMAS["wind.microburst"]}
    if name in known or (table == "solver" and name == "ipopt"):
        return
    msg = _config_error(_doc(table, {name: 1}))
    prefix = "wind" if table.startswith("wind") else table
    assert f"{prefix}.{key_text(name)}: unknown key" in msg, msg
    assert "allowed keys" in msg


@pytest.mark.parametrize("table", _TABLES, ids=_TABLES)
@FAST
@given(
    raw=st.one_of(
        st.integers(), st.text(max_size=8), st.booleans(), st.lists(st.integers(), max_size=3)
    )
)
def test_a_table_that_is_not_a_table(table, raw):
    msg = _config_error({table: raw})
    assert msg.startswith(f"{table}: expected a table"), msg
    assert show_value(raw)[:40] in msg


@FAST
@given(name=st.text(min_size=1, max_size=12).filter(lambda n: n not in _TABLES))
def test_unknown_tables_are_named(name):
    msg = _config_error({name: {}})
    assert msg.startswith(f"{key_text(name)}: unknown table"), msg


@pytest.mark.parametrize("name", ["ipopt", "fatrop"])
def test_solver_raw_options_must_be_a_table(name):
    msg = _config_error({"solver": {name: 3}})
    assert msg.startswith(f"solver.{name}:") and "3" in msg


_PAIRS = [
    ("ocp", "V_min", "V_max", "must be below"),
    ("moo", "w_min", "w_max", "must not exceed"),
    ("moo", "hv_J_min", "hv_J_max", "must be below"),
    ("aero", "n_max", "n_initial", "must be at least"),
    *[
        ("design", f"{n}_min", f"{n}_max", "must be below")
        for n in ("alpha0", "mach0", "theta0", "delta_e0")
    ],
]


@pytest.mark.parametrize(
    ("table", "first", "second", "words"), _PAIRS, ids=[f"{t}.{a}" for t, a, _, _ in _PAIRS]
)
@FAST
@given(data=st.data())
def test_inconsistent_pairs_name_both_keys_and_values(table, first, second, words, data):
    a, b = SCHEMAS[table][first], SCHEMAS[table][second]
    lo, hi = max(a.lo, b.lo), min(a.hi, b.hi)
    if table == "moo" and first.startswith("hv"):
        hi = min(hi, 1e9)  # keep the printed numbers short
    integers = a.kind == "int"
    x = data.draw(st.integers(int(lo), int(hi)) if integers else st.floats(lo, hi))
    y = data.draw(st.integers(int(lo), int(x)) if integers else st.floats(lo, x))
    if words == "must not exceed" and x == y:
        return
    values = {first: x, second: y}
    if words == "must be at least":  # n_max < n_initial
        if x == y:
            return
        values = {first: y, second: x}
    msg = _config_error(_doc(table, values))
    assert f"{table}.{first}: {words} {table}.{second}" in msg, msg
    assert f"{first} = " in msg and f"{second} = " in msg, msg


@pytest.mark.parametrize(("table", "key", "spec"), NUMERIC, ids=_ids(NUMERIC))
def test_range_ends_are_accepted(table, key, spec):
    prefix = "wind" if table.startswith("wind") else table
    factor = UNIT_TO_SI[spec.unit or "-"][1]
    ends = [v for v in (None if spec.lo_open else spec.lo, spec.hi) if v is not None]
    for end in ends:
        value = int(end) if spec.kind == "int" else end
        got = parse_table({key: value}, SCHEMAS[table], prefix)[key]
        assert got == pytest.approx(end * factor, rel=1e-12)
        if spec.unit not in (None, "-"):
            assert parse_table({key: f"{value!r} {spec.unit}"}, SCHEMAS[table], prefix)[
                key
            ] == pytest.approx(end * factor, rel=1e-12)
        try:  # the whole scenario: only a check across keys may refuse it
            parse_all(_doc(table, {key: value}))
        except ConfigError as exc:
            assert "out of range" not in str(exc) and "must" in str(exc), str(exc)


_LEAVES = st.one_of(
    st.integers(-(10**6), 10**6),
    _FLOATS,
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["3 deg", "140 kt", "1 kg", "nan", "1e999 m"]),
)
_VALUES = st.recursive(
    _LEAVES,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=6,
)
_ALL_KEYS = sorted({k for s in SCHEMAS.values() for k in s} | {"model", "ipopt", "junk"})


@settings(max_examples=150, deadline=None)
@given(
    doc=st.dictionaries(
        st.sampled_from([*_TABLES, "junk"]),
        st.one_of(_VALUES, st.dictionaries(st.sampled_from(_ALL_KEYS), _VALUES, max_size=4)),
        max_size=4,
    )
)
def test_any_document_parses_or_gives_one_config_error(doc):
    try:
        parse_all(doc)
    except ConfigError as exc:
        assert "\n" not in str(exc) and str(exc)


@FAST
@given(model=st.text(max_size=20).filter(lambda s: s != "jsbsim:737"))
def test_missing_aircraft_and_aero_files_are_found_before_any_work(model, tmp_path):
    msg = None
    try:
        scenario_from_dict(
            {"aircraft": {"model": model}, "aero": {"model": "analytic"}},
            source=str(tmp_path / "s.toml"),
        ).check_inputs()
    except ConfigError as exc:
        msg = str(exc)
    assert msg is not None and msg.startswith("aircraft.model:") and "\n" not in msg
    for source in ("datcom", "csv"):
        sc = scenario_from_dict({"aero": {"source": source, "file": "nowhere.out"}})
        with pytest.raises(ConfigError, match=r"^aero\.file: .*nowhere\.out"):
            sc.check_inputs()
    sc = scenario_from_dict({"aircraft": {"model": "x.toml"}, "aero": {"source": "jsbsim"}})
    with pytest.raises(ConfigError, match=r"^aircraft\.model:"):
        sc.check_inputs()


# ----------------------------------------------------------------------------------------
# TOML files
# ----------------------------------------------------------------------------------------


@FAST
@given(data=st.one_of(st.binary(max_size=40), st.text(max_size=40).map(str.encode)))
def test_any_file_loads_or_gives_one_line_naming_it(data, tmp_path):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    try:
        load_scenario(path)
    except ConfigError as exc:
        msg = str(exc)
        assert msg.startswith(str(path)) and "\n" not in msg, msg


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"[ocp]\nintervals = = 3\n", "line 2"),
        (b"[approach\n", "line 1"),
        (b'[approach]\nh0 = "300 m\n', "line 2"),
        (b"", "empty scenario file"),
        (b"# only a comment\n\n", "empty scenario file"),
        (b"\xff\xfe\x00garbage\x80", "not a TOML text file"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "not a TOML text file"),
        (b"name = 3\n", "name: unknown table"),
        (b"approach = 3\n", "approach: expected a table"),
    ],
)
def test_bad_files(tmp_path, content, words):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as e:
        load_scenario(path)
    msg = str(e.value)
    assert msg.startswith(str(path)) and words in msg and "\n" not in msg, msg


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ('[scenario]\nname = "x"\n\n[approach]\n# the start\nh0 = "5 m"\n', 6),
        ('[wind]\nmodel = "microburst"\n  "KW" = -3   # m/s\n', 3),
        ("[approach]\nh0 = 300\n[approch]\nh0 = 300\n", 3),
        ('[aero]\nsource = "csv"\n\nn_initial = 3\n', 4),
    ],
)
def test_key_errors_name_the_file_and_line(tmp_path, text, line):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_scenario(path)
    msg = str(e.value)
    assert msg.startswith(str(path)) and msg.endswith(f"(line {line})") and "\n" not in msg


def test_unreadable_paths(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_scenario(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="is a folder"):
        load_scenario(tmp_path)
    locked = tmp_path / "locked.toml"
    locked.write_text("[scenario]\nname = 'x'\n")
    locked.chmod(0)
    try:
        load_scenario(locked)  # root reads it anyway; others get one line
    except ConfigError as exc:
        assert str(exc).startswith(str(locked)) and "cannot read" in str(exc)
    finally:
        locked.chmod(0o644)
