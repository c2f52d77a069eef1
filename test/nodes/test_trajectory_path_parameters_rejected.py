"""Bad path parameters are rejected with the reason and change nothing: path: poses without
poses, path_poses with a pose repeated, a quaternion that is not unit, not 7 numbers per pose,
limits out of range; valid poses, then path: poses, are then published (one parameter at a
time: path: poses before its poses would be refused)."""

from conftest import wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from trajectory_msgs.msg import MultiDOFJointTrajectory

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
A = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
B = [0.4, 0.1, 0.0, 0.0, 0.0, 0.0, 1.0]


def test_bad_path_parameters_rejected(nodes, ros_env):
    traj = nodes.start("trajectory", "-p", "use_sim_time:=false")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference",
                                      received.append, LATCHED)
        assert wait_until(lambda: received, timeout=20.0), nodes.log_text(traj)
        for values, reason in (
            ({"path": "poses"}, "path: poses needs path_poses"),
            ({"path_poses": A + B + B}, "path_poses: pose 2 is the same as pose 1"),
            ({"path_poses": A + [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0]}, "is not unit: |q| = 2"),
            ({"path_poses": A + B[:6]}, "7 numbers per pose"),
            ({"path_max_velocity": [0.2]}, "max velocity must be two numbers"),
            ({"path_max_jerk": [10.0, 0.0]}, "max jerk (rotation) must be finite and in"),
            ({"path": "spline"}, "path: must be one of ['circle', 'poses']"),
        ):
            results = peer.set_parameters("trajectory", values)
            assert not all(r.successful for r in results), values
            assert any(reason in r.reason for r in results), [r.reason for r in results]
        assert peer.get_parameters("trajectory", ["path", "path_poses"]) == ["circle", []]
        assert len(received) == 1
        # the poses first (published only once path is poses), then path
        for values in ({"path_poses": A + B}, {"path": "poses"}):
            results = peer.set_parameters("trajectory", values)
            assert all(r.successful for r in results), [r.reason for r in results]
        assert wait_until(lambda: "path of 2 poses" in nodes.log_text(traj), timeout=20.0)
        assert wait_until(lambda: len(received) >= 3, timeout=20.0), nodes.log_text(traj)
    last = received[-1].points[-1].transforms[0].translation
    assert (last.x, last.y, last.z) == tuple(B[:3])
    assert "path of 2 poses (path_poses)" in nodes.log_text(traj)
