"""Scenario: aircraft, approach, wind and objective, read from one TOML file.

A scenario file has the tables ``[aircraft]``, ``[approach]``, ``[wind]`` and
``[objective]`` (later issues add ``[aero]``, ``[ocp]`` and ``[solver]``).  Every key has a
default, a unit and a range (see ``docs/scenario.md``); the built-in default scenario is
``ocp/data/default_scenario.toml``.  Errors name the file, the key, the value and the
allowed range, in one line.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ocp.config import ConfigError, Key, load_toml, parse_table
from ocp.model.aircraft import Aircraft, aircraft_from_toml, default_aircraft
from ocp.model.objectives import ObjectiveSpec

__all__ = [
    "ApproachSpec",
    "Scenario",
    "load_scenario",
    "default_scenario_path",
    "scenario_from_dict",
]

_APPROACH_KEYS = {
    "airspeed": Key(140.0, "kt", 60.0, 400.0, doc="true airspeed of the trimmed approach"),
    "glide_slope": Key(3.0, "deg", 0.0, 10.0, doc="glide-path angle, descending positive"),
    "h0": Key(300.0, "m", 10.0, 3000.0, doc="initial altitude above the runway"),
    "x0": Key(0.0, "m", -1e5, 1e5, doc="initial along-track position"),
    "duration": Key(60.0, "s", 1.0, 600.0, doc="simulated / optimized time horizon"),
    "dt": Key(0.1, "s", 0.001, 5.0, doc="output sample time of simulations"),
}
_OBJECTIVE_KEYS = {
    "reference_angle": Key(
        "glide_slope",
        kind="str",
        doc="'alpha0' (the paper), 'glide_slope', or a number of degrees as '3.5 deg'",
    ),
    "w_distance": Key(2.0, "-", 0.0, 1e6, doc="weight of the squared distance, 1/m^2"),
    "w_elevator": Key(0.04, "-", 0.0, 1e6, doc="weight of the elevator term, 1/deg^2"),
    "w_terminal": Key(100.0, "-", 0.0, 1e9, doc="weight of the final path-angle term"),
}
_AERO_KEYS = {
    "model": Key(
        "kriging",
        kind="str",
        choices=("kriging", "analytic"),
        doc="'kriging': the Kriging database of an exact source; 'analytic': the "
        "aircraft's own symbolic model",
    ),
    "source": Key("jsbsim", kind="str", choices=("jsbsim", "datcom", "csv")),
    "file": Key("", kind="str", doc="DATCOM output or CSV table for those sources"),
    "n_initial": Key(30, "-", 4, 2000, kind="int", doc="initial Latin-hypercube samples"),
    "n_max": Key(60, "-", 4, 5000, kind="int", doc="sample budget of the adaptive infill"),
    "seed": Key(0, "-", 0, 2**31 - 1, kind="int"),
    "cache": Key(True, kind="bool", doc="reuse the user cache of built databases"),
}
_AIRCRAFT_KEYS = {
    "model": Key("jsbsim:737", kind="str", doc="'jsbsim:737' or a path to an aircraft TOML"),
}


@dataclass(frozen=True)
class ApproachSpec:
    """The trimmed approach the simulation starts from (SI units, radians).

    Attributes
    ----------
    airspeed
        True airspeed, m/s.
    glide_slope
        Glide-path angle, rad, descending positive (0.0524 for 3 deg).
    h0, x0
        Initial altitude and along-track position, m.
    duration
        Time horizon, s.
    dt
        Output sample time, s.
    """

    airspeed: float = 140.0 * 1852.0 / 3600.0
    glide_slope: float = np.radians(3.0)
    h0: float = 300.0
    x0: float = 0.0
    duration: float = 60.0
    dt: float = 0.1

    @property
    def time_grid(self) -> np.ndarray:
        """Output times, s."""
        n = int(round(self.duration / self.dt))
        return np.linspace(0.0, n * self.dt, n + 1)


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one landing problem (except the solution method).

    Attributes
    ----------
    name
        Display name.
    aircraft_model
        ``"jsbsim:737"`` or the path of a user aircraft TOML.
    approach
        Initial trimmed approach.
    wind_table
        The ``[wind]`` table as read (model name and parameters).
    objective
        Weights and reference angle of J (``reference_angle=None``: alpha(0)).
    source
        File the scenario came from.
    raw
        The parsed TOML document (written to run folders as the config used).
    """

    name: str
    aircraft_model: str
    approach: ApproachSpec
    wind_table: Mapping[str, Any]
    objective: ObjectiveSpec
    source: str = ""
    raw: Mapping[str, Any] = field(default_factory=dict)
    aero: Mapping[str, Any] = field(default_factory=dict)

    def base_aircraft(self) -> Aircraft:
        """The scenario's aircraft with its own (symbolic) aerodynamic model."""
        if self.aircraft_model == "jsbsim:737":
            return default_aircraft()
        path = Path(self.aircraft_model)
        if not path.is_absolute() and self.source:
            path = Path(self.source).parent / path
        return aircraft_from_toml(path)

    def aircraft(self, progress: Any = None) -> Aircraft:
        """The aircraft that flies the scenario: with the Kriging aerodynamic database when
        ``[aero] model = "kriging"`` (built once, then read from the user cache), else with
        its own symbolic model.  The database's box is in ``metadata["aero_box"]``."""
        base = self.base_aircraft()
        if self.aero.get("model", "kriging") == "analytic":
            return base
        db = self.database(progress=progress)
        from dataclasses import replace

        from ocp.aero.database import database_aircraft

        ac = database_aircraft(base, db)
        return replace(ac, metadata={**dict(ac.metadata), "aero_box": db.box})

    def database(self, progress: Any = None):
        """The Kriging aerodynamic database of the ``[aero]`` table (cached)."""
        from ocp.aero.database import get_database, make_source

        a = self.aero
        if a["source"] == "jsbsim" and self.aircraft_model != "jsbsim:737":
            raise ConfigError(
                "aero.source: 'jsbsim' samples the JSBSim 737, but aircraft.model is "
                f"{self.aircraft_model!r}; use source 'datcom' or 'csv' with a file, or "
                "aero.model = 'analytic'"
            )
        file = a["file"] or None
        if file is not None and not Path(file).is_absolute() and self.source:
            file = str(Path(self.source).parent / file)
        try:
            source, box = make_source(a["source"], file)
        except ValueError as exc:
            raise ConfigError(f"aero.file: {exc}") from None
        return get_database(
            source,
            n_initial=a["n_initial"],
            n_max=a["n_max"],
            seed=a["seed"],
            box=box,
            cache=a["cache"],
            progress=progress,
        )

    def wind(self):
        """Build the scenario's wind field."""
        from ocp.model.wind import wind_from_config

        return wind_from_config(dict(self.wind_table), prefix="wind")


def _reference_angle(value: str, glide_slope: float) -> float | None:
    if value == "alpha0":
        return None
    if value == "glide_slope":
        return glide_slope
    parts = value.split()
    try:
        number = float(parts[0])
    except (ValueError, IndexError):
        number = None
    if number is None or len(parts) != 2 or parts[1] not in ("deg", "rad"):
        raise ConfigError(
            f"objective.reference_angle: value {value!r} not allowed; "
            "allowed: 'alpha0', 'glide_slope' or '<number> deg'"
        )
    angle = np.radians(number) if parts[1] == "deg" else number
    if not 0.0 <= angle <= np.radians(15.0):
        raise ConfigError(
            f"objective.reference_angle: value {value!r} out of range; allowed [0, 15] deg"
        )
    return float(angle)


_TABLES = (
    "scenario", "aircraft", "approach", "wind", "objective", "aero", "ocp", "solver", "design",
    "moo",
)


def scenario_from_dict(doc: Mapping[str, Any], source: str = "") -> Scenario:
    """Validate a parsed scenario document; see :func:`load_scenario`."""
    unknown = sorted(set(doc) - set(_TABLES))
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown table (allowed: {', '.join(_TABLES)})")
    meta = parse_table(doc.get("scenario"), {"name": Key("scenario", kind="str")}, "scenario")
    ac = parse_table(doc.get("aircraft"), _AIRCRAFT_KEYS, "aircraft")
    ap = parse_table(doc.get("approach"), _APPROACH_KEYS, "approach")
    ob = parse_table(doc.get("objective"), _OBJECTIVE_KEYS, "objective")
    approach = ApproachSpec(**ap)
    objective = ObjectiveSpec(
        reference_angle=_reference_angle(ob["reference_angle"], approach.glide_slope),
        w_distance=ob["w_distance"],
        w_elevator=ob["w_elevator"],
        w_terminal=ob["w_terminal"],
    )
    aero = parse_table(doc.get("aero"), _AERO_KEYS, "aero")
    if aero["n_max"] < aero["n_initial"]:
        raise ConfigError("aero.n_max: must be at least aero.n_initial")
    wind_table = dict(doc.get("wind", {"model": "none"}))
    scenario = Scenario(
        name=meta["name"],
        aircraft_model=ac["model"],
        approach=approach,
        wind_table=wind_table,
        objective=objective,
        source=source,
        raw=dict(doc),
        aero=aero,
    )
    scenario.wind()  # validate the wind table now, not at first use
    return scenario


def default_scenario_path() -> Path:
    """Path of the built-in default scenario file."""
    return Path(str(resources.files("ocp") / "data" / "default_scenario.toml"))


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Load a scenario TOML (the built-in default when ``path`` is ``None``).

    Raises
    ------
    ConfigError
        One line naming the file, the key, the value and the allowed range.
    """
    path = default_scenario_path() if path is None else Path(path)
    try:
        return scenario_from_dict(load_toml(path), source=str(path))
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
