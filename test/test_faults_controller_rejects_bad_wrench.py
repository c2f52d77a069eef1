"""WrenchStamped with NaN/inf force or torque, or an empty frame: rejected with a throttled log
line saying why (one per second per kind, with the count of the suppressed ones); the tick uses
the last valid force, so the command equals the core's with that force; the next valid wrench is
used again."""

import math
import time

import numpy as np
from geometry_msgs.msg import WrenchStamped

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, set_stamp
from ddarm_idic.core.control_law import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def publish_wrench(arm, stamp_ns, force, torque=(0.0, 0.0, 0.0), frame_id="ee_link"):
    msg = WrenchStamped()
    set_stamp(msg.header, stamp_ns)
    msg.header.frame_id = frame_id
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = force
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = torque
    arm.wrench_pub.publish(msg)


def bad_tick(arm, stamp_ns, **wrench):
    """A tick whose wrench is bad; returns its command (re-published like the simulator does)."""
    count = len(arm.commands)
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        publish_wrench(arm, stamp_ns, **wrench)
        arm.publish_state(stamp_ns, Q0, DQ0)
        if arm.spin_until(lambda: len(arm.commands) > count, 0.2):
            return arm.commands[count][1]
    raise AssertionError(f"no command for the tick at {stamp_ns}")


def test_bad_wrenches_are_rejected_and_the_last_valid_force_is_used(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "state_timeout:=30.0")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller()
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
        want = lambda f: core.compute(Q0, DQ0, np.asarray(f, float), hold, False).tau  # noqa: E731
        # ee_link is rotated by q1+q2+q3 from the base: a force along the base x axis there
        c, s = math.cos(Q0.sum()), math.sin(Q0.sum())
        f_good = np.array([30.0, 0.0])
        cmd = arm.tick(0, Q0, DQ0, force=[c * 30.0, -s * 30.0, 0.0], frame_id="ee_link")
        np.testing.assert_allclose(cmd, want(f_good), rtol=0, atol=1e-6)

        k = 1
        for wrench, why in (
            (dict(force=(math.nan, 0.0, 0.0)), "rejected WrenchStamped: non-finite values"),
            (dict(force=(1.0, 0.0, 0.0), torque=(0.0, 0.0, math.inf)), "rejected WrenchStamped: non-finite values"),
            (dict(force=(500.0, 0.0, 0.0), frame_id=""), "rejected WrenchStamped: unknown frame ''"),
        ):
            time.sleep(1.1)  # past the throttle interval of the previous line
            cmd = bad_tick(arm, k * PERIOD_NS, **wrench)
            np.testing.assert_allclose(cmd, want(f_good), rtol=0, atol=1e-6)
            assert wait_until(lambda: why in nodes.log_text(ctl), 5.0), (why, nodes.log_text(ctl))
            assert "using the last valid force" in nodes.log_text(ctl)
            k += 1

        # a burst of the same fault: throttled to one line per second, the rest counted
        time.sleep(1.1)
        lines = lambda: [l for l in nodes.log_text(ctl).splitlines() if "frame 'camera_link'" in l]  # noqa: E731
        for _ in range(15):
            bad_tick(arm, k * PERIOD_NS, force=(1.0, 0.0, 0.0), frame_id="camera_link")
            k += 1
        time.sleep(1.1)
        bad_tick(arm, k * PERIOD_NS, force=(1.0, 0.0, 0.0), frame_id="camera_link")
        k += 1
        assert wait_until(lambda: any("more like this" in l for l in lines()), 5.0), lines()
        assert 2 <= len(lines()) <= 4, lines()

        # the next valid wrench is used again
        cmd = arm.tick(k * PERIOD_NS, Q0, DQ0, force=[0.0, 0.0, 0.0], frame_id="base_link")
        np.testing.assert_allclose(cmd, want(zero), rtol=0, atol=1e-6)
        assert all(np.isfinite(c).all() for _, c in arm.commands)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
