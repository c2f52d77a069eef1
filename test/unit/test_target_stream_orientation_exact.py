"""TargetStream: a pose step turns the hand about the fixed axis phi_T = log(R_T R_0^T) (the
rotation vector along the motion stays parallel to it, |omega| along it), reaches the target's
rotation exactly, and omega is the rate of R (finite differences of R); also for 3 rad, near
the half turn, where the short way round is taken."""

import numpy as np
from target_stream_cases import DT, LIMITS, at_rest, quaternion, rotation_about, rotation_angle, run

from ddarm_idic.runtime.target_stream import TargetStream


def rotation_vector(R):
    """log of a rotation (not at pi), by the axis of R - R^T: independent of the code."""
    angle = rotation_angle(R)
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / (2 * np.sin(angle)) * angle


def test_rotation_steps_about_a_fixed_axis_end_exactly():
    for axis, angle in (([1.0, -2.0, 0.5], 1.2), ([0.3, 0.4, -0.8], 3.0)):
        R0 = rotation_about([0.0, 1.0, 0.0], 0.7)
        R_T = rotation_about(axis, angle) @ R0
        stream = TargetStream("pose", LIMITS)
        stream.reset(0, at_rest([0.5, 0.0, 0.3], rotation=R0))
        q = quaternion(R_T)
        assert stream.set_pose(0, [0.5, 0.0, 0.3], q) is None
        s = run(stream, 1500)
        R = s["rotation"]
        unit = np.asarray(axis) / np.linalg.norm(axis)
        for k in range(0, 1500, 25):
            phi = rotation_vector(R[k] @ R0.T)
            assert np.linalg.norm(phi - (phi @ unit) * unit) < 1e-9  # about the one axis
            assert -1e-12 <= phi @ unit <= angle + 1e-12  # monotone part of the way
            w = s["dx"][k, 3:]
            assert np.linalg.norm(w - (w @ unit) * unit) < 1e-9
        assert stream.mode == "held"
        assert np.abs(R[-1] - R_T).max() < 1e-12
        # held on exactly the same matrix tick after tick
        assert (R[-200:] == R[-1]).all()
        # omega = the rate of R: central differences of R against omega
        for k in range(1, 1499, 7):
            rate = rotation_vector(R[k + 1] @ R[k - 1].T) / (2 * DT)
            assert np.linalg.norm(rate - s["dx"][k, 3:]) < LIMITS.jerk[1] * DT**2
