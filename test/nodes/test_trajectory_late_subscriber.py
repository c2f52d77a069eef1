"""The reference is transient-local: a subscriber that joins later gets it, and it is the
core CirclePath sampled at 250 Hz, stamped with the start time on the sim clock."""

import time

import numpy as np
from conftest import wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.trajectory import CirclePath

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_late_subscriber_gets_the_sampled_circle(nodes, ros_env):
    traj = nodes.start("trajectory")
    with RosPeer(ros_env) as peer:
        clock = peer.node.create_publisher(Clock, "/clock", 10)
        assert peer.wait_for_subscriber("/clock"), nodes.log_text(traj)
        msg = Clock()
        msg.clock.sec = 10

        def published():
            # sim time 10 s: the path starts at 10.5 s; re-sent because a first message on a
            # fresh volatile publisher can be lost while the endpoints are still matching
            clock.publish(msg)
            return "published 1501 points" in nodes.log_text(traj)

        assert wait_until(published, timeout=10.0, interval=0.2), nodes.log_text(traj)
        time.sleep(0.5)
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", received.append, LATCHED)
        assert wait_until(lambda: received, timeout=10.0)
    ref = received[-1]
    assert len(received) == 1
    assert (ref.header.stamp.sec, ref.header.stamp.nanosec) == (10, 500_000_000)
    assert ref.header.frame_id == "base_link"
    assert list(ref.joint_names) == ["ee"]
    path = CirclePath()  # the configured defaults: c = (0.45, 0), R = 0.25, T = 6, theta0 = pi
    times = [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in ref.points]
    assert len(times) == 1501
    assert np.allclose(times, np.arange(1501) / 250.0, atol=1e-12, rtol=0.0)
    assert times[-1] == 6.0
    for point, t in zip(ref.points, times):
        x, dx, ddx = path.sample(t)
        tr, v, a = point.transforms[0], point.velocities[0].linear, point.accelerations[0].linear
        assert np.allclose([tr.translation.x, tr.translation.y, tr.translation.z], [x[0], x[1], 0.0], atol=1e-12, rtol=0)
        assert (tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w) == (0.0, 0.0, 0.0, 1.0)
        assert np.allclose([v.x, v.y, v.z], [dx[0], dx[1], 0.0], atol=1e-12, rtol=0)
        assert np.allclose([a.x, a.y, a.z], [ddx[0], ddx[1], 0.0], atol=1e-12, rtol=0)
    # rest to rest, from and back to (0.2, 0), reaching x = 0.70 m halfway
    mid = ref.points[750].transforms[0].translation
    assert abs(mid.x - 0.70) < 1e-12
