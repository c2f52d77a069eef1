"""TargetStream: a target that stops coming is held, never extrapolated: after a single target
the reference stays exactly on it for as long as nothing new comes, and a stream taken over in
motion with no target (reset with a velocity) is brought to rest and stays there."""

import numpy as np
from target_stream_cases import LIMITS, run

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.runtime.target_stream import TargetStream


def test_a_single_target_is_held_exactly():
    stream = TargetStream("position", LIMITS)
    stream.reset(0, TaskReference(np.array([0.3, 0.0, 0.5]), np.zeros(3), np.zeros(3)))
    stream.set_pose(0, [0.35, 0.05, 0.45], [0, 0, 0, 0])  # a position task reads no quaternion
    s = run(stream, 2500)  # 10 s
    arrived = next(k for k in range(2500) if np.array_equal(s["x"][k], [0.35, 0.05, 0.45]))
    assert arrived < 250
    assert (s["x"][arrived:] == [0.35, 0.05, 0.45]).all()
    assert not np.any(s["dx"][arrived:]) and not np.any(s["ddx"][arrived:])
    assert stream.mode == "held"


def test_taken_over_in_motion_without_a_target_it_stops_and_stays():
    stream = TargetStream(["x", "y"], LIMITS)
    v0 = np.array([0.3, -0.2])
    stream.reset(0, TaskReference(np.array([0.4, 0.1]), v0, np.array([0.5, 0.0])))
    s = run(stream, 1000)
    assert np.array_equal(s["dx"][0], v0)  # continuous with what it took over
    stopped = next(k for k in range(1000) if not np.any(s["dx"][k]))
    assert 10 < stopped < 125  # stopped (within the limits: not at once, well within 0.5 s)
    assert (s["x"][stopped:] == s["x"][stopped]).all()
    # where it stopped is ahead along v0 (no jump back, no running on)
    travelled = s["x"][stopped] - s["x"][0]
    assert travelled @ v0 > 0 and np.linalg.norm(travelled) < 0.1
