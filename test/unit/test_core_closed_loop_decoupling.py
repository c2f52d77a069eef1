"""The IDIC torque applied to the true dynamics realises the target behaviour exactly, at an instant.

Continuous-time form of the paper's claim (sections 4-4.1): with W = H,
  Lambda e'' + B_d e' + K_d e = alpha f      (task, eq. 20 with M_d = Lambda)
  e_N'' + beta_N e_N' = 0                    (null: the contact force does not enter)
where q'' comes from the forward dynamics (eq. 3, ABA) with tau - J^T f,
x'' = J q'' + h, and x_N'' = d/dt (J_N q') is a central time difference along
q(t) = q + q' t + q'' t^2 / 2 (J_N rebuilt from eq. 10 with transported V and
W = H(q(t))).  For the general law (eq. 23) with another W the extended relation
Lambda_E e_E'' + B_Ed e_E' + K_Ed e = alpha f_E still holds, but its null row is
coupled to the task acceleration: there the force does disturb the null motion.
The same identities are checked for the torque of the per-tick controller
(``IdicController``, the path the nodes and the scenario use), with x_Nd''
taken as a time difference of x_Nd'(q(t)) along the closed-loop motion.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import (
    ImpedanceGains,
    extended_impedance_torque,
    idic_torque,
)
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.decomposition import decompose, null_space_basis, null_space_jacobian
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.null_reference import null_velocity_reference
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, random_cases

GAINS = ImpedanceGains()
EPS = 1e-5


CASES = random_cases(8, seed=71)


def closed_loop(q, dq, tau, f, W_of, V0):
    """q'', x'', and x_N'' (time difference of J_N q') under torque tau and contact force f."""
    J = jacobian(ARM, q)
    ddq = forward_dynamics(ARM, q, dq, tau - J.T @ f)
    ddx = J @ ddq + task_drift(ARM, q, dq)

    def dx_N(t):
        qt, dqt = q + dq * t + 0.5 * ddq * t * t, dq + ddq * t
        V = null_space_basis(jacobian(ARM, qt), V0)
        return null_space_jacobian(V, W_of(qt)) @ dqt

    return ddq, ddx, (dx_N(EPS) - dx_N(-EPS)) / (2 * EPS)


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES)
def test_idic_realises_task_impedance_and_force_free_null_dynamics(q, dq, reference, dx_Nd, ddx_Nd, f):
    terms = robot_terms(ARM, q, dq)
    ets = decompose(terms, terms.H, terms.dH)
    tau = idic_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS).tau
    _, ddx, ddx_N = closed_loop(q, dq, tau, f, lambda qq: mass_matrix(ARM, qq), ets.V)

    J, H = terms.J, terms.H
    Lambda = np.linalg.inv(J @ np.linalg.inv(H) @ J.T)
    e, de, dde = reference.x - terms.x, reference.dx - J @ dq, reference.ddx - ddx
    lhs = Lambda @ dde + GAINS.Bd @ de + GAINS.Kd @ e
    scale = max(np.abs(Lambda @ dde).max(), np.abs(GAINS.alpha * f).max())
    np.testing.assert_allclose(lhs, GAINS.alpha * f, rtol=0, atol=1e-9 * scale)

    de_N = dx_Nd - ets.dx_N
    null_residual = (ddx_Nd - ddx_N) + GAINS.beta_N * de_N
    assert np.abs(null_residual).max() < 1e-6 * max(np.abs(ddx_N).max(), np.abs(GAINS.beta_N * de_N).max())

    # the contact force reaches the task acceleration but not the null acceleration:
    # x'' changes by -Lambda^-1 (f2 - f) and x_N'' not at all
    f2 = f + np.array([100.0, -50.0])
    _, ddx2, ddx_N2 = closed_loop(q, dq, tau, f2, lambda qq: mass_matrix(ARM, qq), ets.V)
    np.testing.assert_allclose(ddx2 - ddx, -np.linalg.solve(Lambda, f2 - f), rtol=1e-8)
    assert np.abs(ddx_N2 - ddx_N).max() < 1e-6 * np.abs(ddx2 - ddx).max()


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES[:4])
def test_general_law_with_identity_metric_couples_force_into_null_motion(q, dq, reference, dx_Nd, ddx_Nd, f):
    n, m = ARM.n, ARM.m
    terms = robot_terms(ARM, q, dq)
    ets = decompose(terms, np.eye(n), np.zeros((n, n)))
    tau = extended_impedance_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS).tau
    _, ddx, ddx_N = closed_loop(q, dq, tau, f, lambda qq: np.eye(n), ets.V)

    J_E = np.vstack((terms.J, ets.J_N))
    J_E_inv = np.linalg.inv(J_E)
    Lambda_E = J_E_inv.T @ terms.H @ J_E_inv
    dde_E = np.concatenate((reference.ddx - ddx, ddx_Nd - ddx_N))
    de_E = np.concatenate((reference.dx - terms.dx, dx_Nd - ets.dx_N))
    B_Ed = np.block([[GAINS.Bd, np.zeros((m, ARM.r))], [np.zeros((ARM.r, m)), GAINS.beta_N * ets.Lambda_N]])
    lhs = Lambda_E @ dde_E + B_Ed @ de_E + np.concatenate((GAINS.Kd @ (reference.x - terms.x), np.zeros(ARM.r)))
    rhs = GAINS.alpha * np.concatenate((f, np.zeros(ARM.r)))
    scale = max(np.abs(Lambda_E @ dde_E).max(), np.abs(rhs).max())
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-6 * scale)

    # a different contact force now changes the null acceleration
    f2 = f + np.array([100.0, -50.0])
    _, ddx2, ddx_N2 = closed_loop(q, dq, tau, f2, lambda qq: np.eye(n), ets.V)
    assert np.abs(ddx_N2 - ddx_N).max() > 1e-3 * np.abs(ddx2 - ddx).max()


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES)
def test_per_tick_controller_realises_the_same_closed_loop(q, dq, reference, dx_Nd, ddx_Nd, f):
    del dx_Nd, ddx_Nd  # the controller computes its own secondary-task reference
    controller = IdicController(ARM, GAINS, torque_limits=np.full(ARM.n, 1e9))
    out = controller.compute(q, dq, f, reference)
    V = controller.previous_V
    ddq, ddx, ddx_N = closed_loop(q, dq, out.tau, f, lambda qq: mass_matrix(ARM, qq), V)

    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    Lambda = np.linalg.inv(J @ np.linalg.inv(H) @ J.T)
    lhs = Lambda @ (reference.ddx - ddx) + GAINS.Bd @ (reference.dx - J @ dq) + GAINS.Kd @ out.e
    scale = max(np.abs(lhs).max(), np.abs(GAINS.alpha * f).max())
    np.testing.assert_allclose(lhs, GAINS.alpha * f, rtol=0, atol=1e-9 * scale)

    # x_Nd' of section 5 at q, and its time derivative along the closed-loop motion
    dx_Nd_ref, _ = null_velocity_reference(ARM, q, V, GAINS.kappa)
    np.testing.assert_allclose(out.dx_Nd, dx_Nd_ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out.dx_N, null_space_jacobian(V, H) @ dq, rtol=1e-9, atol=1e-12)

    def dx_Nd_at(t):
        qt = q + dq * t + 0.5 * ddq * t * t
        return null_velocity_reference(ARM, qt, V, GAINS.kappa)[0]

    ddx_Nd_fd = (dx_Nd_at(EPS) - dx_Nd_at(-EPS)) / (2 * EPS)
    de_N = out.dx_Nd - out.dx_N
    null_residual = (ddx_Nd_fd - ddx_N) + GAINS.beta_N * de_N
    size = max(np.abs(ddx_N).max(), np.abs(ddx_Nd_fd).max(), np.abs(GAINS.beta_N * de_N).max())
    assert np.abs(null_residual).max() < 1e-6 * size
