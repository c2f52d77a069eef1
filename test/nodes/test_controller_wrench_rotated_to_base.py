"""The wrench is transformed from its header.frame_id to the base frame with the model's frames.

For this planar arm (all joint axes along z, ee_link fixed to link3 without rotation)
the ee_link frame is the base frame rotated about z by q1 + q2 + q3: an independent
derivation of the rotation the node must apply.
"""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def _rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def test_ee_link_force_is_rotated_into_the_base_frame(nodes, ros_env):
    ctl = nodes.start("idic_controller")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
        f_ee = np.array([40.0, -15.0, 0.0])
        f_base = _rot_z(Q0.sum()) @ f_ee[:2]
        assert np.abs(f_base - f_ee[:2]).max() > 10.0  # the frames really differ at Q0

        cmd = arm.tick(0, Q0, DQ0, force=f_ee, frame_id="ee_link")
        assert arm.spin_until(lambda: arm.contact_forces, 5.0)
        used = arm.contact_forces[-1]
        assert used.header.frame_id == "base_link"
        np.testing.assert_allclose([used.wrench.force.x, used.wrench.force.y], f_base, atol=1e-9)
        assert used.wrench.force.z == 0.0
        np.testing.assert_allclose(cmd, core.compute(Q0, DQ0, f_base, hold, False).tau, rtol=0, atol=1e-9)

        # a wrench in a frame the model does not have is rejected, never turned into force
        count = len(arm.contact_forces)
        arm.tick(PERIOD_NS, Q0, DQ0, force=[500.0, 0.0, 0.0], frame_id="camera_link")
        assert arm.spin_until(lambda: len(arm.contact_forces) > count, 5.0)
        assert wait_until(lambda: "unknown frame 'camera_link'" in nodes.log_text(ctl), 5.0)
        used = arm.contact_forces[-1]
        np.testing.assert_allclose([used.wrench.force.x, used.wrench.force.y], f_base, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
