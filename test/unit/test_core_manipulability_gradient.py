"""grad m(q) of m = sqrt(det(J J^T)) against central finite differences of m(J(q)).

The finite difference rebuilds J at q +- eps e_i and evaluates the determinant
in the test, so neither dJ/dq nor the trace formula of the core is used.
"""

import numpy as np
import pytest

from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.objectives.manipulability import manipulability, manipulability_gradient
from core_cases import ARM, random_configurations

EPS = 1e-6


def m_of(q):
    J = jacobian(ARM, q)
    return np.sqrt(np.linalg.det(J @ J.T))


@pytest.mark.parametrize("q", random_configurations(12, seed=51))
def test_manipulability_gradient_matches_finite_difference(q):
    assert manipulability(jacobian(ARM, q)) == pytest.approx(m_of(q), rel=1e-12)
    fd = np.array([(m_of(q + EPS * e) - m_of(q - EPS * e)) / (2 * EPS) for e in np.eye(ARM.n)])
    grad = manipulability_gradient(ARM, q)
    np.testing.assert_allclose(grad, fd, rtol=0, atol=1e-7 * max(np.abs(fd).max(), 1e-3))
    # m does not depend on the base joint (rotating the whole arm changes nothing)
    assert abs(grad[0]) < 1e-10
