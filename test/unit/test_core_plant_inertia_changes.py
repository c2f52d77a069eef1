"""The plant of a model-mismatch run (:func:`ddarm_idic.core.model.with_inertia_changes`):
scaling every link's inertia by s scales the mass matrix H(q) and the gravity torque by s
(both are linear in the inertias); a point payload m at the end-effector origin adds
m J_v^T J_v to H and -m J_v^T g to the gravity torque (J_v the origin's linear Jacobian);
the controller's model is left as it was; bad values are refused."""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.model import ModelError, load_arm_model, with_inertia_changes
from ddarm_idic.core.robots import load_named_arm


def mass_matrix(arm, q):
    data = arm.model.createData()
    H = pin.crba(arm.model, data, q)
    return np.triu(H) + np.triu(H, 1).T


def gravity(arm, q):
    return pin.computeGeneralizedGravity(arm.model, arm.model.createData(), q)


def linear_jacobian(arm, q):
    data = arm.model.createData()
    J = pin.computeFrameJacobian(arm.model, data, q, arm.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
    return J[:3]


@pytest.fixture(scope="module")
def panda():
    return load_named_arm("panda", "pose")


@pytest.mark.parametrize("scale", [0.5, 1.3])
def test_link_scale_scales_mass_matrix_and_gravity(panda, scale):
    plant = with_inertia_changes(panda, link_mass_scale=scale)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1.0, 1.0, panda.n)
        np.testing.assert_allclose(mass_matrix(plant, q), scale * mass_matrix(panda, q),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(gravity(plant, q), scale * gravity(panda, q), rtol=1e-12,
                                   atol=1e-12)


def test_payload_is_a_point_mass_at_the_end_effector(panda):
    m = 2.5
    plant = with_inertia_changes(panda, payload_mass=m)
    g = panda.model.gravity.linear
    q = np.array([0.1, -0.6, 0.2, -2.0, 0.3, 1.4, 0.5])
    Jv = linear_jacobian(panda, q)
    np.testing.assert_allclose(mass_matrix(plant, q) - mass_matrix(panda, q), m * Jv.T @ Jv,
                               atol=1e-12)
    np.testing.assert_allclose(gravity(plant, q) - gravity(panda, q), -m * Jv.T @ g, atol=1e-10)


def test_controller_model_untouched_and_kinematics_kept():
    arm = load_arm_model()
    before = [arm.model.inertias[i].mass for i in range(1, arm.model.njoints)]
    plant = with_inertia_changes(arm, link_mass_scale=2.0, payload_mass=1.0)
    assert [arm.model.inertias[i].mass for i in range(1, arm.model.njoints)] == before
    assert plant.model is not arm.model
    q = np.array([0.3, 0.7, -0.4])
    np.testing.assert_array_equal(linear_jacobian(plant, q), linear_jacobian(arm, q))
    np.testing.assert_array_equal(plant.effort_limits, arm.effort_limits)
    assert plant.joint_names == arm.joint_names and list(plant.task_axes) == list(arm.task_axes)


@pytest.mark.parametrize("scale, payload", [(0.0, 0.0), (-1.0, 0.0), (float("nan"), 0.0),
                                            (float("inf"), 0.0), (1.0, -0.1),
                                            (1.0, float("nan"))])
def test_bad_values_refused(scale, payload):
    with pytest.raises(ModelError, match="link mass scale|payload mass"):
        with_inertia_changes(load_arm_model(), link_mass_scale=scale, payload_mass=payload)
