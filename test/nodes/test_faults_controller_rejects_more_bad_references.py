"""More bad references than test_controller_rejects_bad_reference.py tries: non-finite velocity or
acceleration, a negative or repeated time, no points, a point without velocities. Each is rejected
with the reason, the hold torque stays exactly as it was, and a good reference is taken after."""

import math

import numpy as np
from geometry_msgs.msg import Transform, Twist
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from conftest import wait_until
from test_controller_harness import DQ0, NO_JOIN, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque, set_stamp

FAR = [[0.5, 0.3]] * 3
ZERO = [[0.0, 0.0]] * 3


def reference(times, positions=FAR, velocities=ZERO, accelerations=ZERO, strip_velocity_of=None):
    msg = MultiDOFJointTrajectory()
    set_stamp(msg.header, 0)
    msg.header.frame_id = "base_link"
    msg.joint_names = ["ee"]
    for i, (t, p, v, a) in enumerate(zip(times, positions, velocities, accelerations)):
        point = MultiDOFJointTrajectoryPoint()
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x, tr.translation.y = p
        tr.rotation.w = 1.0
        vel.linear.x, vel.linear.y = v
        acc.linear.x, acc.linear.y = a
        point.transforms = [tr]
        point.velocities = [] if i == strip_velocity_of else [vel]
        point.accelerations = [acc]
        ns = int(round(t * 1e9))
        point.time_from_start.sec, point.time_from_start.nanosec = ns // 10**9, ns % 10**9
        msg.points.append(point)
    return msg


BAD = [
    (reference([0.0, 0.1, 0.2], velocities=[[0.0, 0.0], [math.inf, 0.0], [0.0, 0.0]]),
     "velocity of point 1 is not finite"),
    (reference([0.0, 0.1, 0.2], accelerations=[[0.0, 0.0], [0.0, 0.0], [0.0, math.nan]]),
     "acceleration of point 2 is not finite"),
    (reference([-0.5, 0.1, 0.2]), "time of point 0 is negative"),
    (reference([0.0, 0.1, 0.1]), "times must increase strictly"),
    (reference([]), "the trajectory has no points"),
    (reference([0.0, 0.1, 0.2], strip_velocity_of=1), "point 1 needs transforms, velocities and accelerations"),
]


def test_more_bad_references_are_rejected(nodes, ros_env):
    # no joining: a taken reference must show at once in the torque
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false", *NO_JOIN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        want = hold_torque(core, Q0, DQ0)
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), want, rtol=0, atol=1e-9)
        for k, (msg, why) in enumerate(BAD, start=1):
            arm.reference_pub.publish(msg)
            assert wait_until(lambda: why in nodes.log_text(ctl), 5.0), (why, nodes.log_text(ctl))
            np.testing.assert_allclose(arm.tick(k * PERIOD_NS, Q0, DQ0), want, rtol=0, atol=1e-9)
        arm.reference_pub.publish(reference([0.0, 0.1, 0.2]))
        assert wait_until(lambda: "reference: 3 points" in nodes.log_text(ctl), 5.0)
        cmd = arm.tick((len(BAD) + 1) * PERIOD_NS, Q0, DQ0)
        assert np.abs(np.array(cmd) - want).max() > 1.0
        assert all(np.isfinite(c).all() for _, c in arm.commands)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
