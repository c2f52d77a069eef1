"""core.payload: a payload put on the model's last body changes gravity and inertia as a rigid
body at the end-effector does, derived independently of Pinocchio's algorithms: a point mass m
at the end-effector point c (payload_com) adds the static torque J_c^T (-m g) (J_c the linear
Jacobian of c: the torque that holds m up) and the inertia m J_c^T J_c; a rotational inertia I
(end-effector axes) about c adds J_w^T (R I R^T) J_w (J_w the angular Jacobian, R the frame's
rotation).  PayloadCarrier gives the model its own inertia back exactly for an empty payload;
with_payload copies and leaves the arm as it was; payload_problem names what is wrong."""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import LWA
from ddarm_idic.core.payload import Payload, PayloadCarrier, blend, payload_problem, with_payload
from ddarm_idic.core.robots import load_named_arm

Q = np.array([0.3, -0.6, 0.2, -2.0, 0.4, 1.6, -0.5])


def gravity(arm, q):
    return pin.computeGeneralizedGravity(arm.model, arm.model.createData(), q).copy()


def point_jacobian(arm, q, com):
    """6 x n LWA Jacobian of the point com (end-effector frame), by hand: J_c = J_p - [r]x J_w."""
    data = arm.model.createData()
    J = pin.computeFrameJacobian(arm.model, data, q, arm.ee_frame_id, LWA)
    r = data.oMf[arm.ee_frame_id].rotation @ np.asarray(com)
    Jc = J.copy()
    Jc[:3] = J[:3] - np.cross(r, J[3:].T).T  # v_c = v_p + w x r = v_p - r x w
    return Jc, data.oMf[arm.ee_frame_id].rotation


@pytest.mark.parametrize("com", [(0.0, 0.0, 0.0), (0.03, -0.02, 0.08)])
def test_point_mass_gravity_and_inertia(com):
    arm = load_named_arm("panda", "position")
    g0, H0 = gravity(arm, Q), mass_matrix(arm, Q)
    m = 1.5
    loaded = with_payload(arm, Payload(m, com))
    Jc, _ = point_jacobian(arm, Q, com)
    g_vec = arm.model.gravity.linear
    np.testing.assert_allclose(gravity(loaded, Q) - g0, Jc[:3].T @ (-m * g_vec), atol=1e-10)
    np.testing.assert_allclose(mass_matrix(loaded, Q) - H0, m * Jc[:3].T @ Jc[:3], atol=1e-10)
    # the arm itself is untouched
    np.testing.assert_array_equal(gravity(arm, Q), g0)


def test_rotational_inertia_adds_angular_terms_only():
    arm = load_named_arm("panda", "position")
    H0 = mass_matrix(arm, Q)
    inertia = (0.004, 0.006, 0.003, 0.001, -0.0005, 0.0002)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    inertia_matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    loaded = with_payload(arm, Payload(0.0, (0.0, 0.0, 0.0), inertia))
    Jc, R = point_jacobian(arm, Q, (0.0, 0.0, 0.0))
    np.testing.assert_allclose(mass_matrix(loaded, Q) - H0, Jc[3:].T @ R @ inertia_matrix @ R.T @ Jc[3:],
                               atol=1e-12)
    np.testing.assert_allclose(gravity(loaded, Q), gravity(arm, Q), atol=1e-12)


def test_carrier_restores_the_model_exactly_and_blend_is_linear():
    arm = load_named_arm("panda", "position")
    carrier = PayloadCarrier(arm)
    own = arm.model.inertias[carrier.joint].copy()
    carrier.set(Payload(2.0, (0.0, 0.1, 0.0), (0.01, 0.01, 0.01, 0.0, 0.0, 0.0)))
    assert arm.model.inertias[carrier.joint].mass == pytest.approx(own.mass + 2.0)
    carrier.set(Payload())
    assert arm.model.inertias[carrier.joint] == own
    a, b = Payload(1.0, (0.0, 0.0, 0.1)), Payload(3.0, (0.0, 0.0, 0.3), (0.02, 0.02, 0.01, 0, 0, 0))
    half = blend(a, b, 0.5)
    assert half.mass == pytest.approx(2.0)
    assert half.com[2] == pytest.approx((1.0 * 0.1 + 3.0 * 0.3) / 4.0)  # the mass-weighted centre
    H = [mass_matrix(with_payload(arm, p), Q) for p in (a, half, b)]
    np.testing.assert_allclose(H[1], 0.5 * (H[0] + H[2]), atol=1e-12)  # linear in the body
    assert blend(a, b, 0.0) is a and blend(a, b, 1.0) is b


@pytest.mark.parametrize("mass, com, inertia, words", [
    (-1.0, (0, 0, 0), (0,) * 6, "payload_mass"),
    (float("nan"), (0, 0, 0), (0,) * 6, "payload_mass"),
    (2000.0, (0, 0, 0), (0,) * 6, "payload_mass"),
    (1.0, (0, 0), (0,) * 6, "payload_com"),
    (1.0, (0, 0, 11.0), (0,) * 6, "payload_com"),
    (1.0, (0, 0, float("inf")), (0,) * 6, "payload_com"),
    (1.0, (0, 0, 0), (0,) * 5, "payload_inertia"),
    (1.0, (0, 0, 0), (-0.1, 0.1, 0.1, 0, 0, 0), "positive semi-definite"),
    (1.0, (0, 0, 0), (0.01, 0.01, 0.05, 0, 0, 0), "triangle"),
    (1.0, "abc", (0,) * 6, "numbers"),
])
def test_bad_payloads_are_named(mass, com, inertia, words):
    why = payload_problem(mass, com, inertia)
    assert why is not None and words in why, why
    assert payload_problem(1.5, (0.0, 0.0, 0.05), (0.0019, 0.0019, 0.0012, 0, 0, 0)) is None
