"""Torque decomposition round trip (eqs. 13-15): tau = J^T f_c + J_N^T f_N.

With f_N = V^T tau (eq. 15) and f_c = J_W^+T tau, the two parts add back to
any tau, for random SPD W and for W = H; f_N does no work along task motions
(J_N^T f_N is orthogonal, in the Euclidean pairing, to every q' = J_W^+ x').
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import (
    null_space_basis,
    null_space_force,
    null_space_jacobian,
    weighted_pseudoinverse,
)
from ddarm_idic.core.kinematics import jacobian
from core_cases import ARM, metric, metric_cases

RNG = np.random.default_rng(15)
CASES = metric_cases(8, seed=16)


@pytest.mark.parametrize("q, kind", CASES)
def test_task_and_null_forces_add_back_to_the_torque(q, kind):
    J = jacobian(ARM, q)
    W = metric(kind, q, RNG)
    J_W = weighted_pseudoinverse(J, W)
    V = null_space_basis(J)
    J_N = null_space_jacobian(V, W)
    for _ in range(5):
        tau = RNG.normal(scale=20.0, size=ARM.n)
        f_N = null_space_force(V, tau)
        np.testing.assert_allclose(f_N, V.T @ tau, rtol=1e-14)
        f_c = J_W.T @ tau
        np.testing.assert_allclose(J.T @ f_c + J_N.T @ f_N, tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        # the null part does no work on motions that realise a task velocity only
        dx = RNG.normal(size=ARM.m)
        assert abs((J_N.T @ f_N) @ (J_W @ dx)) < 1e-9 * np.linalg.norm(tau) * np.linalg.norm(J_W @ dx)
