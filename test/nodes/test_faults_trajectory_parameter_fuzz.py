"""Every trajectory parameter fuzzed through set_parameters (wrong types, unset, negative, zero,
huge, non-finite, wrong lengths): the node stays up and keeps serving the path, bad values are
rejected with a reason and the old value stays in force. See test/param_fuzz.py."""

import math

from conftest import wait_until
from param_fuzz import fuzz_node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Values the trajectory node takes (everything else fuzzed must be rejected).
ACCEPTED = {
    "center": {"negative", "zero", "length: one more"},  # any finite centre; 3 values: in space
    "orientation": {"zero"},  # [0, 0, 0, 1]: the identity again
    "normal": {"zero"},  # [0, 0, 1]: the planar circle's own normal again
    "end_orientation": {"length: empty"},  # empty (the default): a fixed orientation
    "start_angle": {"negative", "zero"},
    "clockwise": {"flipped"},
    "start_delay": {"zero"},
    "frame_id": {"nonsense", "huge"},  # any non-empty frame name
    "path_poses": {"length: empty"},  # empty (the default): no poses, the circle published
}


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_trajectory_survives_parameter_fuzzing(nodes, ros_env):
    traj = nodes.start("trajectory", "-p", "use_sim_time:=false")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", received.append, LATCHED)
        assert wait_until(lambda: received, timeout=20.0), nodes.log_text(traj)
        fuzz_node(peer, "trajectory", ACCEPTED)
        # accepted values (and their restores) re-published the path, with the same start time
        assert wait_until(lambda: len(received) > 10, timeout=10.0), len(received)
        # a restart is the last publication, told apart by its new start time (re-publications
        # may still be on the way; a depth-1 reader may skip some): the path is the original one
        first_start = stamp_ns(received[0])
        assert all(stamp_ns(m) == first_start for m in received)
        response = peer.call(Trigger, "/trajectory/start", Trigger.Request())
        assert response is not None and response.success, response
        assert wait_until(lambda: stamp_ns(received[-1]) > first_start, timeout=30.0), nodes.log_text(traj)
        last = received[-1]
        assert last.header.frame_id == "base_link" and len(last.points) == 1501
        start = last.points[0].transforms[0].translation
        assert math.isclose(start.x, 0.2, abs_tol=1e-12) and math.isclose(start.y, 0.0, abs_tol=1e-12)
    assert traj.poll() is None, nodes.log_text(traj)
    assert "Traceback" not in nodes.log_text(traj)
