"""Run folders record the version and the settings that wrote them; resuming one written
by another version or with other settings is refused in one line naming the difference,
before any work (resuming within one version and settings: tests/moo/studies/test_resume.py,
tests/moo/studies/test_guidance.py, tests/moo/studies/test_atlas.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import pytest

from moo.evaluations.atlas import AtlasSpec
from moo.evaluations.guidance import GuidanceSpec
from moo.evaluations.run_store import RunStore, StoreError
from moo.runtime import StampError, check_stamp, project_version, run_stamp
from moo.studies.runs import make_settings, resume_study
from moo.studies.settings import stamped_settings
from ocp.guidance.draws import MicroburstPrior
from ocp.guidance.nmpc import NMPCSettings
from ocp.scenario import load_scenario


@pytest.fixture(scope="module")
def scenario():
    return load_scenario()


def test_a_stamp_names_the_first_setting_that_differs() -> None:
    spec = AtlasSpec({"wind": {"KW": 10.0}}, "a.toml", {"KW": (5.0, 10.0)})
    stamp = run_stamp(spec)
    assert stamp["version"] == project_version() and stamp["settings"]["objective"] == "J"
    check_stamp("RUN", stamp, spec)  # the same settings: accepted
    other = AtlasSpec({"wind": {"KW": 12.0}}, "a.toml", {"KW": (5.0, 10.0)})
    with pytest.raises(StampError, match=r"scenario_doc\.wind\.KW was 10\.0, now 12\.0"):
        check_stamp("RUN", stamp, other)
    with pytest.raises(StampError, match="written by landing-opt 0.0.1, this is"):
        check_stamp("RUN", {**stamp, "version": "0.0.1"}, spec)
    with pytest.raises(StampError, match="records no landing-opt version"):
        check_stamp("RUN", None, spec)


def test_a_run_resumes_from_another_checkout_of_the_same_scenario() -> None:
    """Where the scenario file lies is not a setting; what it holds is."""
    spec = AtlasSpec({"wind": {"KW": 10.0}}, "/old/checkout/default.toml", {"KW": (5.0, 10.0)})
    stored = json.loads(json.dumps(run_stamp(spec)))  # as a run folder keeps it
    moved = AtlasSpec({"wind": {"KW": 10.0}}, "/new/clone/default.toml", {"KW": (5.0, 10.0)})
    check_stamp("RUN", stored, moved)
    assert run_stamp(moved)["settings_hash"] == stored["settings_hash"]
    changed = AtlasSpec({"wind": {"KW": 11.0}}, "/new/clone/default.toml", {"KW": (5.0, 10.0)})
    with pytest.raises(StampError, match=r"scenario_doc\.wind\.KW was 10\.0, now 11\.0"):
        check_stamp("RUN", stored, changed)


def _moo_run(folder: Path, scenario) -> Path:  # noqa: ANN001
    settings = make_settings(scenario, "eps-sweep", points=3)
    text = Path(scenario.source).read_text()
    RunStore.create(folder, settings.to_dict(), text, run_stamp(stamped_settings(settings))).close()
    return folder


def _set_stamp(folder: Path, **changes) -> None:  # noqa: ANN003
    with RunStore.open(folder) as st:
        st.set_meta("stamp", json.dumps({**st.stamp, **changes}))


def test_a_multiobjective_run_of_another_version_or_settings_is_not_resumed(
    tmp_path, scenario
) -> None:
    run = _moo_run(tmp_path / "run", scenario)
    _set_stamp(run, version="0.0.1")
    with pytest.raises(StoreError, match="written by landing-opt 0.0.1, this is"):
        resume_study(run, workers=1, plots=False)
    _set_stamp(run, version=project_version())
    raw = json.loads((run / "settings.json").read_text())
    (run / "settings.json").write_text(json.dumps({**raw, "sweep_points": 4}))
    with pytest.raises(StoreError, match=r"run\.sweep_points was 3, now 4"):
        resume_study(run, workers=1, plots=False)
    with RunStore.open(run, read_only=True) as st:
        assert st.count() == (0, 0) and not st.finished  # refused before any work


def test_the_command_line_refuses_it_in_one_line(tmp_path, scenario) -> None:
    run = _moo_run(tmp_path / "run", scenario)
    _set_stamp(run, version="0.0.1")
    code = "import sys; from moo.cli.app import main; sys.exit(main(sys.argv[1:]))"
    p = subprocess.run(
        [sys.executable, "-c", code, "sweep", "--resume", str(run)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "landing-opt 0.0.1" in p.stderr


def _atlas_folder(folder: Path, scenario, **meta) -> Path:  # noqa: ANN001, ANN003
    spec = AtlasSpec(dict(scenario.raw), str(scenario.source), {"KW": (5.0, 10.0)})
    folder.mkdir()
    doc = {
        "kind": "atlas",
        "scenario": spec.scenario_doc,
        "scenario_source": spec.scenario_source,
        "grid": {k: list(v) for k, v in spec.grid.items()},
        "objective": spec.objective,
        "boundary": spec.boundary,
        "stop_at_infeasible": spec.stop_at_infeasible,
        "stamp": run_stamp(spec),
    }
    (folder / "atlas.json").write_text(json.dumps({**doc, **meta}, default=str))
    return folder


def test_an_atlas_of_another_version_or_settings_is_not_resumed(tmp_path, scenario) -> None:
    from moo.studies.atlas import run_atlas

    other = _atlas_folder(tmp_path / "objective", scenario, objective="acc_max")
    with pytest.raises(ValueError, match="objective was 'J', now 'acc_max'"):
        run_atlas(None, other, resume=True)
    old = _atlas_folder(tmp_path / "old", scenario, stamp=None)
    with pytest.raises(ValueError, match="records no landing-opt version"):
        run_atlas(None, old, resume=True)
    assert not (other / "lines.jsonl").exists() and not (old / "lines.jsonl").exists()


def test_a_monte_carlo_of_another_version_or_settings_is_not_resumed(tmp_path, scenario) -> None:
    from moo.studies.guidance import run_montecarlo

    spec = GuidanceSpec(dict(scenario.raw), str(scenario.source), 0)
    meta = {
        "kind": "guidance-montecarlo",
        "stamp": run_stamp(spec),
        "seed": 0,
        "draws": 1,
        "methods": ["no-reaction"],
        "scenario": spec.scenario_doc,
        "scenario_source": spec.scenario_source,
        "prior": asdict(MicroburstPrior()),
        "nmpc": {**asdict(NMPCSettings()), "horizon_s": 21.0},
        "margin_s": 15.0,
        "sensing": asdict(spec.sensing),
        "nmpc_latency": spec.nmpc_latency,
    }
    run = tmp_path / "mc"
    run.mkdir()
    (run / "montecarlo.json").write_text(json.dumps(meta, default=str))
    with pytest.raises(ValueError, match=r"nmpc\.horizon_s was 20\.0, now 21\.0"):
        run_montecarlo(None, run, resume=True, workers=1)
    meta["stamp"] = {**meta["stamp"], "version": "0.0.1"}
    (run / "montecarlo.json").write_text(json.dumps(meta, default=str))
    with pytest.raises(ValueError, match="written by landing-opt 0.0.1"):
        run_montecarlo(None, run, resume=True, workers=1)
    assert sorted(p.name for p in run.iterdir()) == ["montecarlo.json"]  # nothing written
