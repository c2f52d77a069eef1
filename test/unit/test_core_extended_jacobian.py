"""J_E = [J; J_N] (eq. 12) is inverted by [J_W^+ V] (eqs. 9, 10, 12).

For random SPD W and for W = H at random non-singular configurations, both
products J_E [J_W^+ V] and [J_W^+ V] J_E are the identity, and the inverse
agrees with numpy's inverse of J_E.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import (
    extended_jacobian,
    extended_jacobian_inverse,
    null_space_basis,
    null_space_jacobian,
    weighted_pseudoinverse,
)
from ddarm_idic.core.kinematics import jacobian
from core_cases import ARM, metric, metric_cases

RNG = np.random.default_rng(12)
CASES = metric_cases(8, seed=13)


@pytest.mark.parametrize("q, kind", CASES)
def test_extended_jacobian_inverse_is_weighted_pseudoinverse_and_null_basis(q, kind):
    n = ARM.n
    J = jacobian(ARM, q)
    W = metric(kind, q, RNG)
    V = null_space_basis(J)
    J_E = extended_jacobian(J, null_space_jacobian(V, W))
    J_E_inv = extended_jacobian_inverse(weighted_pseudoinverse(J, W), V)
    assert J_E.shape == J_E_inv.shape == (n, n)
    np.testing.assert_allclose(J_E @ J_E_inv, np.eye(n), atol=1e-10)
    np.testing.assert_allclose(J_E_inv @ J_E, np.eye(n), atol=1e-10)
    np.testing.assert_allclose(J_E_inv, np.linalg.inv(J_E), rtol=1e-8, atol=1e-10)
