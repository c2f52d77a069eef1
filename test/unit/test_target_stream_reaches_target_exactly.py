"""TargetStream: a step target is reached exactly (position to the last bit, the rotation the
quaternion's own matrix) and at rest, on the planar, position and pose tasks."""

import numpy as np
import pinocchio as pin
from target_stream_cases import LIMITS, at_rest, quaternion, rotation_about, run

from ddarm_idic.runtime.target_stream import TargetStream


def test_planar_position_and_pose_steps_end_exactly_on_the_target():
    for axes, start, rotation in ((["x", "y"], [0.2, 0.0], None),
                                  ("position", [0.3, -0.1, 0.5], None),
                                  ("pose", [0.3, -0.1, 0.5], rotation_about([0, 1, 0], 0.3))):
        stream = TargetStream(axes, LIMITS)
        stream.reset(0, at_rest(start, rotation=rotation))
        target = [0.4123456789, 0.0987654321, 0.3141592653]
        R1 = rotation_about([1, -2, 0.5], 1.3)
        q = quaternion(R1)
        stream.set_pose(0, target, q)
        s = run(stream, 750)  # 3 s: the slowest (1.3 rad at 1 rad/s) ends in about 2 s
        assert stream.mode == "held"
        rows = len(start)
        assert np.array_equal(s["x"][-1], target[:rows]), (axes, s["x"][-1])
        assert not np.any(s["dx"][-1]) and not np.any(s["ddx"][-1])
        if rotation is not None:
            expected = pin.Quaternion(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix()
            assert np.array_equal(s["rotation"][-1], expected)
            assert np.abs(s["rotation"][-1] - R1).max() < 1e-12  # and that is R1
        # it got there by moving: the first samples are the start
        assert np.array_equal(s["x"][0], start)
