"""TargetStream: a new target mid-motion is planned from the current reference state, so the
position, velocity and acceleration do not jump at the retarget (each step between ticks is what
the limits allow: |dx| <= v dt, |dv| <= a dt, |da| <= j dt), and the velocity and acceleration
are the derivatives of the position (central differences)."""

import numpy as np
from target_stream_cases import DT, LIMITS, at_rest, quaternion, rotation_about, run

from ddarm_idic.runtime.target_stream import TargetStream

V, A, J = LIMITS.velocity[0], LIMITS.acceleration[0], LIMITS.jerk[0]


def steps_within_limits(s, rows, v, a, j):
    x, dx, ddx = s["x"][:, rows], s["dx"][:, rows], s["ddx"][:, rows]
    assert np.linalg.norm(np.diff(x, axis=0), axis=1).max() <= v * DT * (1 + 1e-6)
    assert np.linalg.norm(np.diff(dx, axis=0), axis=1).max() <= a * DT * (1 + 1e-6)
    assert np.linalg.norm(np.diff(ddx, axis=0), axis=1).max() <= j * DT * (1 + 1e-6)


def test_retargets_mid_motion_keep_position_velocity_and_acceleration_continuous():
    stream = TargetStream(["x", "y"], LIMITS)
    stream.reset(0, at_rest([0.2, 0.0]))
    stream.set_pose(0, [0.6, 0.1, 0.0], [0, 0, 0, 1])
    # mid-acceleration, at cruise, and while braking, each to a target elsewhere
    events = {20: lambda st, t: st.set_pose(t, [0.1, 0.4, 0.0], [0, 0, 0, 1]),
              150: lambda st, t: st.set_pose(t, [0.5, -0.3, 0.0], [0, 0, 0, 1]),
              260: lambda st, t: st.set_pose(t, [0.45, -0.2, 0.0], [0, 0, 0, 1])}
    s = run(stream, 900, events)
    for k in (20, 150, 260):
        assert np.linalg.norm(s["ddx"][k]) > 0.1  # retargeted while accelerating
    steps_within_limits(s, slice(0, 2), V, A, J)
    # the derivatives: central differences, within the jerk's O(dt^2) (and a kink's O(j dt))
    cd_v = (s["x"][2:] - s["x"][:-2]) / (2 * DT)
    cd_a = (s["dx"][2:] - s["dx"][:-2]) / (2 * DT)
    assert np.abs(cd_v - s["dx"][1:-1]).max() < J * DT**2
    assert np.abs(cd_a - s["ddx"][1:-1]).max() < J * DT
    assert np.array_equal(s["x"][-1], [0.45, -0.2])


def test_orientation_retarget_is_continuous_too():
    stream = TargetStream("pose", LIMITS)
    stream.reset(0, at_rest([0.4, 0.0, 0.4], rotation=np.eye(3)))
    stream.set_pose(0, [0.4, 0.0, 0.4], quaternion(rotation_about([1, 0, 0], 1.5)))
    events = {60: lambda st, t: st.set_pose(t, [0.4, 0.1, 0.4],
                                            quaternion(rotation_about([0, 0, 1], -1.0)))}
    s = run(stream, 900, events)
    steps_within_limits(s, slice(0, 3), V, A, J)
    steps_within_limits(s, slice(3, 6), LIMITS.velocity[1], LIMITS.acceleration[1],
                        LIMITS.jerk[1])
    R = s["rotation"]
    angles = [np.arccos(np.clip((np.trace(R[k + 1] @ R[k].T) - 1) / 2, -1, 1))
              for k in range(len(R) - 1)]
    assert max(angles) <= LIMITS.velocity[1] * DT * (1 + 1e-6)
