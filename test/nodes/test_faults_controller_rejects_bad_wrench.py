"""WrenchStamped with NaN/inf force or torque, or an empty or unknown frame: rejected with a log
line saying why; the tick uses the last valid force while its stamp is at most the stale timeout
(50 ms of stamp time) older than the tick, then f = 0; the next valid wrench is used again.  The
log is throttled to one line per second per kind, and no rejection is lost: every one is a line
or counted in the next line's "(N more like this ...)"."""

import math
import re
import time

import numpy as np
from geometry_msgs.msg import WrenchStamped

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, set_stamp
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position

MAX_AGE_NS = 50_000_000  # the stale timeout: max(10 control periods, stale_timeout_min 0.05 s)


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


def frame_lines(log):
    return [line for line in log.splitlines() if "rejected WrenchStamped: unknown frame" in line]


def test_bad_wrenches_are_rejected_and_the_last_valid_force_is_used(nodes, ros_env):
    ctl = nodes.start("idic_controller")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
        want = lambda f: core.compute(Q0, DQ0, np.asarray(f, float), hold, False).tau  # noqa: E731
        # ee_link is rotated by q1+q2+q3 from the base: a force along the base x axis there
        c, s = math.cos(Q0.sum()), math.sin(Q0.sum())
        f_good = np.array([30.0, 0.0])
        cmd = arm.tick(0, Q0, DQ0, force=[c * 30.0, -s * 30.0, 0.0], frame_id="ee_link")
        np.testing.assert_allclose(cmd, want(f_good), rtol=0, atol=1e-6)
        assert np.abs(want(f_good) - want(zero)).max() > 1.0  # the force is visible in the torque

        k = 1
        for wrench, why in (
            (dict(force=(math.nan, 0.0, 0.0)), "rejected WrenchStamped: non-finite values"),
            (dict(force=(1.0, 0.0, 0.0), torque=(0.0, 0.0, math.inf)), "rejected WrenchStamped: non-finite values"),
            (dict(force=(500.0, 0.0, 0.0), frame_id=""), "rejected WrenchStamped: unknown frame ''"),
        ):
            cmd = bad_tick(arm, k * PERIOD_NS, **wrench)
            np.testing.assert_allclose(cmd, want(f_good), rtol=0, atol=1e-6)  # the last valid force
            assert wait_until(lambda: why in nodes.log_text(ctl), 5.0), (why, nodes.log_text(ctl))
            k += 1
        assert "using the last valid force" in nodes.log_text(ctl)

        # a burst of one kind: the last valid force while it is young enough by stamp, then f = 0
        sent = 1  # the empty frame above was of this kind too
        for _ in range(15):
            cmd = bad_tick(arm, k * PERIOD_NS, force=(1.0, 0.0, 0.0), frame_id="camera_link")
            young = k * PERIOD_NS <= MAX_AGE_NS
            np.testing.assert_allclose(cmd, want(f_good if young else zero), rtol=0, atol=1e-6)
            k += 1
            sent += 1
        # go on until a line reports the suppressed ones (the throttle's second passed)
        lines = len(frame_lines(nodes.log_text(ctl)))
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:
            bad_tick(arm, k * PERIOD_NS, force=(1.0, 0.0, 0.0), frame_id="camera_link")
            k += 1
            sent += 1
            if wait_until(lambda: len(frame_lines(nodes.log_text(ctl))) > lines, 0.1):
                break
        found = frame_lines(nodes.log_text(ctl))
        assert "more like this" in found[-1], found
        suppressed = sum(int(n) for n in re.findall(r"\((\d+) more like this", "\n".join(found)))
        assert suppressed >= 1 and len(found) >= 2
        assert len(found) + suppressed == sent  # none lost: a line or counted in the next one

        # the next valid wrench is used again
        f_new = np.array([0.0, -12.0, 0.0])
        cmd = arm.tick(k * PERIOD_NS, Q0, DQ0, force=f_new, frame_id="base_link")
        np.testing.assert_allclose(cmd, want(f_new[:2]), rtol=0, atol=1e-6)
        assert all(np.isfinite(c).all() for _, c in arm.commands)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
