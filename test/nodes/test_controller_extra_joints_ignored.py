"""A JointState with more joints than the controller uses (joint_state_broadcaster publishes the
gripper too, in its own order) is mapped by name and the extra joints are ignored, a non-finite
value in one of them included: the command is the same as without them."""

import math

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque


def test_extra_joints_are_ignored(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        names = ["gripper_left", "joint2", "joint3", "gripper_right", "joint1"]
        q = [0.01, Q0[1], Q0[2], math.nan, Q0[0]]  # the gripper's encoder is broken: not ours
        dq = [0.0, DQ0[1], DQ0[2], math.inf, DQ0[0]]
        cmd = arm.tick(0, q, dq, names=names)
        np.testing.assert_allclose(cmd, hold_torque(core, Q0, DQ0), rtol=0, atol=1e-9)
        q1 = Q0 + 0.02
        cmd = arm.tick(PERIOD_NS, [0.02, q1[1], q1[2], 0.0, q1[0]], dq, names=names)
        np.testing.assert_allclose(cmd, hold_torque(core, q1, DQ0), rtol=0, atol=1e-9)
        assert "rejected JointState" not in nodes.log_text(ctl)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
