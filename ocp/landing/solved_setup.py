"""What a solution reads of the setup that solved it: its OCP, its scenario and wind.

:class:`ocp.landing.recipe.LandingSetup` builds the OCP and solves it into a
:class:`ocp.landing.solution.LandingSolution`, which keeps the setup to re-simulate and
plot itself.  The solution names the setup by this protocol, so ``solution`` does not
import ``recipe`` back (not even for its annotations).
"""

from __future__ import annotations

from typing import Protocol

from ocp.landing.problem import LandingOCP
from ocp.model.wind_field import WindField
from ocp.scenario import Scenario

__all__ = ["SolvedFlight", "SolvedSetup"]


class SolvedFlight(Protocol):
    """The flight of a setup: the scenario and its wind field."""

    @property
    def scenario(self) -> Scenario: ...
    @property
    def wind(self) -> WindField: ...


class SolvedSetup(Protocol):
    """A setup that solved a landing OCP (:class:`ocp.landing.recipe.LandingSetup`)."""

    @property
    def ocp(self) -> LandingOCP: ...
    @property
    def flight(self) -> SolvedFlight: ...
