"""Shared fixtures: a fast derivative-model aircraft and the location of shared test data."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
EXAMPLE_AIRCRAFT = REPO / "ocp" / "data" / "example_aircraft.toml"

# A small, fast scenario for the multiobjective tests: 30 s through a short microburst,
# the symbolic 737 (no database build), 12 mesh intervals; pareto without the exact front
# (tests/moo/methods/test_exact_front.py runs it).  [moo] stays the last table: tests append
# keys to it.
TINY = """
[scenario]
name = "tiny"
[approach]
duration = "30 s"
dt = "0.5 s"
[aero]
model = "analytic"
[wind]
model = "microburst"
KW = "15 m/s"
X1 = "500 m"
XL = "2000 m"
[ocp]
intervals = 12
[moo]
exact_front = false
"""


@dataclass(frozen=True)
class UniformWind:
    """Spatially uniform wind (test helper): works on numbers and CasADi symbols."""

    Wx: float = 0.0
    Wh: float = 0.0

    def wind(self, x, h):
        return self.Wx + 0.0 * x, self.Wh + 0.0 * h


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    """Built aerodynamic databases and compiled models go to a folder of this test run,
    not the user's cache.  The workers of one run (pytest-xdist) share it, so that each
    database and model is built once: both caches write atomically and compile an object
    in one process at a time.  The models are compiled at ``-O0`` (the same arithmetic;
    several times faster to compile, slower to run: each compiled model of the suite runs
    a few solves), unless ``LANDING_OPT_JIT_FLAGS`` is set."""
    import os

    from ocp.solver.jit_cache import JIT_FLAGS_ENV

    old = os.environ.get("LANDING_OPT_CACHE")
    old_flags = os.environ.get(JIT_FLAGS_ENV)
    os.environ.setdefault(JIT_FLAGS_ENV, "-O0")
    if os.environ.get("PYTEST_XDIST_WORKER"):
        folder = tmp_path_factory.getbasetemp().parent / "landing-opt-cache"
        folder.mkdir(exist_ok=True)
    else:
        folder = tmp_path_factory.mktemp("landing-opt-cache")
    os.environ["LANDING_OPT_CACHE"] = str(folder)
    yield
    for name, value in (("LANDING_OPT_CACHE", old), (JIT_FLAGS_ENV, old_flags)):
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


@pytest.fixture(scope="session")
def example_aircraft():
    from ocp.model.aircraft import aircraft_from_toml

    return aircraft_from_toml(EXAMPLE_AIRCRAFT)


@pytest.fixture(scope="session")
def example_dyn(example_aircraft):
    from ocp.model.dynamics import LongitudinalDynamics

    return LongitudinalDynamics(example_aircraft)


def small_landing_ocp():
    """The default scenario's landing OCP on a small mesh (40 s, Hermite-Simpson 25, SX:
    no compiler needed) with its dynamics and trim: ``(scenario, dyn, trim, ocp)``."""
    from ocp.landing.problem import LandingOCP, LandingOptions
    from ocp.landing.recipe import trim_scenario
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.scenario import load_scenario
    from ocp.solver.collocation import HermiteSimpson
    from ocp.solver.nlp import SolverOptions

    sc = load_scenario()
    dyn = LongitudinalDynamics(sc.aircraft(), wind=sc.wind())
    trim = trim_scenario(sc, dyn)
    options = SolverOptions(symbolic="SX")
    ocp = LandingOCP(dyn, sc.objective, LandingOptions(duration=40.0), HermiteSimpson(25), options)
    return sc, dyn, trim, ocp
