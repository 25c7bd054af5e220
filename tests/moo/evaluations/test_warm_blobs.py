"""The stored warm starts of the OCP evaluations carry the parameters they were solved
with, so that a re-solve from them sees the step it makes (a new weight keeps only the
primal point, ``ocp.landing.problem.LandingOCP.solve``)."""

from __future__ import annotations

import numpy as np

from moo.evaluations.problems import decode_warm, encode_warm


def test_a_warm_blob_keeps_its_solution_and_parameters():
    z, lx, lg, p = np.arange(5.0), -np.arange(5.0), np.arange(3.0) + 0.5, np.array([0.3, 1.0])
    old = np.concatenate([[5, 3], z, lx, lg]).tobytes()  # stored without parameters
    w = decode_warm(old, np.array([9.0, 9.0]))
    np.testing.assert_array_equal(w.params, [9.0, 9.0])  # the caller's, as before
    w = decode_warm(encode_warm(decode_warm(old, p)), np.array([9.0, 9.0]))
    np.testing.assert_array_equal(w.z, z)
    np.testing.assert_array_equal(w.lam_x, lx)
    np.testing.assert_array_equal(w.lam_g, lg)
    np.testing.assert_array_equal(w.params, p)  # its own
