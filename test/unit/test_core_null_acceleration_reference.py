"""x_Nd'' from the core's directional difference equals the time derivative of x_Nd' along a trajectory.

The trajectory q(t) = q0 + A sin(w t) is smooth with q'' != 0.  The reference is
a central time difference of x_Nd'(q(t)) = kappa Lambda_N^-1 V^T grad m over
t +- dt (dt = 1e-4 s), with V transported from V(q(t0)) so both samples share its
orientation; x_Nd' is rebuilt in the test from its definition (section 5) with a
finite-difference gradient of m.  Because x_Nd' depends on q only, its time
derivative has no q'' term, which the check at q'' != 0 confirms.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import null_space_basis
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.null_reference import null_acceleration_reference, null_velocity_reference
from ddarm_idic.core.model import load_arm_model

ARM = load_arm_model()
KAPPA = 100.0
Q0 = np.array([1.4, -2.2, -1.2])
AMPLITUDE = np.array([0.3, 0.5, 0.7])
OMEGA = np.array([2.0, 3.0, 5.0])


def q_of(t):
    return Q0 + AMPLITUDE * np.sin(OMEGA * t)


def dq_of(t):
    return AMPLITUDE * OMEGA * np.cos(OMEGA * t)


def null_velocity_reference_in_test(q, V_reference):
    """kappa (V^T H V)^-1 V^T grad m with grad m by central differences of sqrt(det J J^T)."""
    J = jacobian(ARM, q)
    V = null_space_basis(J, V_reference)

    def m_of(qq):
        Jq = jacobian(ARM, qq)
        return np.sqrt(np.linalg.det(Jq @ Jq.T))

    h = 1e-6
    grad = np.array([(m_of(q + h * e) - m_of(q - h * e)) / (2 * h) for e in np.eye(ARM.n)])
    return KAPPA * np.linalg.solve(V.T @ mass_matrix(ARM, q) @ V, V.T @ grad)


@pytest.mark.parametrize("t", np.linspace(0.0, 1.2, 7))
def test_null_acceleration_reference_is_time_derivative_of_null_velocity_reference(t):
    q, dq = q_of(t), dq_of(t)
    dx_Nd, V = null_velocity_reference(ARM, q, None, KAPPA)
    np.testing.assert_allclose(dx_Nd, null_velocity_reference_in_test(q, V), rtol=1e-6)

    dt = 1e-4
    ahead = null_velocity_reference_in_test(q_of(t + dt), V)
    behind = null_velocity_reference_in_test(q_of(t - dt), V)
    expected = (ahead - behind) / (2 * dt)
    assert np.abs(expected).max() > 0.1  # the reference really moves along this path
    ddx_Nd = null_acceleration_reference(ARM, q, dq, V, KAPPA)
    # time-difference truncation ~ dt^2 |x_Nd''''| ~ 1e-6 relative; FD-gradient noise ~ 1e-8/dt
    np.testing.assert_allclose(ddx_Nd, expected, rtol=1e-4, atol=1e-5)
    # at rest the reference does not move
    np.testing.assert_array_equal(null_acceleration_reference(ARM, q, np.zeros(3), V, KAPPA), 0.0)
