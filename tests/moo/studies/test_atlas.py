"""The survivability atlas: the grid syntax and its errors, the boundary, a small atlas
of the tiny scenario (physics: a stronger burst never helps; a strong one leaves no
feasible approach), resume after a kill, the same points on a process pool, and the
command line's bad input."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from moo.evaluations.atlas import AtlasPoint, parse_objective
from moo.studies.atlas import boundary
from moo.studies.wind_grid import parse_grid
from ocp.config import ConfigError
from ocp.landing.objective import Objective
from ocp.model.wind_models import KWMicroburst, OsegueraBowles
from tests.conftest import TINY

GRID = "KW=5:45:3,X1=300:900:2"
# The boundary NLP's KW (m/s) on GRID's lines X1 = 300 m and 900 m, as measured.
BOUNDARY_KW = (28.86, 39.27)


def test_grid_syntax_and_its_errors_name_the_part() -> None:
    g = parse_grid("KW=5:25:9,X1=0:3000:7,XL=1000:6000:6", KWMicroburst())
    assert g.names == ("KW", "X1", "XL") and g.shape == (9, 7, 6) and g.size == 378
    assert g.units == ("m/s", "m", "m")
    np.testing.assert_allclose(g.axes[0], np.linspace(5.0, 25.0, 9))
    lines = g.lines()
    assert len(lines) == 42 and all(len(ln) == 9 for ln in lines)
    assert [i[0] for i in lines[0]] == list(range(9))  # along KW, the continuation axis
    assert parse_grid("u_max=10:10:1", OsegueraBowles()).axes[0].tolist() == [10.0]
    for text, msg in [
        ("KW=5:25", "write name=start:stop:count"),
        ("KV=1:2:3", "'KV' is not a parameter of the 'microburst' wind model; allowed KW"),
        ("KW=5:25:0", "count 0 must be at least 1"),
        ("KW=-1:5:3", "KW = -1 outside the model's range [0, 100] m/s"),
        ("XL=0:100:2", "XL = 0 outside the model's range"),
        ("KW=a:2:2", "must be numbers"),
        ("", "empty"),
        ("KW=1:2:2,KW=1:2:2", "given twice"),
    ]:
        with pytest.raises(ConfigError, match=msg.replace("[", r"\[").replace("]", r"\]")):
            parse_grid(text, KWMicroburst())


def test_objectives() -> None:
    assert parse_objective("J") == Objective.j_only()
    assert parse_objective("acc_max") == Objective.acc_only()
    assert parse_objective("eps=2.5") == Objective.bound(2.5)
    for bad in ("eps=-1", "eps=x", "energy"):
        with pytest.raises(ConfigError, match="--objective"):
            parse_objective(bad)


def test_boundary_is_the_largest_feasible_value_per_line() -> None:
    g = parse_grid("KW=5:25:3,X1=0:1000:2", KWMicroburst())
    feas = {(0, 0): True, (1, 0): True, (2, 0): False, (0, 1): False, (1, 1): False, (2, 1): False}
    pts = [AtlasPoint(i, g.values(i), f, "s") for i, f in feas.items()]
    assert boundary(g, pts) == [
        {"X1_m": 0.0, "KW_max_mps": 15.0},
        {"X1_m": 1000.0, "KW_max_mps": None},
    ]


def test_a_point_says_whether_it_is_infeasible_or_its_solver_failed() -> None:
    from moo.evaluations.atlas import SKIPPED

    def point(feasible: bool, status: str) -> AtlasPoint:
        return AtlasPoint((0, 0), {}, feasible, status)

    assert point(True, "Solve_Succeeded").verdict == "feasible"
    assert point(False, "Infeasible_Problem_Detected").verdict == "infeasible"
    assert point(False, "Maximum_Iterations_Exceeded").verdict == "failed"
    assert point(False, "Restoration_Failed").verdict == "failed"
    assert point(False, f"{SKIPPED} (KW = 35: x)").verdict == "skipped"
    p = point(False, "Maximum_Iterations_Exceeded")
    assert AtlasPoint.from_json(p.to_json()) == p and p.to_json()["verdict"] == "failed"


def test_the_survivable_fraction_counts_every_grid_point(tmp_path) -> None:
    """A failed line's points count as points without a known approach."""
    from moo.studies.atlas import AtlasResult

    g = parse_grid("KW=5:25:3,X1=0:1000:2", KWMicroburst())
    solved = [AtlasPoint((k, 0), g.values((k, 0)), k < 2, "s") for k in range(3)]
    res = AtlasResult(tmp_path, g, tuple(solved), None, 3, 1.0, 1.0, 1, 1, (), 60.0)
    j = res.to_json()
    assert j["survivable_fraction"] == pytest.approx(2 / 6)  # not 2 / 3
    assert j["survivable_over"] == {
        "points": 6,
        "box": {"KW": [5.0, 25.0], "X1": [0.0, 1000.0]},
        "horizon_s": 60.0,
    }
    assert (j["infeasible"], j["solver_failed"]) == (0, 1)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from ocp.scenario import load_scenario

    path = tmp_path_factory.mktemp("atlas") / "tiny.toml"
    path.write_text(TINY)
    return load_scenario(str(path))


@pytest.fixture(scope="module")
def atlas(tiny, tmp_path_factory):
    from moo.studies.atlas import run_atlas

    out = tmp_path_factory.mktemp("atlas") / "run"
    return run_atlas(tiny, out, grid=GRID, workers=1)


def test_a_small_atlas_finds_the_boundary(atlas) -> None:
    j = atlas.to_json()
    for key in ("run_dir", "solves", "failed", "wall_s", "solves_per_s", "workers"):
        assert key in j
    assert j["solves"] == 6 and j["workers"] == 1 and j["solves_per_s"] > 0
    pts = {p.index: p for p in atlas.points}
    for x1 in (0, 1):
        weak, mid, strong = (pts[(k, x1)] for k in range(3))
        assert weak.feasible and mid.feasible and not strong.feasible
        assert strong.status == "Infeasible_Problem_Detected"
        assert weak.J < mid.J and weak.h_min_m > mid.h_min_m  # a stronger burst never helps
        assert min(weak.V_margin_mps, mid.V_margin_mps) >= -1e-6  # the airspeed bound holds
        assert mid.warm  # continued from the weaker point
    # the boundary NLP: between the strongest feasible and the weakest infeasible grid KW,
    # at its measured values within 1 %, the distance between the NLP's maximum and the
    # edge of the ordinary OCP's feasibility at X1 = 300 m (which lands at 1.001 x the
    # maximum and is infeasible at 1.01 x; test_the_boundary_nlp_maximum_is_the_edge)
    assert [b["X1_m"] for b in j["boundary"]] == [300.0, 900.0]
    for b, expected in zip(j["boundary"], BOUNDARY_KW, strict=True):
        assert b["KW_max_grid_mps"] == 25.0 and b["status"] == "Solve_Succeeded"
        assert b["at_bound"] is False  # an edge inside the search range
        assert 25.0 <= b["KW_max_mps"] < 45.0
        assert b["KW_max_mps"] == pytest.approx(expected, rel=0.01)
    assert j["survivable_fraction"] == pytest.approx(4 / 6)
    assert (atlas.run_dir / "atlas.png").stat().st_size > 20_000


def test_the_boundary_nlp_maximum_is_a_feasible_approach(atlas, tiny) -> None:
    """Re-solved as an ordinary landing OCP just below the boundary NLP's KW, the
    approach exists (the maximum satisfies the landing's constraints)."""
    from ocp.landing.recipe import build_landing_ocp

    setup = build_landing_ocp(tiny, wind_params=("KW", "X1"))
    for b in atlas.to_json()["boundary"]:
        kw = b["KW_max_mps"] * (1.0 - 1e-3)
        res = setup.ocp.solve(
            setup.params(objective=Objective.j_only(), wind_values={"KW": kw, "X1": b["X1_m"]})
        )
        assert res.success, (b, res.status)


@pytest.mark.parametrize(
    "line",
    [
        0,
        pytest.param(
            1,
            marks=pytest.mark.xfail(
                strict=True,
                reason="at X1 = 900 m the boundary NLP stops at a local maximum (39.3 m/s): "
                "the ordinary landing OCP from its default guess lands at 1.03 x and "
                "1.05 x that KW and up to 43 m/s",
            ),
        ),
    ],
)
def test_the_boundary_nlp_maximum_is_the_edge(atlas, tiny, line) -> None:
    """Just above the boundary NLP's KW no approach exists: the ordinary landing OCP fails
    at 1.01 x the maximum and IPOPT proves it locally infeasible at 1.03 x."""
    from ocp.landing.recipe import build_landing_ocp

    setup = build_landing_ocp(tiny, wind_params=("KW", "X1"))
    b = atlas.to_json()["boundary"][line]
    for factor in (1.01, 1.03):
        kw = b["KW_max_mps"] * factor
        res = setup.ocp.solve(
            setup.params(objective=Objective.j_only(), wind_values={"KW": kw, "X1": b["X1_m"]})
        )
        assert not res.success, (factor, b)
    assert res.status == "Infeasible_Problem_Detected", (b, res.status)


def _same(a, b) -> None:
    assert [p.index for p in a] == [p.index for p in b]
    for p, q in zip(a, b, strict=True):
        assert p.feasible == q.feasible and p.status == q.status
        if p.feasible:
            assert p.J == pytest.approx(q.J, rel=1e-9) and p.acc_max == pytest.approx(q.acc_max)


def test_a_killed_atlas_resumes_to_the_same_points(atlas, tmp_path) -> None:
    from moo.studies.atlas import run_atlas

    src = atlas.run_dir
    rows = (src / "lines.jsonl").read_text().splitlines()
    for name in ("atlas.json",):
        (tmp_path / name).write_text((src / name).read_text())
    (tmp_path / "lines.jsonl").write_text(rows[0] + "\n" + rows[1][:50])  # torn mid-line
    res = run_atlas(None, tmp_path, resume=True, workers=1)
    assert res.solves_new == 3
    _same(res.points, atlas.points)
    with pytest.raises(ConfigError, match="grid is fixed"):
        run_atlas(None, tmp_path, grid=GRID, resume=True)


@pytest.mark.slow
def test_a_process_pool_gives_the_same_points(atlas, tiny, tmp_path) -> None:
    from moo.studies.atlas import run_atlas

    res = run_atlas(tiny, tmp_path / "pool", grid=GRID, workers=2)
    assert res.workers == 2
    _same(res.points, atlas.points)


def test_bad_atlas_input_is_one_line_and_status_2(tmp_path) -> None:
    import subprocess
    import sys

    code = "import sys; from moo.cli.app import main; sys.exit(main(sys.argv[1:]))"
    for grid, msg in [("KW=5:25", "write name=start:stop:count"), ("KW=1:200:3", "outside")]:
        p = subprocess.run(
            [sys.executable, "-c", code, "atlas", "--grid", grid, "--out", str(tmp_path / "r")],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert p.returncode == 2 and msg in p.stderr and len(p.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "r").exists()


def test_a_warm_start_over_its_iteration_cap_is_retried_from_the_guess(tiny, monkeypatch):
    """With the warm cap at one iteration every continuation step is abandoned and solved
    again from the default guess: the points are the cold solves' own, and their cost
    counts both attempts."""
    import moo.evaluations.atlas as at
    from moo.studies.wind_grid import parse_grid

    g = parse_grid("KW=5:15:2,X1=300:300:1", tiny.wind())
    grid = {n: tuple(float(v) for v in a) for n, a in zip(g.names, g.axes, strict=True)}
    spec = at.AtlasSpec(dict(tiny.raw), str(tiny.source), grid, "J", False)
    task = at.AtlasTask(0, tuple(g.lines()[0]))
    monkeypatch.setattr(at, "WARM_MAX_ITER", 1)
    line = at.solve_line(spec, task)
    assert line.ok, line.status
    first, second = line.points
    assert not first.warm and not second.warm  # the step was not kept warm
    setup = at.atlas_setup(spec)
    cold = setup.ocp.solve(
        setup.params(objective=Objective.j_only(), wind_values=spec.values(second.index))
    )
    assert second.feasible and cold.success
    assert second.iterations == cold.iterations + 1  # the abandoned warm iteration counted
    assert second.J == pytest.approx(at._point(setup, second.index, {}, cold, False).J, rel=1e-9)
    monkeypatch.setattr(at, "WARM_MAX_ITER", 1000)
    assert at.solve_line(spec, task).points[1].warm  # an ordinary cap keeps the step warm


def test_a_failed_solve_is_retried_from_the_still_air_optimum(tiny, monkeypatch) -> None:
    """A point whose solve from the guess stops without a verdict (here made to look like
    an iteration limit) gets another start before it counts as without an approach."""
    import moo.evaluations.atlas as at
    from moo.studies.wind_grid import parse_grid

    g = parse_grid("KW=10:10:1,X1=300:300:1", tiny.wind())
    grid = {n: tuple(float(v) for v in a) for n, a in zip(g.names, g.axes, strict=True)}
    spec = at.AtlasSpec(dict(tiny.raw), str(tiny.source), grid, "J", False)
    setup = at.atlas_setup(spec)
    cls = type(setup.ocp)
    real, calls = cls.solve, []

    def first_gives_up(self, params, warm=None, **kw):
        res = real(self, params, warm, **kw)
        calls.append(res)
        if len(calls) == 1:
            return replace(res, success=False, status="Maximum_Iterations_Exceeded")
        return res

    monkeypatch.setattr(cls, "solve", first_gives_up)
    (point,) = at.solve_line(spec, at.AtlasTask(0, tuple(g.lines()[0]))).points
    assert len(calls) == 3  # the given-up solve, the still-air one, the continued one
    assert point.feasible and point.attempts == 2 and point.warm
    assert point.iterations == sum(c.iterations for c in calls)
    calm = setup.ocp.unpack(calls[1].params)
    assert calm.wind_scale == 0.0 and setup.ocp.unpack(calls[2].params).wind_scale == 1.0


def test_stop_at_infeasible_skips_the_stronger_points_and_says_so(atlas, tiny, tmp_path):
    """A line ends at its first point without an approach; the stronger points are
    recorded unsolved, counted apart, and the full atlas agrees that they are infeasible."""
    from moo.evaluations.atlas import SKIPPED
    from moo.studies.atlas import run_atlas

    res = run_atlas(
        tiny,
        tmp_path / "stop",
        grid="KW=5:45:5,X1=300:300:1",
        workers=1,
        with_boundary=False,
        stop_at_infeasible=True,
    )
    kw = {p.values["KW"]: p for p in res.points}
    assert [kw[k].feasible for k in (5.0, 15.0, 25.0)] == [True, True, True]
    assert not kw[35.0].feasible and kw[35.0].iterations > 0  # solved: no approach
    assert kw[45.0].status.startswith(SKIPPED) and "KW = 35" in kw[45.0].status
    assert kw[45.0].iterations == 0 and not kw[45.0].feasible
    j = res.to_json()
    assert (j["solves"], j["failed"], j["skipped"], j["points"]) == (4, 1, 1, 5)
    assert res.solves_new == 4
    full = {(p.values["KW"], p.values["X1"]): p for p in atlas.points}
    assert not full[(45.0, 300.0)].feasible  # solved in the full atlas: infeasible too
    with pytest.raises(ValueError, match="do not give --stop-at-infeasible"):
        run_atlas(None, atlas.run_dir, resume=True, stop_at_infeasible=True)


def test_the_figure_slices_where_asked_and_a_bad_slice_is_one_line(tmp_path) -> None:
    import subprocess
    import sys

    from moo.figures.atlas import plot_atlas

    g = parse_grid("KW=5:25:3,X1=0:3000:2,XL=1000:3000:3", KWMicroburst())
    assert g.slice_index(None) == (1,)
    assert g.slice_index("XL=1000") == (0,) and g.slice_index(" XL = 3000 ") == (2,)
    for bad, msg in [
        ("XL=1500", "not on the grid"),
        ("KW=5", "after the first two"),
        ("XL", "write NAME=VALUE"),
    ]:
        with pytest.raises(ConfigError, match=msg):
            g.slice_index(bad)
    # the plane shown: only the chosen XL's points, named in the title
    pts = [
        AtlasPoint(ix, g.values(ix), feasible=ix[0] < 2, status="Solve_Succeeded", J=1.0 + ix[2])
        for ix in g.index_points()
    ]
    fig = plot_atlas(g, pts, tmp_path / "a.png", fixed=g.slice_index("XL=1000"))
    assert "XL = 1000" in fig._suptitle.get_text()
    # on the command line: one line, status 2, no run folder
    code = "import sys; from moo.cli.app import main; sys.exit(main(sys.argv[1:]))"
    p = subprocess.run(
        [sys.executable, "-c", code, "atlas", "--grid", "KW=5:25:3,X1=0:3000:2,XL=1000:3000:3"]
        + ["--slice", "XL=1500", "--out", str(tmp_path / "r")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 2 and "not on the grid" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()
