"""ISA values against the standard table; J and acc_max on hand-computable trajectories."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.model import atmosphere as isa
from ocp.model.dynamics import OUTPUT_NAMES
from ocp.model.objectives import ObjectiveSpec, objectives
from ocp.model.trajectory import Trajectory


def test_isa_against_standard_table():
    # ICAO standard atmosphere: sea level and 11 km.
    assert isa.density(0.0) == pytest.approx(1.225, abs=5e-4)
    assert isa.pressure(11000.0) == pytest.approx(22632.0, rel=1e-3)
    assert isa.temperature(11000.0) == pytest.approx(216.65, abs=1e-9)
    assert isa.speed_of_sound(0.0) == pytest.approx(340.29, abs=0.01)
    assert isa.density(1000.0) == pytest.approx(1.1117, abs=5e-4)


def test_isa_symbolic_equals_numeric():
    h = ca.SX.sym("h")
    f = ca.Function("rho", [h], [isa.density(h), isa.speed_of_sound(h)])
    hs = np.array([0.0, 350.0, 4000.0])
    rho, a = (np.asarray(v).ravel() for v in f(hs.reshape(1, -1)))
    np.testing.assert_allclose(rho, isa.density(hs), rtol=1e-14)
    np.testing.assert_allclose(a, isa.speed_of_sound(hs), rtol=1e-14)


def _traj(t, x, h, vx, vh, de, acc_x, acc_z):
    n = t.size
    states = np.column_stack([x, h, vx, vh, np.zeros(n), np.zeros(n), np.zeros(n)])
    controls = np.column_stack([de, np.zeros(n)])
    out = np.zeros((n, len(OUTPUT_NAMES)))
    out[:, OUTPUT_NAMES.index("acc_x")] = acc_x
    out[:, OUTPUT_NAMES.index("acc_z")] = acc_z
    out[:, OUTPUT_NAMES.index("acc")] = np.hypot(acc_x, acc_z)
    out[:, OUTPUT_NAMES.index("alpha")] = 0.07
    return Trajectory(t, states, controls, out)


def test_J_of_a_constant_offset_and_acc_max():
    # Level flight 10 m above a horizontal reference line (a0 = 0) for 20 s, elevator
    # 1 deg away from its reference: L = 2*10^2 + 0.04*1^2 = 200.04, J = 20 * 200.04.
    t = np.linspace(0.0, 20.0, 201)
    x = 70.0 * t
    h = np.full_like(t, 310.0)
    h[0] = 300.0  # reference line through the initial point (x0, h0) = (0, 300)
    h[1:] = 310.0
    de = np.full_like(t, np.radians(-7.0))
    traj = _traj(t, x, h, 70 + 0 * t, 0 * t, de, 3.0 + 0 * t, 4.0 + 0 * t)
    o = objectives(
        traj, ObjectiveSpec(reference_angle=0.0, w_terminal=0.0), delta_e0=np.radians(-8.0)
    )
    expected = 200.04 * 20.0 - 0.5 * 0.1 * 200.0  # trapezoid: first sample has zero offset
    assert o.J == pytest.approx(expected, rel=1e-9)
    assert o.acc_max == pytest.approx(5.0)
    assert o.max_glide_dev_m == pytest.approx(10.0)


def test_J_reference_line_descends_at_a0_and_default_is_alpha0():
    t = np.linspace(0.0, 10.0, 11)
    a0 = np.radians(3.0)
    x = 70.0 * np.cos(a0) * t
    h = 300.0 - 70.0 * np.sin(a0) * t
    traj = _traj(t, x, h, 70 * np.cos(a0) + 0 * t, -70 * np.sin(a0) + 0 * t, 0 * t, 0 * t, 0 * t)
    on_line = objectives(traj, ObjectiveSpec(reference_angle=a0))
    assert on_line.J == pytest.approx(0.0, abs=1e-9)
    paper = objectives(traj, ObjectiveSpec())  # a0 = alpha(0) = 0.07 rad
    assert paper.reference_angle == pytest.approx(0.07)
    assert paper.J > 100.0
