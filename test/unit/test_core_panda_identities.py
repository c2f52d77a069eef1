"""The decomposition identities at random Panda configurations, for the pose (m = 6, r = 1) and
the position (m = 3, r = 4) task, with V orthonormal in the Euclidean metric and in W = H:

J V = 0 (eq. 8), V^T G V = I, J J_W^+ = I (eq. 7), Lambda_E block-diagonal for W = H (eq. 25),
tau = J^T f_c + J_N^T f_N (eq. 14) with f_N = V^T tau (eq. 15), and h = J' q' is Pinocchio's
classical acceleration and the rate of J along q' (finite differences).
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.laws import ImpedanceGains, TaskReference, extended_impedance_torque
from ddarm_idic.core.decomposition import (
    decompose,
    extended_inertia,
    extended_jacobian,
    extended_jacobian_inverse,
    null_space_force,
)
from ddarm_idic.core.kinematics import LWA, jacobian
from ddarm_idic.core.task import task_error
from ddarm_idic.core.terms import robot_terms
from panda_cases import BASES, TASKS, panda, random_states

CASES = [(task, basis, i) for task in TASKS for basis in BASES for i in range(6)]


@pytest.fixture(scope="module")
def states():
    return {task: random_states(panda(task), 6, seed=11) for task in TASKS}


def _terms(task, i, states):
    arm = panda(task)
    q, dq = states[task][i]
    return arm, q, dq, robot_terms(arm, q, dq)


@pytest.mark.parametrize("task, basis, i", CASES)
def test_null_basis_and_pseudoinverse(task, basis, i, states):
    arm, q, dq, terms = _terms(task, i, states)
    ets = decompose(terms, terms.H, terms.dH, None, basis)
    assert ets.V.shape == (arm.n, arm.r)
    np.testing.assert_allclose(terms.J @ ets.V, 0.0, atol=1e-12)
    G = terms.H if basis == "weighted" else np.eye(arm.n)
    np.testing.assert_allclose(ets.V.T @ G @ ets.V, np.eye(arm.r), atol=1e-12)
    np.testing.assert_allclose(terms.J @ ets.J_W_pinv, np.eye(arm.m), atol=1e-11)
    # J_E invertible and J_E^-1 = [J_W^+ V] (eqs. 9, 12)
    J_E = extended_jacobian(terms.J, ets.J_N)
    np.testing.assert_allclose(J_E @ extended_jacobian_inverse(ets.J_W_pinv, ets.V), np.eye(arm.n), atol=1e-10)


@pytest.mark.parametrize("task, basis, i", CASES)
def test_extended_inertia_is_block_diagonal_for_w_equal_h(task, basis, i, states):
    arm, q, dq, terms = _terms(task, i, states)
    ets = decompose(terms, terms.H, terms.dH, None, basis)
    Lambda_E = extended_inertia(extended_jacobian_inverse(ets.J_W_pinv, ets.V), terms.H)
    m = arm.m
    scale = np.abs(Lambda_E).max()
    np.testing.assert_allclose(Lambda_E[:m, m:], 0.0, atol=1e-11 * scale)
    np.testing.assert_allclose(Lambda_E[m:, :m], 0.0, atol=1e-11 * scale)
    # the diagonal blocks are Lambda = (J H^-1 J^T)^-1 and Lambda_N = V^T H V (eq. 25)
    Lambda = np.linalg.inv(terms.J @ np.linalg.solve(terms.H, terms.J.T))
    np.testing.assert_allclose(Lambda_E[:m, :m], Lambda, rtol=1e-9, atol=1e-10 * scale)
    np.testing.assert_allclose(Lambda_E[m:, m:], ets.V.T @ terms.H @ ets.V, atol=1e-11 * scale)
    if basis == "weighted":
        np.testing.assert_allclose(Lambda_E[m:, m:], np.eye(arm.r), atol=1e-11)
    # with another metric the off-diagonal block is not zero: the test can fail
    W = np.diag(np.linspace(1.0, 3.0, arm.n))
    other = decompose(terms, W, np.zeros_like(W), None, basis)
    coupled = extended_inertia(extended_jacobian_inverse(other.J_W_pinv, other.V), terms.H)
    assert np.abs(coupled[:m, m:]).max() > 1e-4 * scale


@pytest.mark.parametrize("task, basis, i", CASES)
def test_torque_is_task_plus_null_force(task, basis, i, states):
    """tau = J^T f_c + J_N^T f_N + n, and V^T (tau - n) = f_N (eqs. 14, 15) for the law of eq. 23."""
    arm, q, dq, terms = _terms(task, i, states)
    rng = np.random.default_rng(i)
    ets = decompose(terms, terms.H, terms.dH, None, basis)
    R_d = pin.exp3(rng.normal(scale=0.05, size=3)) @ terms.R
    reference = TaskReference(
        terms.x + rng.normal(scale=0.01, size=len(arm.position_axes)),
        rng.normal(scale=0.3, size=arm.m), rng.normal(scale=2.0, size=arm.m), R_d,
    )
    axes = np.ascontiguousarray(arm.task_axes, dtype=np.int64)
    e = task_error(axes, terms.p, terms.R, reference.x, R_d)
    gains = ImpedanceGains(Bd=30.0 * np.eye(arm.m), Kd=400.0 * np.eye(arm.m))
    f = np.zeros(arm.m)
    f[:3] = rng.normal(scale=20.0, size=3)
    dx_Nd, ddx_Nd = rng.normal(size=arm.r), rng.normal(size=arm.r)
    torques = extended_impedance_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, gains, e=e)
    # f_c and f_N from eq. (23) written out independently
    m = arm.m
    Lambda = np.linalg.inv(terms.J @ np.linalg.solve(terms.H, terms.J.T))
    f_c = Lambda @ (reference.ddx - terms.h) + gains.Bd @ (reference.dx - terms.dx) + gains.Kd @ e + (1 - gains.alpha) * f
    Lambda_N = ets.V.T @ terms.H @ ets.V
    f_N = Lambda_N @ (ddx_Nd + gains.beta_N * (dx_Nd - ets.dx_N) - ets.h_N)
    tau = terms.J.T @ f_c + ets.J_N.T @ f_N + terms.n
    np.testing.assert_allclose(torques.tau, tau, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(null_space_force(ets.V, torques.tau - terms.n), f_N, rtol=1e-8, atol=1e-9)
    assert m + arm.r == arm.n


@pytest.mark.parametrize("task", TASKS)
def test_drift_is_classical_acceleration_and_jacobian_rate(task, states):
    arm = panda(task)
    for q, dq in states[task]:
        terms = robot_terms(arm, q, dq)
        data = arm.model.createData()
        pin.forwardKinematics(arm.model, data, q, dq, np.zeros(arm.n))
        pin.updateFramePlacements(arm.model, data)
        classical = pin.getFrameClassicalAcceleration(arm.model, data, arm.ee_frame_id, LWA).vector
        np.testing.assert_allclose(terms.h, classical[arm.task_axes], atol=1e-12)
        s = 1e-6
        dJ_fd = (jacobian(arm, q + s * dq) - jacobian(arm, q - s * dq)) / (2 * s)
        np.testing.assert_allclose(terms.dJ, dJ_fd, atol=1e-7)
        np.testing.assert_allclose(terms.h, dJ_fd @ dq, atol=1e-6)
