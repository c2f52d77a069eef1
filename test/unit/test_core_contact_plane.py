"""The contact plane (point, normal, stiffness) pressed by the end-effector origin, any arm.

* f = K_e * penetration * normal on the environment, zero on the free side; bad planes rejected;
* on the planar arm the plane x = 0.65 m with normal +x is the paper's Wall: the same
  simulated motion pressed into it (to rounding), although the plane acts on the base-frame
  position rows and the wall on the task coordinates;
* on the Panda (pose task) the arm feels exactly -J_v^T f (forward dynamics computed here
  independently), whatever its task rows; the force reaches the controller as the task rows
  of the wrench (f; 0), and in the base frame as ``contact_force``.
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.kinematics import LWA, end_effector_pose, end_effector_position, jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import panda_urdf_path
from ddarm_idic.core.simulation import ArmSimulator
from panda_cases import panda

PLANAR = load_arm_model()


def test_force_and_penetration():
    plane = ContactPlane.through((0.0, 0.0, 0.33), (0.0, 0.0, -2.0), stiffness=1e5)
    assert plane.normal == (0.0, 0.0, -1.0)
    np.testing.assert_array_equal(plane.force(np.array([0.4, 0.1, 0.34])), np.zeros(3))
    f = plane.force(np.array([0.4, 0.1, 0.33 - 2e-3]))
    np.testing.assert_allclose(f, [0.0, 0.0, -200.0], rtol=1e-9)  # on the environment: downwards
    assert plane.signed_distance(np.array([0.0, 0.0, 0.5])) == pytest.approx(-0.17)


@pytest.mark.parametrize("kwargs", [
    {"normal": (1.0, 1.0, 0.0)}, {"normal": (1.0, 0.0)}, {"point": (0.0, np.nan, 0.0)},
    {"stiffness": -1.0}, {"stiffness": np.inf},
])
def test_bad_planes_are_rejected(kwargs):
    with pytest.raises(ValueError):
        ContactPlane(**kwargs)


def pressed_configuration(arm, target, seed):
    """Joint positions that put the end-effector's position rows at ``target``."""
    q = np.array(seed, dtype=float)
    for _ in range(100):
        q = q + np.linalg.pinv(jacobian(arm, q)[: len(target)]) @ (target - end_effector_position(arm, q))
    return q


def test_plane_equals_the_paper_wall_on_the_planar_arm():
    q0 = pressed_configuration(PLANAR, np.array([0.652, 0.05]), (-0.3, 0.5, 0.4))
    runs = []
    for contact in (Wall(), ContactPlane(point=(0.65, 0.0, 0.0), normal=(1.0, 0.0, 0.0))):
        sim = ArmSimulator(PLANAR, contact, q0)
        sim.set_torque(np.array([5.0, -2.0, 1.0]))
        forces = []
        for _ in range(500):
            sim.step()
            forces.append(sim.force.copy())
        runs.append((sim.q.copy(), sim.dq.copy(), np.array(forces), sim.contact_force))
    (q_wall, dq_wall, f_wall, c_wall), (q_plane, dq_plane, f_plane, c_plane) = runs
    assert np.abs(f_wall[:, 0]).max() > 100.0  # it was pressed in
    np.testing.assert_allclose(q_plane, q_wall, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dq_plane, dq_wall, rtol=0, atol=1e-9)
    np.testing.assert_allclose(f_plane, f_wall, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(c_plane, c_wall, atol=1e-9)


def test_panda_feels_minus_jv_transpose_f():
    arm = panda("pose")
    seed = (0.0, -0.3, 0.0, -1.8, 0.0, 1.6, 0.8)
    p0, _ = end_effector_pose(arm, np.array(seed))
    plane = ContactPlane.through(p0 + np.array([0.0, 0.0, 0.002]), (1.0, 0.5, -1.0))
    sim = ArmSimulator(arm, plane, np.array(seed), dq0=np.full(arm.n, 0.1), integrator="rk4")
    f3 = plane.force(p0)
    assert np.linalg.norm(f3) > 100.0
    np.testing.assert_allclose(sim.contact_force, f3, atol=1e-12)
    np.testing.assert_allclose(sim.force, np.concatenate((f3, np.zeros(3))), atol=1e-12)  # task rows
    tau = np.array([3.0, -10.0, 2.0, 5.0, 1.0, -1.0, 0.5])
    sim.set_torque(tau)
    data = arm.model.createData()
    J_v = pin.computeFrameJacobian(arm.model, data, sim.q, arm.ee_frame_id, LWA)[:3]
    expected = pin.aba(arm.model, data, sim.q, sim.dq, tau - J_v.T @ f3)
    np.testing.assert_allclose(sim._acceleration(sim.q, sim.dq), expected, rtol=1e-12, atol=1e-12)
    # a position task on x, y only: the simulator still applies the full force (physics is not the task's)
    xy = load_arm_model(panda_urdf_path(), ee_frame="panda_hand_tcp", task_axes=("x", "y"),
                        locked_joints=("panda_finger_joint1", "panda_finger_joint2"))
    sim_xy = ArmSimulator(xy, plane, np.array(seed), dq0=np.full(xy.n, 0.1))
    sim_xy.set_torque(tau)
    np.testing.assert_allclose(sim_xy._acceleration(sim_xy.q, sim_xy.dq), expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sim_xy.force, f3[:2], atol=1e-12)


def test_contact_replaced_while_running():
    """A contact swapped between steps (as the simulator node does on a parameter change) acts
    from the next step on: the force is that of the new contact at the current state."""
    q0 = pressed_configuration(PLANAR, np.array([0.652, 0.05]), (-0.3, 0.5, 0.4))
    sim = ArmSimulator(PLANAR, Wall(), q0)
    sim.step()
    assert sim.force[0] > 100.0
    sim.wall = None
    np.testing.assert_array_equal(sim.force, [0.0, 0.0])
    np.testing.assert_array_equal(sim.contact_force, np.zeros(3))
    free = ArmSimulator(PLANAR, None, sim.q, sim.dq)
    sim.step(), free.step()
    np.testing.assert_array_equal(sim.q, free.q)
    sim.wall = ContactPlane(point=(0.6, 0.0, 0.0), normal=(1.0, 0.0, 0.0))
    assert sim.force[0] > 5000.0 and sim.contact_force[0] == sim.force[0]
    sim.step()
    assert np.all(np.isfinite(sim.q))
