"""TargetStream: the same inputs at the same tick times give bit-identical references (the
stream reads no clock and no global state): two streams fed one random sequence of poses,
twists and limit changes, side by side and one after the other."""

import numpy as np
from target_stream_cases import LIMITS, at_rest, quaternion, rotation_about, run

from ddarm_idic.runtime.target_stream import StreamLimits, TargetStream


def events_from(seed):
    rng = np.random.default_rng(seed)
    events = {}
    for k in sorted(set(rng.integers(0, 700, size=25).tolist())):
        kind = rng.integers(0, 3)
        if kind == 0:
            p, q = rng.normal(size=3) * 0.2, quaternion(rotation_about(rng.normal(size=3), 1.0))
            events[k] = lambda s, t, p=p, q=q: s.set_pose(t, p, q)
        elif kind == 1:
            v, w = rng.normal(size=3) * 0.3, rng.normal(size=3)
            events[k] = lambda s, t, v=v, w=w: s.set_twist(t, v, w)
        else:
            f = float(rng.uniform(0.5, 1.5))
            limits = StreamLimits((0.5 * f, 1.0 * f), (2.0 * f, 4.0), (20.0, 40.0 * f))
            events[k] = lambda s, t, limits=limits: s.set_limits(limits)
    return events


def test_same_inputs_same_reference_bit_for_bit():
    def stream():
        s = TargetStream("pose", LIMITS)
        s.reset(0, at_rest([0.4, 0.0, 0.4], rotation=np.eye(3)))
        return s

    first = run(stream(), 1000, events_from(7))
    second = run(stream(), 1000, events_from(7))
    for key in ("x", "dx", "ddx", "rotation"):
        assert np.array_equal(first[key], second[key]), key
    other = run(stream(), 1000, events_from(8))
    assert not np.array_equal(first["x"], other["x"])  # the inputs do matter
