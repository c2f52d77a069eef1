"""TargetStream: along a step, a retarget at full speed and a turn of the hand, the sampled
speed, acceleration and jerk (norms of translation and of rotation, the jerk from the 250 Hz
differences of the acceleration) stay within the limits, and a step reaches them (it is not
slower than it needs to be).  A turn at full speed is not covered by the shares' argument
(docs/equations.md); it is checked here, at 90 degrees and back."""

import numpy as np
from target_stream_cases import LIMITS, at_rest, peaks, quaternion, rotation_about, run

from ddarm_idic.runtime.target_stream import TargetStream

TOL = 1e-6  # relative: the per-axis limits carry a 1e-9 margin


def within(measured, limit, reached=False):
    assert measured <= limit * (1 + TOL), (measured, limit)
    if reached:
        assert measured >= limit * (1 - 1e-3), (measured, limit)


def test_step_on_the_planar_task_reaches_and_respects_the_limits():
    stream = TargetStream(["x", "y"], LIMITS)
    stream.reset(0, at_rest([0.3, 0.1]))
    stream.set_pose(0, [0.5, -0.1, 0.0], [0, 0, 0, 1])  # 0.28 m: long enough to cruise
    s = run(stream, 600)
    v, a, j = peaks(s, slice(0, 2))
    within(v, LIMITS.velocity[0], reached=True)
    within(a, LIMITS.acceleration[0], reached=True)
    within(j, LIMITS.jerk[0], reached=True)


def test_step_of_a_pose_respects_translation_and_rotation_limits():
    stream = TargetStream("pose", LIMITS)
    R0 = rotation_about([0.2, -0.5, 1.0], 0.4)
    stream.reset(0, at_rest([0.4, 0.0, 0.4], rotation=R0))
    R1 = rotation_about([1.0, 0.3, -0.2], 2.2) @ R0
    stream.set_pose(0, [0.45, 0.25, 0.3], quaternion(R1))
    s = run(stream, 900)
    v, a, j = peaks(s, slice(0, 3))
    within(v, LIMITS.velocity[0])
    within(a, LIMITS.acceleration[0])
    within(j, LIMITS.jerk[0])
    w, dw, ddw = peaks(s, slice(3, 6))
    within(w, LIMITS.velocity[1], reached=True)  # 2.2 rad: the rotation is the long part
    within(dw, LIMITS.acceleration[1], reached=True)
    within(ddw, LIMITS.jerk[1])


def test_retargets_at_full_speed_that_turn_the_motion_stay_within_the_limits():
    stream = TargetStream(["x", "y"], LIMITS)
    stream.reset(0, at_rest([0.0, 0.0]))
    stream.set_pose(0, [1.0, 0.0, 0.0], [0, 0, 0, 1])
    events = {120: lambda st, t: st.set_pose(t, [0.5, 0.4, 0.0], [0, 0, 0, 1]),  # 90 degrees
              300: lambda st, t: st.set_pose(t, [0.2, -0.3, 0.0], [0, 0, 0, 1])}
    s = run(stream, 1200, events)
    assert np.linalg.norm(s["dx"][119]) > 0.999 * LIMITS.velocity[0]  # at full speed then
    v, a, j = peaks(s, slice(0, 2))
    within(v, LIMITS.velocity[0])
    within(a, LIMITS.acceleration[0])
    within(j, LIMITS.jerk[0])
    assert np.array_equal(s["x"][-1], [0.2, -0.3])
