"""identity_weighting (W = I, eq. 23 with M_Ed = Lambda_E): the closed loop it implies, per tick.

IdicController(law="identity_weighting") applied to the forward dynamics (Pinocchio's ABA)
must realise the extended impedance of eq. (20) with M_Ed = Lambda_E,

    Lambda_E e_E'' + B_Ed e_E' + K_Ed e = alpha f_E,

built here from scratch for W = I: V the unit null vector of J (SVD), J_N = V^T (eq. 10
with W = I and V^T V = 1), J_E = [J; J_N], Lambda_E = J_E^-T H J_E^-1 (eq. 17),
B_Ed = diag(B_d, beta_N V^T H V), K_Ed = [K_d; 0]; x'' = J q'' + h, x_N'' and x_Nd'' as
central time differences along the closed-loop motion.  Its null row is coupled: a
different contact force changes x_N'' (it does not for IDIC).  The older spelling,
weighting="identity", gives the same torque bit for bit.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.objectives.manipulability import manipulability_gradient
from core_cases import ARM, random_cases

GAINS = ImpedanceGains()
EPS = 1e-6  # s: the accelerations here reach 10^3, so a larger step leaves O(EPS^2) truncation above the tolerance
LIMITS = np.full(ARM.n, 1e9)


def unit_null_vector(q, reference):
    v = np.linalg.svd(jacobian(ARM, q))[2][-1]
    return v if v @ reference >= 0 else -v


def x_N_of(q, dq, v0):
    return unit_null_vector(q, v0) @ dq  # J_N = V^T for W = I


def x_Nd_of(q, v0):
    v = unit_null_vector(q, v0)
    return GAINS.kappa * (v @ manipulability_gradient(ARM, q)) / (v @ mass_matrix(ARM, q) @ v)


def accelerations(q, dq, tau, f, v0):
    J = jacobian(ARM, q)
    ddq = forward_dynamics(ARM, q, dq, tau - J.T @ f)

    def path(t):
        return q + dq * t + 0.5 * ddq * t * t, dq + ddq * t

    ddx_N = (x_N_of(*path(EPS), v0) - x_N_of(*path(-EPS), v0)) / (2 * EPS)
    ddx_Nd = (x_Nd_of(path(EPS)[0], v0) - x_Nd_of(path(-EPS)[0], v0)) / (2 * EPS)
    return J @ ddq + task_drift(ARM, q, dq), ddx_N, ddx_Nd


@pytest.mark.parametrize("q, dq, reference, _dx_Nd, _ddx_Nd, f", random_cases(6, seed=113))
def test_identity_weighting_tick_realises_eq_20_with_lambda_e(q, dq, reference, _dx_Nd, _ddx_Nd, f):
    controller = IdicController(ARM, GAINS, torque_limits=LIMITS, law="identity_weighting")
    out = controller.compute(q, dq, f, reference)
    v0 = controller.previous_V[:, 0]
    ddx, ddx_N, ddx_Nd = accelerations(q, dq, out.tau, f, v0)

    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    v = unit_null_vector(q, v0)
    J_E_inv = np.linalg.inv(np.vstack((J, v)))
    Lambda_E = J_E_inv.T @ H @ J_E_inv
    m, r = ARM.m, ARM.r
    B_Ed = np.block([[GAINS.Bd, np.zeros((m, r))], [np.zeros((r, m)), GAINS.beta_N * np.atleast_2d(v @ H @ v)]])
    dx_N, dx_Nd = x_N_of(q, dq, v0), x_Nd_of(q, v0)
    np.testing.assert_allclose(out.dx_N, [dx_N], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out.dx_Nd, [dx_Nd], rtol=1e-9, atol=1e-12)
    dde_E = np.concatenate((reference.ddx - ddx, [ddx_Nd - ddx_N]))
    de_E = np.concatenate((reference.dx - J @ dq, [dx_Nd - dx_N]))
    lhs = Lambda_E @ dde_E + B_Ed @ de_E + np.concatenate((GAINS.Kd @ (reference.x - out.x), np.zeros(r)))
    rhs = GAINS.alpha * np.concatenate((f, np.zeros(r)))
    scale = max(np.abs(Lambda_E @ dde_E).max(), np.abs(rhs).max())
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-6 * scale)

    # the contact force reaches the null motion (IDIC's null row would not move)
    f2 = f + np.array([100.0, -50.0])
    ddx2, ddx_N2, _ = accelerations(q, dq, out.tau, f2, v0)
    assert abs(ddx_N2 - ddx_N) > 1e-3 * np.abs(ddx2 - ddx).max()

    older = IdicController(ARM, GAINS, "identity", LIMITS).compute(q, dq, f, reference)
    assert np.array_equal(older.tau, out.tau)
