"""What a guidance law measures in rough air: air-data errors and turbulence per flight.

A law flown in JSBSim sees a :class:`~ocp.validate.replay.Measurement`.  With ideal
sensors it is JSBSim's true state; with :class:`SensingModel` each flight draws

* a **bias** of the airspeed and of the angle-of-attack vane (constant over the flight,
  normal with ``*_bias_sigma``): a miscalibrated pitot-static system or vane;
* white **noise** on every sample of airspeed, angle of attack, pitch attitude and the
  inertial ground velocity (normal with ``*_noise_sigma``, at the law's 120 Hz rate);
* JSBSim's own **turbulence** (MIL-F-8785C Dryden) with a 20 ft wind speed uniform in
  ``turbulence_w20_kt`` (default 15-30 kt: the standard's light to moderate levels), and
  JSBSim's random seed, so the gusts are those of the draw in every method's flight.

The draw of flight ``index`` of Monte Carlo ``seed`` comes from its own generator
``default_rng([seed, index, SENSOR_STREAM])``: every method flies a draw with the same
sensors and gusts (paired comparisons), and the microburst draws are untouched.
The errors reach the law only; the flight's trajectory and its outcome are JSBSim's
true state.  The default sigmas are of the order of transport-category air-data
accuracy (airspeed within about 1 kt, vane within a few tenths of a degree).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ocp.config import UNIT_TO_SI
from ocp.validate.replay import ControlLaw, Measurement

__all__ = ["SENSOR_STREAM", "SensedLaw", "SensingModel", "SensorDraw"]

#: Third entry of the draw generator's seed: the sensor stream of a Monte Carlo draw.
SENSOR_STREAM = 7
#: Metres per second per knot.
KT = UNIT_TO_SI["kt"][1]


@dataclass(frozen=True)
class SensorDraw:
    """One flight's sensor errors and turbulence (SI units, radians).

    ``V_bias_mps`` and ``alpha_bias_rad`` are constant over the flight; the noise sigmas
    apply to every sample; ``turbulence_w20_mps`` is JSBSim's Dryden wind speed at 20 ft
    (0: smooth air) and ``jsbsim_seed`` its random seed; ``noise_seed`` seeds the noise.
    """

    V_bias_mps: float = 0.0
    alpha_bias_rad: float = 0.0
    V_noise_mps: float = 0.0
    alpha_noise_rad: float = 0.0
    theta_noise_rad: float = 0.0
    ground_speed_noise_mps: float = 0.0
    turbulence_w20_mps: float = 0.0
    jsbsim_seed: int = 0
    noise_seed: int = 0

    @property
    def ideal(self) -> bool:
        """No error and no turbulence (every field but the seeds zero)."""
        return all(
            getattr(self, name) == 0.0
            for name in self.__dataclass_fields__
            if name not in ("jsbsim_seed", "noise_seed")
        )

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class SensingModel:
    """The distribution of :class:`SensorDraw` over a Monte Carlo (see the module
    docstring); ``SensingModel.ideal_sensors()`` draws perfect sensors in smooth air."""

    V_bias_sigma_mps: float = 0.5
    alpha_bias_sigma_rad: float = math.radians(0.3)
    V_noise_sigma_mps: float = 0.3
    alpha_noise_sigma_rad: float = math.radians(0.2)
    theta_noise_sigma_rad: float = math.radians(0.05)
    ground_speed_noise_sigma_mps: float = 0.05
    turbulence_w20_kt: tuple[float, float] = (15.0, 30.0)

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            if name == "turbulence_w20_kt":
                continue
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and 0.0 <= v <= 5.0):
                raise ValueError(f"SensingModel.{name} = {v!r}: allowed [0, 5]")
        lo, hi = self.turbulence_w20_kt
        if not (0.0 <= lo <= hi <= 45.0):
            raise ValueError(
                f"SensingModel.turbulence_w20_kt = {self.turbulence_w20_kt!r}: need "
                "0 <= low <= high <= 45 kt"
            )

    @classmethod
    def ideal_sensors(cls) -> SensingModel:
        """Perfect air data, smooth air."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0))

    def draw(self, seed: int, index: int) -> SensorDraw:
        """The sensors of flight ``index`` of Monte Carlo ``seed``."""
        rng = np.random.default_rng([int(seed), int(index), SENSOR_STREAM])
        z = rng.standard_normal(2)
        lo, hi = self.turbulence_w20_kt
        w20 = float(rng.uniform(lo, hi)) * KT if hi > 0.0 else 0.0
        seeds = rng.integers(0, 2**31 - 1, size=2)
        return SensorDraw(
            V_bias_mps=float(z[0] * self.V_bias_sigma_mps),
            alpha_bias_rad=float(z[1] * self.alpha_bias_sigma_rad),
            V_noise_mps=self.V_noise_sigma_mps,
            alpha_noise_rad=self.alpha_noise_sigma_rad,
            theta_noise_rad=self.theta_noise_sigma_rad,
            ground_speed_noise_mps=self.ground_speed_noise_sigma_mps,
            turbulence_w20_mps=w20,
            jsbsim_seed=int(seeds[0]),
            noise_seed=int(seeds[1]),
        )


class SensedLaw:
    """A control law that sees the measurements through one flight's sensors
    (:class:`SensorDraw`): biased and noisy air data, noisy attitude and ground velocity.
    ``inner`` is the law itself (its statistics stay on it)."""

    def __init__(self, inner: ControlLaw, sensors: SensorDraw) -> None:
        self.inner = inner
        self.sensors = sensors
        self._rng = np.random.default_rng(sensors.noise_seed)

    def measure(self, m: Measurement) -> Measurement:
        """``m`` as the sensors report it."""
        s = self.sensors
        n = self._rng.standard_normal(5)
        return replace(
            m,
            V=m.V + s.V_bias_mps + s.V_noise_mps * n[0],
            alpha=m.alpha + s.alpha_bias_rad + s.alpha_noise_rad * n[1],
            theta=m.theta + s.theta_noise_rad * n[2],
            vx=m.vx + s.ground_speed_noise_mps * n[3],
            vh=m.vh + s.ground_speed_noise_mps * n[4],
        )

    def __call__(self, t: float, m: Measurement, u_ff: np.ndarray) -> tuple[float, float]:
        return self.inner(t, self.measure(m), u_ff)
