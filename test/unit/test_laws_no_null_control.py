"""no_null_control (eq. 28 with tau_N = 0): the task impedance of IDIC and no null-space force.

At random states, built independently of the law module:
* tau - n = J^T F with F = Lambda (x_d'' - h) + B_d e' + K_d e + (1 - alpha) f and
  Lambda = (J H^-1 J^T)^-1: the torque has no null-space force, f_N = V^T (tau - n) = 0
  (eq. 15), and equals IDIC's torque minus IDIC's tau_N = H V [x_Nd'' + beta_N e_N' - h_N];
* in closed loop (Pinocchio's ABA) the task impedance Lambda e'' + B_d e' + K_d e = alpha f
  holds, and the null coordinate is not accelerated by the controller: J_N q'' = 0 with
  J_N = Lambda_N^-1 V^T H (eq. 10, W = H), so x_N'' = h_N, whatever the contact force.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix, nonlinear_torque
from ddarm_idic.core.kinematics import jacobian, task_drift
from core_cases import ARM, random_cases

GAINS = ImpedanceGains()
LIMITS = np.full(ARM.n, 1e9)


@pytest.mark.parametrize("q, dq, reference, _dx_Nd, _ddx_Nd, f", random_cases(6, seed=117))
def test_no_null_control_has_task_impedance_and_zero_null_force(q, dq, reference, _dx_Nd, _ddx_Nd, f):
    out = IdicController(ARM, GAINS, torque_limits=LIMITS, law="no_null_control").compute(
        q, dq, f, reference)
    J, H, n = jacobian(ARM, q), mass_matrix(ARM, q), nonlinear_torque(ARM, q, dq)
    h = task_drift(ARM, q, dq)
    Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    e, de = reference.x - out.x, reference.dx - J @ dq
    F = Lambda @ (reference.ddx - h) + GAINS.Bd @ de + GAINS.Kd @ e + (1 - GAINS.alpha) * f
    np.testing.assert_allclose(out.tau - n, J.T @ F, rtol=1e-9, atol=1e-12 * np.abs(F).max())

    V = np.linalg.svd(J)[2][-1][:, None]
    np.testing.assert_allclose(V.T @ (out.tau - n), 0.0, atol=1e-9 * np.abs(out.tau).max())

    # IDIC's torque differs from it by exactly IDIC's tau_N, a pure null-space force
    idic = IdicController(ARM, GAINS, torque_limits=LIMITS).compute(q, dq, f, reference)
    tau_N = idic.tau - out.tau
    np.testing.assert_allclose(J @ np.linalg.solve(H, tau_N), 0.0, atol=1e-9 * np.abs(tau_N).max())
    assert np.abs(tau_N).max() > 1e-6  # the secondary task was not idle at these states

    J_N = np.linalg.solve(V.T @ H @ V, V.T @ H)
    for force in (f, f + np.array([100.0, -50.0])):
        tau = IdicController(ARM, GAINS, torque_limits=LIMITS, law="no_null_control").compute(
            q, dq, force, reference).tau
        ddq = forward_dynamics(ARM, q, dq, tau - J.T @ force)
        ddx = J @ ddq + h
        lhs = Lambda @ (reference.ddx - ddx) + GAINS.Bd @ de + GAINS.Kd @ e
        scale = max(np.abs(lhs).max(), np.abs(GAINS.alpha * force).max())
        np.testing.assert_allclose(lhs, GAINS.alpha * force, rtol=0, atol=1e-9 * scale)
        assert np.abs(J_N @ ddq).max() < 1e-9 * np.abs(ddq).max()
