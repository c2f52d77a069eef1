"""V(q) spans the null space of J (eq. 8): J V = 0, full column rank r, orthonormal columns.

Checked at random non-singular configurations of the paper's arm, with and
without a previous basis to transport from.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import null_space_basis
from ddarm_idic.core.kinematics import jacobian
from core_cases import ARM, random_configurations


CONFIGS = random_configurations(12, seed=20240501)


@pytest.mark.parametrize("q", CONFIGS)
def test_basis_annihilated_by_jacobian_full_rank_and_orthonormal(q):
    J = jacobian(ARM, q)
    for previous in (None, np.ones((ARM.n, ARM.r)) / np.sqrt(ARM.n)):
        V = null_space_basis(J, previous)
        assert V.shape == (ARM.n, ARM.r)
        # J V = 0 relative to the size of J (|J| ~ 0.5 m)
        assert np.abs(J @ V).max() < 1e-12 * np.linalg.norm(J)
        assert np.linalg.matrix_rank(V, tol=1e-8) == ARM.r
        np.testing.assert_allclose(V.T @ V, np.eye(ARM.r), atol=1e-12)
        # [J; V^T] is invertible: V completes the row space of J to R^n
        assert np.linalg.matrix_rank(np.vstack((J, V.T)), tol=1e-8) == ARM.n
