"""`path: poses` (config/path_example.yaml after config/panda.yaml): /idic/reference carries
the PosePath of path_poses under the path limits, a point every 4 ms and one at every pose,
through every pose exactly (position; rotation the pose's quaternion up to sign), at rest
there, in frame_id; the log names the path."""

import numpy as np
import yaml
from conftest import REPO, wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.pose_path import PosePath, poses_from_flat

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
EXAMPLE = REPO / "config" / "path_example.yaml"


def ns(duration):
    return duration.sec * 1_000_000_000 + duration.nanosec


def test_path_of_poses_from_parameters(nodes, ros_env):
    params = yaml.safe_load(EXAMPLE.read_text())["trajectory"]["ros__parameters"]
    traj = nodes.start("trajectory", "--params-file", str(EXAMPLE), "-p", "use_sim_time:=false",
                       params_file=REPO / "config" / "panda.yaml")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference",
                                      received.append, LATCHED)
        assert wait_until(lambda: received, timeout=20.0), nodes.log_text(traj)
    msg = received[-1]
    assert "path of 5 poses (path_poses)" in nodes.log_text(traj)
    assert msg.header.frame_id == "panda_link0" and list(msg.joint_names) == ["ee"]
    poses = poses_from_flat(params["path_poses"])
    path = PosePath(poses, params["path_max_velocity"], params["path_max_acceleration"],
                    params["path_max_jerk"])
    times = [ns(p.time_from_start) for p in msg.points]
    expected = sorted(set(range(0, path.knot_times_ns[-1], 4_000_000)) | set(path.knot_times_ns))
    assert times == expected
    at = dict(zip(times, msg.points))
    for (position, q), knot in zip(poses, path.knot_times_ns):
        point = at[knot]
        t = point.transforms[0]
        assert [t.translation.x, t.translation.y, t.translation.z] == position
        got = np.array([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])
        assert min(np.abs(got - q).max(), np.abs(got + q).max()) < 1e-12
        v, a = point.velocities[0], point.accelerations[0]
        assert [v.linear.x, v.linear.y, v.linear.z] == [0.0] * 3
        assert [v.angular.x, v.angular.y, v.angular.z] == [0.0] * 3
        assert [a.linear.x, a.linear.y, a.linear.z] == [0.0] * 3
    # in between: the module's path, as published
    for point, t_ns in list(zip(msg.points, times))[::37]:
        p, v, a = path.sample(t_ns * 1e-9)
        tr = point.transforms[0].translation
        assert np.allclose([tr.x, tr.y, tr.z], p, atol=1e-15, rtol=0)
        lin = point.velocities[0].linear
        assert np.allclose([lin.x, lin.y, lin.z], v, atol=1e-15, rtol=0)
    speeds = [np.linalg.norm([p.velocities[0].linear.x, p.velocities[0].linear.y,
                              p.velocities[0].linear.z]) for p in msg.points]
    assert max(speeds) <= params["path_max_velocity"][0] * (1 + 1e-9)
