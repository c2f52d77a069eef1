"""Trajectory parameters: a valid change re-publishes the path (same start time); bad values
are rejected with a reason and the published path and parameters stay as they were."""

import math

from conftest import wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from trajectory_msgs.msg import MultiDOFJointTrajectory

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_parameter_changes_republish_and_bad_values_are_rejected(nodes, ros_env):
    # wall clock here: the path is published at start, no /clock needed
    traj = nodes.start("trajectory", "-p", "use_sim_time:=false")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", received.append, LATCHED)
        assert wait_until(lambda: received, timeout=15.0), nodes.log_text(traj)
        first = received[-1]

        for values, reason in (
            ({"radius": -0.1}, "out of range"),
            ({"center": [0.1, 0.2, 0.3, 0.4]}, "center: must have 3 elements"),  # 2: planar, 3: in space
            ({"center": [0.1, math.inf]}, "center: element 1: must be a finite number"),
            ({"sample_rate": 2.0e4}, "exceeds"),  # 120 001 points for 6 s
            ({"frame_id": ""}, "frame_id: must not be empty"),
        ):
            results = peer.set_parameters("trajectory", values)
            assert not all(r.successful for r in results), values
            assert any(reason in r.reason for r in results), [r.reason for r in results]
        assert len(received) == 1  # nothing re-published (checked again below: the next one is the change)
        assert peer.get_parameters("trajectory", ["radius", "center", "frame_id"]) == [0.25, [0.45, 0.0], "base_link"]

        results = peer.set_parameters("trajectory", {"radius": 0.1})
        assert results[0].successful, results[0].reason
        assert wait_until(lambda: len(received) >= 2, timeout=30.0)
    assert len(received) == 2, len(received)  # published in order: a rejected set would have come first
    second = received[-1]
    assert second.header.stamp == first.header.stamp
    start = second.points[0].transforms[0].translation
    half = second.points[750].transforms[0].translation
    assert math.isclose(start.x, 0.35, abs_tol=1e-12) and math.isclose(half.x, 0.55, abs_tol=1e-12)
