"""J_W^+ (eq. 7) is a right inverse of J and the W-minimum-norm solution of x' = J q' (eq. 6).

Checked for random SPD metrics W and for W = H(q), at random non-singular
configurations.  The reference solution comes from the KKT system of
min q'^T W q' subject to J q' = x', solved in the test.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import null_space_basis, weighted_pseudoinverse
from ddarm_idic.core.kinematics import jacobian
from core_cases import ARM, metric, metric_cases

RNG = np.random.default_rng(7)
CASES = metric_cases(8, seed=11)


@pytest.mark.parametrize("q, kind", CASES)
def test_right_inverse_and_weighted_minimum_norm(q, kind):
    n, m = ARM.n, ARM.m
    J = jacobian(ARM, q)
    W = metric(kind, q, RNG)
    J_W = weighted_pseudoinverse(J, W)
    assert J_W.shape == (n, m)
    np.testing.assert_allclose(J @ J_W, np.eye(m), atol=1e-10)

    # KKT: [W J^T; J 0] [q'; -lambda] = [0; x'] gives the W-minimum-norm q'
    dx = RNG.normal(size=m)
    kkt = np.block([[W, J.T], [J, np.zeros((m, m))]])
    dq_ref = np.linalg.solve(kkt, np.concatenate((np.zeros(n), dx)))[:n]
    np.testing.assert_allclose(J_W @ dx, dq_ref, rtol=1e-9, atol=1e-10 * np.abs(dq_ref).max())

    # the particular solution is W-orthogonal to the null space (eq. 6 / 9)
    V = null_space_basis(J)
    assert np.abs(V.T @ W @ J_W).max() < 1e-10 * np.linalg.norm(W) * np.linalg.norm(J_W)
