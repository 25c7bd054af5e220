"""JSBSimAeroSource: JSBSim as the exact source, against the symbolic 737 model.

Its cost per point (target < 1 ms) is measured by benchmarks/bench_surrogate_timing.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ocp.aero.base import AeroSource
from ocp.aero.jsbsim_source import DEFAULT_BOX, JSBSimAeroSource
from ocp.jsbsim.b737 import load_jsbsim_737
from ocp.jsbsim.fdm import FT


@pytest.fixture(scope="module")
def src() -> JSBSimAeroSource:
    return JSBSimAeroSource()


@pytest.fixture(scope="module")
def ac():
    return load_jsbsim_737()


def _points(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = DEFAULT_BOX.lower + rng.random(3) * (DEFAULT_BOX.upper - DEFAULT_BOX.lower)
        if all(abs(x[0] - k) > 0.04 for k in (0.0, 0.23, 0.26)) and abs(x[2]) > 0.02:
            out.append(x)
    return np.array(out)


def test_protocol_and_box(src):
    assert isinstance(src, AeroSource)
    assert src.box.alpha == pytest.approx((math.radians(-8), math.radians(16)))
    with pytest.raises(ValueError, match="outside the box"):
        src.evaluate(np.array([[0.05, 0.5, 0.0]]))
    with pytest.raises(ValueError, match="shape"):
        src.evaluate(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="h_agl_m"):
        JSBSimAeroSource(h_agl_m=-1.0)


def test_source_matches_symbolic_model(src, ac):
    X = _points(20, 5)
    r = src.evaluate(X)
    CL, CD, Cm = ac.aero(X[:, 0], X[:, 1], X[:, 2], 0.0, 0.0, src.h_agl_m)
    np.testing.assert_allclose(r["CL"], CL, atol=1e-6)
    np.testing.assert_allclose(r["CD"], CD, atol=1e-6)
    np.testing.assert_allclose(r["Cm"], Cm, atol=1e-6)


def test_static_coefficient_independent_of_history(src):
    """alphadot and cl-squared left by the previous point must not leak into the next."""
    X = _points(8, 9)
    fwd = src.evaluate(X)
    back = src.evaluate(X[::-1])
    for k in ("CL", "CD", "Cm"):
        np.testing.assert_allclose(back[k][::-1], fwd[k], rtol=0, atol=1e-12)
    # the raw JSBSim moment does carry an alphadot term after run_ic: the correction matters
    src.evaluate(X[:1])
    assert src.fdm["aero/alphadot-rad_sec"] != 0.0


def test_dynamic_derivatives_match_jsbsim(src):
    d = src.dynamic_derivatives()
    assert d["CLq"] == 0.0 and d["CLadot"] == 0.0
    fdm = src.fdm
    from ocp.jsbsim.fdm import set_initial_state

    m = []
    for q in (0.0, 0.04):
        set_initial_state(fdm, 1500 * FT, 0.0, 0.08, 0.08, q, mach=0.2, delta_e_rad=0.0)
        m.append(fdm["aero/coefficient/Cmq"])
    qsc = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/cbarw-ft"]
    q_hat = 0.04 * fdm["aero/ci2vel"]
    assert (m[1] - m[0]) / qsc / q_hat == pytest.approx(d["Cmq"], rel=1e-9)
    assert d["Cmadot"] < 0.0
