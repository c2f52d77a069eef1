"""H'(q, q') from Pinocchio's Coriolis matrix (C + C^T) against finite differences of H.

H'(q, q') = sum_i dH/dq_i q'_i, so a central difference of H along q' gives it
to O(eps^2).  Both the single-quantity function and the per-tick bundle that
the controller uses (W' for W = H) are checked.
"""

import numpy as np
import pytest

from ddarm_idic.core.dynamics import mass_matrix, mass_matrix_time_derivative
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms

ARM = load_arm_model()
EPS = 1e-5
RNG = np.random.default_rng(31)
STATES = [(RNG.uniform(-np.pi, np.pi, ARM.n), RNG.normal(scale=2.0, size=ARM.n)) for _ in range(10)]


@pytest.mark.parametrize("q, dq", STATES)
def test_mass_matrix_rate_matches_finite_difference(q, dq):
    dH_fd = (mass_matrix(ARM, q + EPS * dq) - mass_matrix(ARM, q - EPS * dq)) / (2 * EPS)
    scale = np.abs(dH_fd).max()
    assert scale > 1e-2  # the arm's H does depend on q2, q3
    np.testing.assert_allclose(mass_matrix_time_derivative(ARM, q, dq), dH_fd, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(robot_terms(ARM, q, dq).dH, dH_fd, rtol=0, atol=1e-7 * scale)
