"""``moo.run_study`` returns a typed ``StudyResult`` (X, F, the front, the records), still a
mapping of the run's summary; its method names are the registry's and the CLI's."""

from __future__ import annotations

import json

import numpy as np
import pytest

import moo
import moo.cli.app
from moo.cli.runs import COMMAND_METHODS, METHOD_ALIASES
from moo.methods.registry import METHOD_REGISTRY, METHODS
from moo.metrics.fronts import pareto_mask
from ocp.config import ConfigError
from tests.conftest import TINY


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("scen") / "tiny.toml"
    path.write_text(TINY)
    return path  # run_study takes the scenario or its file


@pytest.fixture(scope="module")
def sweep(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "eps"
    return moo.run_study(tiny, "eps-sweep", out, plots=False, evaluations=4)


def test_run_study_returns_a_typed_result(sweep):
    r = sweep
    assert isinstance(r, moo.StudyResult) and r.method == "eps-sweep"
    assert r.status == "finished" and r.finished and r.evaluations == len(r.records) == 4
    assert r.design_names == ("alpha0", "mach0", "theta0", "delta_e0", "w")  # pareto.csv's
    assert r.X.shape == (4, 5) and r.F.shape == (4, 2) and r.success.all()
    for row, x, f in zip(r.records, r.X, r.F, strict=True):
        np.testing.assert_array_equal(x, row.x)
        assert tuple(f) == (row.J, row.acc_max)
    assert set(r.front) == set(np.flatnonzero(pareto_mask(r.F)))
    assert np.all(np.diff(r.front_F[:, 0]) >= 0)  # sorted by J
    assert r.front_X.shape == (r.front.size, 5) and len(r.front_records) == r.front.size
    assert (r.run_dir / "evaluations.sqlite").is_file()
    with pytest.raises(AttributeError):
        r.method = "other"  # frozen


def test_the_result_is_still_the_summary_mapping(sweep):
    r = sweep
    saved = json.loads((r.run_dir / "summary.json").read_text())
    assert dict(r) == r.to_json() == saved
    assert r["n_pareto"] == r.front.size and r["method"] == "eps-sweep"
    assert r.hypervolume == r["hypervolume"] and "evaluations_total" in r


def test_an_unknown_method_is_one_error_listing_the_allowed(tiny, tmp_path):
    with pytest.raises(ConfigError, match="unknown; allowed ocp-nsga2, eps-sweep") as exc:
        moo.run_study(tiny, "nsga3", tmp_path / "x")
    assert all(m in str(exc.value) for m in METHODS)
    assert not (tmp_path / "x").exists()


def test_cli_and_python_share_the_registry_names():
    by_command = {m: c for c, ms in COMMAND_METHODS.items() for m in ms}
    assert tuple(sorted(by_command)) == tuple(sorted(METHODS))
    assert by_command == {m.name: m.command for m in METHOD_REGISTRY.values()}
    assert set(METHOD_ALIASES.values()) <= set(METHODS)


@pytest.mark.parametrize("command", sorted(COMMAND_METHODS))
def test_help_lists_the_registry_names(command, capsys):
    with pytest.raises(SystemExit):
        moo.cli.app.main([command, "--help"])
    text = capsys.readouterr().out
    assert all(m in text for m in COMMAND_METHODS[command])


def test_cli_sweep_by_registry_name(tmp_path, capsys):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY)
    argv = ["sweep", str(scen), "--method", "weighted-sweep", "--evaluations", "2"]
    code = moo.cli.app.main([*argv, "--out", str(tmp_path / "w"), "--json", "--no-progress"])
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == 0 and s["method"] == "weighted-sweep"
