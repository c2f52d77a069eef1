"""~/path (nav_msgs/Path): a valid path in frame_id replaces the published circle (started at
now + start_delay, through its poses); a path in another frame, with a pose in another frame,
with no pose, with a quaternion that is not unit or a NaN, or repeating a pose is rejected with
the reason in the log and nothing is re-published; setting ``path`` brings the circle back."""

import math

from conftest import wait_until
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from trajectory_msgs.msg import MultiDOFJointTrajectory

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
GOOD = [(0.30, 0.00, 0.0), (0.40, 0.05, 0.0), (0.35, -0.10, 0.0)]


def path_message(points, frame="base_link", q=(0.0, 0.0, 0.0, 1.0), pose_frame=""):
    msg = Path()
    msg.header.frame_id = frame
    for x, y, z in points:
        pose = PoseStamped()
        pose.header.frame_id = pose_frame
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        o = pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        msg.poses.append(pose)
    return msg


def test_path_topic_taken_or_rejected(nodes, ros_env):
    traj = nodes.start("trajectory", "-p", "use_sim_time:=false")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference",
                                      received.append, LATCHED)
        assert wait_until(lambda: received, timeout=20.0), nodes.log_text(traj)
        assert len(received[-1].points) == 1501  # the circle
        publisher = peer.node.create_publisher(Path, "/trajectory/path", QoSProfile(depth=1))
        assert peer.wait_for_match(publisher), nodes.log_text(traj)

        publisher.publish(path_message(GOOD))
        assert wait_until(lambda: len(received) >= 2, timeout=20.0), nodes.log_text(traj)
        taken = received[-1]
        assert "~/path: 3 poses taken" in nodes.log_text(traj)
        assert "path of 3 poses (~/path)" in nodes.log_text(traj)
        first = taken.points[0].transforms[0].translation
        last = taken.points[-1].transforms[0].translation
        assert (first.x, first.y, first.z) == GOOD[0] and (last.x, last.y, last.z) == GOOD[-1]
        assert any((p.transforms[0].translation.x, p.transforms[0].translation.y) == GOOD[1][:2]
                   for p in taken.points)

        bad = [
            (path_message(GOOD, frame="map"), "its frame_id 'map' is not frame_id 'base_link'"),
            (path_message(GOOD, pose_frame="odom"), "pose 0 is in frame 'odom'"),
            (path_message([]), "a path needs at least one pose"),
            (path_message(GOOD, q=(0.0, 0.0, 0.0, 0.0)), "is not unit: |q| = 0"),
            (path_message(GOOD, q=(0.0, 0.0, 0.0, 1.1)), "is not unit: |q| = 1.1"),
            (path_message([(0.3, math.nan, 0.0)]), "pose 0: position[1] is not finite"),
            (path_message([GOOD[0], GOOD[0]]), "pose 1 is the same as pose 0"),
        ]
        for count, (msg, reason) in enumerate(bad, start=1):
            publisher.publish(msg)
            assert wait_until(lambda c=count: nodes.log_text(traj).count("rejected ~/path") >= c,
                              timeout=20.0), nodes.log_text(traj)
            assert "rejected ~/path: " in nodes.log_text(traj)
            assert reason in nodes.log_text(traj), (reason, nodes.log_text(traj))
        assert "the published path is unchanged" in nodes.log_text(traj)
        assert len(received) == 2  # nothing re-published

        results = peer.set_parameters("trajectory", {"path": "circle"})
        assert results[0].successful, results[0].reason
        assert wait_until(lambda: len(received) >= 3, timeout=30.0), nodes.log_text(traj)
    assert len(received[-1].points) == 1501  # the circle again, same start time
    assert received[-1].header.stamp == taken.header.stamp
    assert traj.poll() is None and "Traceback" not in nodes.log_text(traj)
