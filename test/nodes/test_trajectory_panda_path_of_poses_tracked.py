"""A path of five poses on the Panda (config/path_example.yaml: a 10 cm square in the plane
x = 0.45 m, the hand pointing down and turned 45 degrees about z at the third corner), timed by
the trajectory node and followed through the nodes in lockstep (trajectory, controller and
simulator on config/panda.yaml): the published reference is C² — its velocities are the
derivative of its positions and its accelerations that of its velocities, with no step
between samples beyond what the jerk limit allows — and the hand tracks it within 0.5 mm and
1 mrad at every tick."""

import numpy as np
import pinocchio as pin
import yaml
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory

from conftest import REPO, wait_until
from drive_harness import LATCHED, PANDA, drive

PATH = REPO / "config" / "path_example.yaml"
JERK = 10.0  # m/s^3: path_max_jerk's translation in config/path_example.yaml
START_DELAY = 0.5  # s: config/panda.yaml's trajectory start_delay


def published_path(client, nodes):
    """Start the trajectory node on a clock of this test's (t = 0) and take its path."""
    seen = []
    client.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", seen.append,
                                    LATCHED)
    clock = client.node.create_publisher(Clock, "/clock", 10)
    traj = nodes.start("trajectory", "--params-file", str(PATH), params_file=PANDA)

    def published():
        clock.publish(Clock())  # t = 0, until the node has stamped its path
        return seen

    assert wait_until(published, 60.0), nodes.log_text(traj)
    client.node.destroy_publisher(clock)
    return seen[-1]


def samples(msg):
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    p = np.array([[p.transforms[0].translation.x, p.transforms[0].translation.y,
                   p.transforms[0].translation.z] for p in msg.points])
    v = np.array([[p.velocities[0].linear.x, p.velocities[0].linear.y,
                   p.velocities[0].linear.z] for p in msg.points])
    a = np.array([[p.accelerations[0].linear.x, p.accelerations[0].linear.y,
                   p.accelerations[0].linear.z] for p in msg.points])
    return t, p, v, a


def test_path_of_poses_is_c2_and_tracked(nodes, ros_env):
    path = {}
    run = drive(nodes, ros_env, 6.0, panda=True, wait_log="reference: ",
                controller=("-p", "wait_for_reference:=true"),
                before=lambda client: path.setdefault("msg", published_path(client, nodes)))
    t, p, v, a = samples(path["msg"])
    dt = np.diff(t)
    assert len(t) > 100 and (dt > 0).all() and dt.max() <= 0.004 + 1e-9
    duration = t[-1]
    assert START_DELAY + duration < 6.0, duration  # the run covers the whole path
    # C²: the derivative of the sampled positions is the published velocity, that of the
    # velocities the published acceleration (np.gradient: second order on uneven samples; the
    # jerk is piecewise constant, so the differences are exact but at a jerk switch, where they
    # are off by at most jerk * dt); consecutive accelerations differ by at most jerk * dt
    h = dt.max()
    np.testing.assert_allclose(np.gradient(p, t, axis=0), v, rtol=0, atol=JERK * h**2)
    np.testing.assert_allclose(np.gradient(v, t, axis=0), a, rtol=0, atol=2 * JERK * h)
    steps = np.linalg.norm(np.diff(a, axis=0), axis=1).max(axis=None)
    assert (np.abs(np.diff(a, axis=0)) <= JERK * dt[:, None] * (1 + 1e-6) + 1e-9).all(), steps
    corners = np.array(path_poses())[:, :3]
    for corner in corners:  # every pose is on the path
        assert np.linalg.norm(p - corner, axis=1).min() < 1e-9, corner
    # tracked: the controller's error at every tick of the path and after it
    moving = run.at(START_DELAY)
    position = np.linalg.norm(run.e[moving:, :3], axis=1).max()
    orientation = np.linalg.norm(run.e_o[moving:], axis=1).max()
    qx, qy, qz, qw = path_poses()[-1][3:]
    R_last = np.asarray(pin.Quaternion(qw, qx, qy, qz).toRotationMatrix())
    print(f"path {duration:.3f} s, {len(t)} points; max error {position * 1e3:.4f} mm, "
          f"{orientation * 1e3:.4f} mrad; largest command step {run.largest_command_step():.3f} "
          "N m")
    assert position < 0.5e-3 and orientation < 1e-3
    assert np.linalg.norm(run.p[-1] - corners[-1]) < 0.5e-3
    assert np.linalg.norm(pin.log3(R_last @ run.R[-1].T)) < 1e-3


def path_poses():
    flat = yaml.safe_load(PATH.read_text())["trajectory"]["ros__parameters"]["path_poses"]
    return [flat[i:i + 7] for i in range(0, len(flat), 7)]
