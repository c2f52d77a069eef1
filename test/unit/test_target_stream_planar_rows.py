"""TargetStream: a task reads only the rows it needs.  The paper's planar (x, y) task plans two
axes, its reference has two rows and no rotation, and neither z nor the quaternion of a target
(not even a zero one) changes it; a position task has three rows and no rotation; a task with
some orientation rows (x, y, z, rz) gets R_d whole and omega_z in its fourth row."""

import numpy as np
from target_stream_cases import LIMITS, at_rest, quaternion, rotation_about, run

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.runtime.target_stream import TargetStream


def test_planar_task_two_rows_z_and_orientation_ignored():
    def planar(z, q):
        stream = TargetStream(["x", "y"], LIMITS)
        stream.reset(0, at_rest([0.2, 0.0]))
        assert stream.set_pose(0, [0.45, 0.2, z], q) is None
        assert stream.set_twist(100 * 4_000_000, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]) is None
        return stream, run(stream, 500, {150: lambda s, t: s.set_pose(t, [0.3, -0.1, z], q)})

    stream, s = planar(0.0, [0, 0, 0, 1])
    assert stream.n == 2
    assert s["x"].shape == (500, 2) and s["dx"].shape == (500, 2) and s["rotation"] is None
    for z, q in ((0.7, [0, 0, 0, 1]), (-3.0, [0, 0, 0, 0]), (0.0, [0.5, 0.5, 0.5, 0.5])):
        _, other = planar(z, q)
        for key in ("x", "dx", "ddx"):
            assert np.array_equal(s[key], other[key]), (z, q, key)
    assert np.array_equal(s["x"][-1], [0.3, -0.1])


def test_position_task_three_rows_no_rotation():
    stream = TargetStream("position", LIMITS)
    stream.reset(0, at_rest([0.3, 0.0, 0.5]))
    stream.set_pose(0, [0.35, -0.05, 0.55], quaternion(rotation_about([1, 0, 0], 2.0)))
    s = run(stream, 300)
    assert stream.n == 3 and s["x"].shape == (300, 3) and s["rotation"] is None
    assert np.array_equal(s["x"][-1], [0.35, -0.05, 0.55])


def test_some_orientation_rows_get_the_whole_rotation():
    stream = TargetStream(["x", "y", "z", "rz"], LIMITS)
    assert stream.n == 6  # three position axes and the whole rotation vector
    stream.reset(0, TaskReference(np.array([0.3, 0.0, 0.5]), np.zeros(4), np.zeros(4), np.eye(3)))
    R_T = rotation_about([0, 0, 1], 0.8)
    stream.set_pose(0, [0.3, 0.0, 0.5], quaternion(R_T))
    s = run(stream, 500)
    assert s["dx"].shape == (500, 4) and s["rotation"].shape == (500, 3, 3)
    assert np.abs(s["rotation"][-1] - R_T).max() < 1e-12
    # the fourth row is omega_z: here the whole angular velocity (a turn about z)
    k = int(np.argmax(np.abs(s["dx"][:, 3])))
    assert abs(s["dx"][k, 3]) > 0.5 and np.allclose(s["dx"][:, :3], 0.0)
