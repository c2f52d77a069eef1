"""Torque decomposition round trip (eqs. 13-15): tau = J^T f_c + J_N^T f_N.

With f_N = V^T tau (eq. 15) and f_c = J_W^+T tau, the two parts add back to
any tau, for random SPD W and for W = H; f_N does no work along task motions
(J_N^T f_N is orthogonal, in the Euclidean pairing, to every q' = J_W^+ x').
And the other way round: a torque built from chosen forces, tau = J^T f_c + J_N^T f_N
(eq. 14), gives back exactly those f_c and f_N (``null_space_force`` for eq. 15), since
J V = 0 and J_N V = I.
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
        f_c = J_W.T @ tau
        np.testing.assert_allclose(J.T @ f_c + J_N.T @ f_N, tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        # the null part does no work on motions that realise a task velocity only
        dx = RNG.normal(size=ARM.m)
        assert abs((J_N.T @ f_N) @ (J_W @ dx)) < 1e-9 * np.linalg.norm(tau) * np.linalg.norm(J_W @ dx)


@pytest.mark.parametrize("q, kind", CASES)
def test_forces_are_recovered_from_the_torque_they_make(q, kind):
    J = jacobian(ARM, q)
    W = metric(kind, q, RNG)
    J_W = weighted_pseudoinverse(J, W)
    V = null_space_basis(J)
    J_N = null_space_jacobian(V, W)
    for _ in range(5):
        f_c = RNG.normal(scale=50.0, size=ARM.m)
        f_N = RNG.normal(scale=5.0, size=ARM.r)
        tau = J.T @ f_c + J_N.T @ f_N  # (14)
        np.testing.assert_allclose(null_space_force(V, tau), f_N, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        np.testing.assert_allclose(J_W.T @ tau, f_c, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
