"""The reference message of a circle in any plane with a slerped orientation: every point on
the plane and the circle, the turn counter-clockwise about the normal, the velocities and the
angular velocities/accelerations equal to finite differences of the published positions and
rotations (an independent derivation), the orientation from R_0 to R_1 about one fixed axis;
the planar default keeps the message it always had; bad plane/orientation parameters are
rejected with the reason (in-process node, no DDS traffic)."""

import numpy as np
import pinocchio as pin
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ddarm_idic.core.trajectory import CirclePath, SpatialCircle
from ddarm_idic.nodes.trajectory import TrajectoryNode, trajectory_message

DT = 0.004


def arrays(msg):
    p = np.array([(pt.transforms[0].translation.x, pt.transforms[0].translation.y,
                   pt.transforms[0].translation.z) for pt in msg.points])
    v = np.array([(pt.velocities[0].linear.x, pt.velocities[0].linear.y, pt.velocities[0].linear.z)
                  for pt in msg.points])
    quat = np.array([(pt.transforms[0].rotation.x, pt.transforms[0].rotation.y,
                      pt.transforms[0].rotation.z, pt.transforms[0].rotation.w) for pt in msg.points])
    w = np.array([(pt.velocities[0].angular.x, pt.velocities[0].angular.y, pt.velocities[0].angular.z)
                  for pt in msg.points])
    dw = np.array([(pt.accelerations[0].angular.x, pt.accelerations[0].angular.y,
                    pt.accelerations[0].angular.z) for pt in msg.points])
    R = np.array([np.asarray(pin.Quaternion(qw, qx, qy, qz).toRotationMatrix()) for qx, qy, qz, qw in quat])
    return p, v, quat, R, w, dw


def test_tilted_circle_with_slerped_orientation():
    normal = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)
    center = np.array([0.4, 0.1, 0.5])
    R0 = np.asarray(pin.exp3(np.array([np.pi, 0.0, 0.0])))
    R1 = np.asarray(pin.exp3(np.array([0.3, -0.4, 0.2]))) @ R0
    path = SpatialCircle(center=tuple(center), normal=tuple(normal), radius=0.12, duration=2.0,
                         start_angle=0.3, zero_direction=(0.0, 0.0, 1.0), orientation=R0,
                         end_orientation=R1)
    p, v, quat, R, w, dw = arrays(trajectory_message(path, 1 / DT, 0, "panda_link0"))
    assert len(p) == 501
    offset = p - center
    assert np.abs(offset @ normal).max() < 1e-12  # in the plane
    assert np.abs(np.linalg.norm(offset, axis=1) - 0.12).max() < 1e-12  # on the circle
    moving = np.linalg.norm(v, axis=1) > 1e-3
    assert (np.cross(offset, v)[moving] @ normal > 0).all()  # counter-clockwise about the normal
    fd_v = (p[2:] - p[:-2]) / (2 * DT)
    assert np.abs(fd_v - v[1:-1]).max() < 2e-3 * np.abs(v).max()
    assert np.abs(np.linalg.norm(quat, axis=1) - 1.0).max() < 1e-12
    assert np.abs(R[0] - R0).max() < 1e-12 and np.abs(R[-1] - R1).max() < 1e-12
    fd_w = np.array([pin.log3(R[k + 1] @ R[k - 1].T) for k in range(1, len(R) - 1)]) / (2 * DT)
    assert np.abs(fd_w - w[1:-1]).max() < 2e-3 * np.abs(w).max()
    fd_dw = (w[2:] - w[:-2]) / (2 * DT)
    assert np.abs(fd_dw - dw[1:-1]).max() < 2e-3 * np.abs(dw).max()
    # slerp: one fixed axis, the axis of R1 R0^T
    axis = np.asarray(pin.log3(R1 @ R0.T))
    axis /= np.linalg.norm(axis)
    assert np.abs(np.cross(w, axis)).max() < 1e-12
    assert w[0].tolist() == [0.0, 0.0, 0.0] and w[-1].tolist() == [0.0, 0.0, 0.0]  # rest to rest


def test_planar_default_message_is_unchanged():
    p, v, quat, R, w, dw = arrays(trajectory_message(CirclePath(), 250.0, 0, "base_link"))
    assert (quat == (0.0, 0.0, 0.0, 1.0)).all() and not w.any() and not dw.any()
    assert not p[:, 2].any() and not v[:, 2].any()
    x, _, _ = CirclePath().sample(1.0)
    assert p[250, :2].tolist() == x.tolist()


@pytest.fixture
def node():
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    node = TrajectoryNode(context=ctx, cli_args=["--ros-args", "-p", "center:=[0.45, 0.0, 0.45]",
                                                 "-p", "normal:=[1.0, 0.0, 0.0]",
                                                 "-p", "zero_direction:=[0.0, 0.0, 1.0]",
                                                 "-p", "orientation:=[1.0, 0.0, 0.0, 0.0]"])
    yield node
    node.destroy_node()
    ctx.try_shutdown()


def test_node_builds_the_3d_circle_and_rejects_bad_values(node):
    assert isinstance(node.path, SpatialCircle) and node.orientation is node.path
    assert np.allclose(node.path.start, (0.45, 0.0, 0.2))  # start_angle pi: the bottom, R = 0.25
    assert np.allclose(node.path.start_orientation, np.diag([1.0, -1.0, -1.0]))
    cases = {
        "orientation": ([0.0, 0.0, 0.0, 0.0], "unit quaternion"),
        "end_orientation": ([0.0, 1.0], "must have 4 elements"),
        "normal": ([0.0, 0.0, 0.0], "zero vector"),
        "zero_direction": ([2.0, 0.0, 0.0], "parallel to normal"),
        "center": ([0.45, 0.0], "planar circle"),
    }
    for name, (value, reason) in cases.items():
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and reason in result.reason, (name, result.reason)
    assert list(node.get_parameter("center").value) == [0.45, 0.0, 0.45]
    result = node.set_parameters([Parameter("end_orientation", value=[0.0, 1.0, 0.0, 0.0])])[0]
    assert result.successful, result.reason
    R_end, _, _ = node.orientation.sample_orientation(10.0)
    assert np.allclose(R_end, np.diag([-1.0, 1.0, -1.0]))  # pi about y
