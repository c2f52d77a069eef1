"""F/T conventions: ft_sign on_sensor (the sensor reports the force on itself: f = -reading) and a
bias taken by ~/zero_ft_sensor (std_srvs/Trigger): with the arm in free space, the reading is the
bias; zeroed, it becomes ft_bias (visible through the parameter services) and later readings are
used minus it, so the force used is exactly the force on the environment (rotated into the base
frame), and the command the core's with it."""

import math

import numpy as np
from std_srvs.srv import Trigger

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position

BIAS = np.array([5.0, -3.0, 2.0])  # in ee_link: what the sensor reads with nothing touching


def to_ee(f_base):
    """Base-frame vector into ee_link (rotated by q1 + q2 + q3 about z at Q0)."""
    c, s = math.cos(Q0.sum()), math.sin(Q0.sum())
    return np.array([c * f_base[0] + s * f_base[1], -s * f_base[0] + c * f_base[1], f_base[2]])


def test_sign_and_zeroing(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "ft_sign:=on_sensor")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
        # free space, not zeroed: the bias is taken for a force (with the sign flipped)
        arm.tick(0, Q0, DQ0, force=BIAS, frame_id="ee_link")
        assert arm.spin_until(lambda: arm.contact_forces, 5.0)
        used = arm.contact_forces[-1].wrench.force
        assert math.hypot(used.x, used.y) > 4.0

        client = arm.node.create_client(Trigger, "/idic_controller/zero_ft_sensor")
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert arm.spin_until(future.done, 10.0)
        assert future.result().success, future.result().message
        assert "ft_bias" in future.result().message
        np.testing.assert_allclose(arm.get_parameters("ft_bias")[0], [*BIAS, 0.0, 0.0, 0.0], atol=1e-12)

        # pressing on a wall: the sensor reads the bias minus the force on the environment
        f_env = np.array([35.0, -10.0, 0.0])  # base frame, on the environment
        reading = BIAS - to_ee(f_env)
        count = len(arm.contact_forces)
        cmd = arm.tick(PERIOD_NS, Q0, DQ0, force=reading, frame_id="ee_link")
        assert arm.spin_until(lambda: len(arm.contact_forces) > count, 5.0)
        used = arm.contact_forces[-1].wrench.force
        np.testing.assert_allclose([used.x, used.y], f_env[:2], atol=1e-9)
        np.testing.assert_allclose(cmd, core.compute(Q0, DQ0, f_env[:2], hold, False).tau, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0


def test_zeroing_without_a_wrench_fails_with_the_reason(nodes, ros_env):
    ctl = nodes.start("idic_controller")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        client = arm.node.create_client(Trigger, "/idic_controller/zero_ft_sensor")
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert arm.spin_until(future.done, 10.0)
        assert not future.result().success
        assert "no valid WrenchStamped" in future.result().message
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
