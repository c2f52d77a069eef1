"""Nothing in the core assumes three joints: a 4-joint planar arm (n = 4, m = 2, r = 2).

The URDF is written into tmp_path by the test.  On it: the decomposition
identities (J V = 0, rank and orthonormality of V, J J_W^+ = I, J_E^-1 = [J_W^+ V],
block-diagonal Lambda_E for W = H with Lambda = (J H^-1 J^T)^-1, the torque round
trip), h_N against finite differences with a transported 4x2 basis, the IDIC
closed-loop identities at an instant, and one full controller tick.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains, TaskReference, idic_torque
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.decomposition import (
    decompose,
    extended_jacobian,
    extended_jacobian_inverse,
    null_space_basis,
    null_space_jacobian,
    weighted_pseudoinverse,
)
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms

LENGTHS = (0.30, 0.25, 0.20, 0.15)
MASSES = (4.0, 3.0, 2.0, 1.0)


def four_link_urdf():
    parts = ['<?xml version="1.0"?>', '<robot name="planar4">', '<link name="base_link"/>']
    parent, offset = "base_link", 0.0
    for i, (length, mass) in enumerate(zip(LENGTHS, MASSES), start=1):
        izz = mass * length**2 / 12
        parts += [
            f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="{offset} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>',
            f'<link name="link{i}"><inertial><origin xyz="{length / 2} 0 0" rpy="0 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="{izz}" iyz="0" izz="{izz}"/>'
            "</inertial></link>",
        ]
        parent, offset = f"link{i}", length
    parts += [
        f'<joint name="ee_fixed" type="fixed"><parent link="{parent}"/><child link="ee_link"/>'
        f'<origin xyz="{offset} 0 0" rpy="0 0 0"/></joint>',
        '<link name="ee_link"/>',
        "</robot>",
    ]
    return "\n".join(parts)


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    path = tmp_path_factory.mktemp("planar4") / "planar4.urdf"
    path.write_text(four_link_urdf())
    return load_arm_model(path)


def random_states(arm, count, seed, min_sigma=0.05):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = rng.uniform(-np.pi, np.pi, arm.n)
        if np.linalg.svd(jacobian(arm, q), compute_uv=False)[-1] > min_sigma:
            out.append((q, rng.normal(scale=1.5, size=arm.n)))
    return out


def test_dimensions_come_from_the_model(arm):
    assert (arm.n, arm.m, arm.r) == (4, 2, 2)
    q = np.zeros(4)
    assert jacobian(arm, q).shape == (2, 4)
    np.testing.assert_allclose(robot_terms(arm, q, q).x, [sum(LENGTHS), 0.0], atol=1e-12)


def test_decomposition_identities(arm):
    rng = np.random.default_rng(81)
    for q, _ in random_states(arm, 6, seed=82):
        J, H = jacobian(arm, q), mass_matrix(arm, q)
        V = null_space_basis(J)
        assert V.shape == (4, 2)
        assert np.abs(J @ V).max() < 1e-12
        np.testing.assert_allclose(V.T @ V, np.eye(2), atol=1e-12)
        assert np.linalg.matrix_rank(V, tol=1e-8) == 2
        A = rng.normal(size=(4, 4))
        for W in (A @ A.T + 0.1 * np.eye(4), H):
            J_W = weighted_pseudoinverse(J, W)
            np.testing.assert_allclose(J @ J_W, np.eye(2), atol=1e-10)
            J_N = null_space_jacobian(V, W)
            J_E = extended_jacobian(J, J_N)
            J_E_inv = extended_jacobian_inverse(J_W, V)
            np.testing.assert_allclose(J_E @ J_E_inv, np.eye(4), atol=1e-10)
            tau = rng.normal(scale=10.0, size=4)
            np.testing.assert_allclose(J.T @ (J_W.T @ tau) + J_N.T @ (V.T @ tau), tau, atol=1e-9)
        J_E_inv = np.hstack((weighted_pseudoinverse(J, H), V))
        Lambda_E = J_E_inv.T @ H @ J_E_inv
        assert np.abs(Lambda_E[:2, 2:]).max() < 1e-10 * np.abs(Lambda_E).max()
        np.testing.assert_allclose(Lambda_E[:2, :2], np.linalg.inv(J @ np.linalg.inv(H) @ J.T), rtol=1e-9)


def test_null_drift_matches_finite_difference_with_two_dimensional_null_space(arm):
    eps = 1e-5
    for q, dq in random_states(arm, 4, seed=83):
        terms = robot_terms(arm, q, dq)
        ets = decompose(terms, terms.H, terms.dH)

        def J_N_at(t):
            qt = q + dq * t
            return null_space_jacobian(null_space_basis(jacobian(arm, qt), ets.V), mass_matrix(arm, qt))

        expected = (J_N_at(eps) - J_N_at(-eps)) / (2 * eps) @ dq
        np.testing.assert_allclose(ets.h_N, expected, rtol=0, atol=1e-6 * np.abs(expected).max())


def test_idic_closed_loop_identities(arm):
    gains = ImpedanceGains()
    rng = np.random.default_rng(84)
    for q, dq in random_states(arm, 4, seed=85):
        terms = robot_terms(arm, q, dq)
        ets = decompose(terms, terms.H, terms.dH)
        reference = TaskReference(terms.x + rng.normal(scale=0.01, size=2), rng.normal(size=2), rng.normal(size=2))
        dx_Nd, ddx_Nd, f = rng.normal(size=2), rng.normal(size=2), rng.normal(scale=30.0, size=2)
        tau = idic_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, gains).tau
        J, H = terms.J, terms.H
        ddq = forward_dynamics(arm, q, dq, tau - J.T @ f)
        ddx = J @ ddq + task_drift(arm, q, dq)
        Lambda = np.linalg.inv(J @ np.linalg.inv(H) @ J.T)
        lhs = Lambda @ (reference.ddx - ddx) + gains.Bd @ (reference.dx - terms.dx) + gains.Kd @ (reference.x - terms.x)
        np.testing.assert_allclose(lhs, gains.alpha * f, atol=1e-9 * max(np.abs(lhs).max(), 1.0))
        ddx_N = ets.J_N @ ddq + ets.h_N  # h_N checked against finite differences above
        null_residual = (ddx_Nd - ddx_N) + gains.beta_N * (dx_Nd - ets.dx_N)
        assert np.abs(null_residual).max() < 1e-9 * max(np.abs(ddx_N).max(), 1.0)


def test_controller_tick_on_the_four_joint_arm(arm):
    controller = IdicController(arm, ImpedanceGains(), torque_limits=np.full(4, 1e6))
    q, dq = random_states(arm, 1, seed=86)[0]
    x = robot_terms(arm, q, dq).x
    out = controller.compute(q, dq, np.zeros(2), TaskReference(x, np.zeros(2), np.zeros(2)))
    assert out.tau.shape == (4,) and np.all(np.isfinite(out.tau))
    assert out.dx_N.shape == out.dx_Nd.shape == (2,)
    assert controller.previous_V.shape == (4, 2)
    # the second tick transports the basis from the first
    out2 = controller.compute(q + 1e-3 * dq, dq, np.zeros(2), TaskReference(x, np.zeros(2), np.zeros(2)))
    assert np.all(np.isfinite(out2.tau))
