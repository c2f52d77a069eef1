"""projected_osc: the dynamically consistent null projector, and the closed loop its torque makes.

Independent of the law module's own algebra, at random non-singular states:
* Jbar = H^-1 J^T (J H^-1 J^T)^-1 is a right inverse of J (J Jbar = I), the torque projector
  N = I - J^T Jbar^T is idempotent and dynamically consistent (J H^-1 N = 0: a projected
  torque gives no task acceleration; Jbar^T N = 0: it has no task-force component);
* applied to the forward dynamics (Pinocchio's ABA), the torque realises the task impedance
  Lambda e'' + B_d e' + K_d e = alpha f (like IDIC), and any tau_0 leaves x'' unchanged;
* the gain choice of the module docstring: the projected secondary torque is exactly
  H V beta_N e_N' (IDIC's damping term of eq. 29, V and Lambda_N built here from the SVD),
  so the null error obeys e_N'' + beta_N e_N' = x_Nd'' - h_N, i.e. x_N'' - h_N = beta_N e_N',
  with x_N'' a time difference of J_N q' along the closed-loop motion and h_N = J_N' q' the
  same difference along q + q' t (no joint acceleration).
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix, nonlinear_torque
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.laws import dynamically_consistent_inverse, null_torque_projector
from ddarm_idic.core.objectives.manipulability import manipulability_gradient
from core_cases import ARM, random_cases

GAINS = ImpedanceGains()
EPS = 1e-5
CASES = random_cases(6, seed=111)


def orthonormal_null_basis(J, reference):
    """The unit null vector of J (r = 1) from the SVD, signed like ``reference``."""
    v = np.linalg.svd(J)[2][-1]
    return (v if v @ reference >= 0 else -v)[:, None]


def x_N_of(q, dq, V0):
    """x_N' = (V^T H V)^-1 V^T H q' (eq. 10, W = H) with V signed like V0."""
    V = orthonormal_null_basis(jacobian(ARM, q), V0[:, 0])
    H = mass_matrix(ARM, q)
    return np.linalg.solve(V.T @ H @ V, V.T @ H @ dq)


def x_Nd_of(q, V0):
    """x_Nd' = kappa Lambda_N^-1 V^T grad m (section 5)."""
    V = orthonormal_null_basis(jacobian(ARM, q), V0[:, 0])
    H = mass_matrix(ARM, q)
    return GAINS.kappa * np.linalg.solve(V.T @ H @ V, V.T @ manipulability_gradient(ARM, q))


@pytest.mark.parametrize("q, dq, reference, _dx_Nd, _ddx_Nd, f", CASES)
def test_dynamically_consistent_projector_identities(q, dq, reference, _dx_Nd, _ddx_Nd, f):
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    Jbar = dynamically_consistent_inverse(J, H)
    N = null_torque_projector(J, H)
    np.testing.assert_allclose(J @ Jbar, np.eye(ARM.m), atol=1e-12)
    np.testing.assert_allclose(N @ N, N, atol=1e-12)
    np.testing.assert_allclose(J @ np.linalg.solve(H, N), 0.0, atol=1e-12)
    np.testing.assert_allclose(Jbar.T @ N, 0.0, atol=1e-12)
    # the textbook form of Jbar, written out: H^-1 J^T (J H^-1 J^T)^-1
    Hinv = np.linalg.inv(H)
    np.testing.assert_allclose(Jbar, Hinv @ J.T @ np.linalg.inv(J @ Hinv @ J.T), rtol=1e-10)
    # N is not the Euclidean projector: with W = I the projection would not be consistent
    N_euclid = np.eye(ARM.n) - J.T @ np.linalg.pinv(J).T
    assert np.abs(J @ np.linalg.solve(H, N_euclid)).max() > 1e-3


@pytest.mark.parametrize("q, dq, reference, _dx_Nd, _ddx_Nd, f", CASES)
def test_projected_osc_closed_loop_task_impedance_and_null_error(q, dq, reference, _dx_Nd, _ddx_Nd, f):
    controller = IdicController(ARM, GAINS, torque_limits=np.full(ARM.n, 1e9), law="projected_osc")
    out = controller.compute(q, dq, f, reference)
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    ddq = forward_dynamics(ARM, q, dq, out.tau - J.T @ f)
    ddx = J @ ddq + task_drift(ARM, q, dq)

    Lambda = np.linalg.inv(J @ np.linalg.inv(H) @ J.T)
    e, de = reference.x - out.x, reference.dx - J @ dq
    lhs = Lambda @ (reference.ddx - ddx) + GAINS.Bd @ de + GAINS.Kd @ e
    scale = max(np.abs(lhs).max(), np.abs(GAINS.alpha * f).max())
    np.testing.assert_allclose(lhs, GAINS.alpha * f, rtol=0, atol=1e-9 * scale)

    # the null torque is IDIC's damping term H V beta_N e_N' (V, Lambda_N from the SVD here)
    V0 = controller.previous_V
    V = orthonormal_null_basis(J, V0[:, 0])
    de_N = x_Nd_of(q, V0) - x_N_of(q, dq, V0)
    F = Lambda @ (reference.ddx - task_drift(ARM, q, dq)) + GAINS.Bd @ de + GAINS.Kd @ e \
        + (1 - GAINS.alpha) * f
    tau_N = out.tau - J.T @ F - nonlinear_torque(ARM, q, dq)
    np.testing.assert_allclose(tau_N, H @ V @ (GAINS.beta_N * de_N), rtol=1e-8,
                               atol=1e-10 * np.abs(out.tau).max())

    # x_N'' - h_N = beta_N e_N': time differences along q(t) = q + q' t + q'' t^2 / 2, and along
    # q + q' t for h_N = J_N' q'
    def closed_loop(t):
        return q + dq * t + 0.5 * ddq * t * t, dq + ddq * t

    def unaccelerated(t):
        return q + dq * t, dq

    ddx_N = (x_N_of(*closed_loop(EPS), V0) - x_N_of(*closed_loop(-EPS), V0)) / (2 * EPS)
    h_N = (x_N_of(*unaccelerated(EPS), V0) - x_N_of(*unaccelerated(-EPS), V0)) / (2 * EPS)
    residual = ddx_N - h_N - GAINS.beta_N * de_N
    size = max(np.abs(ddx_N).max(), np.abs(h_N).max(), np.abs(GAINS.beta_N * de_N).max())
    assert np.abs(residual).max() < 1e-6 * size


@pytest.mark.parametrize("q, dq, reference, _dx_Nd, _ddx_Nd, f", CASES[:3])
def test_projected_torque_never_moves_the_task(q, dq, reference, _dx_Nd, _ddx_Nd, f):
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    tau = np.random.default_rng(7).normal(scale=10.0, size=ARM.n)
    tau_0 = np.random.default_rng(8).normal(scale=30.0, size=ARM.n)
    ddq = forward_dynamics(ARM, q, dq, tau)
    ddq_0 = forward_dynamics(ARM, q, dq, tau + null_torque_projector(J, H) @ tau_0)
    np.testing.assert_allclose(J @ ddq_0, J @ ddq, atol=1e-9 * np.abs(J @ ddq).max())
    assert np.abs(ddq_0 - ddq).max() > 1e-3  # the projected torque does move the arm
