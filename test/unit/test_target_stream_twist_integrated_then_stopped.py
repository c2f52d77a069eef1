"""TargetStream: a twist stream is followed under the limits (the commanded speed, clipped to
the speed limit, reached and held; the position is the integral of the velocity), and
``twist_timeout`` after the last twist the reference comes to rest within the deceleration
limits, then stays put."""

import numpy as np
from target_stream_cases import DT, DT_NS, LIMITS, at_rest, peaks, run

from ddarm_idic.runtime.target_stream import TargetStream

V, A, J = LIMITS.velocity[0], LIMITS.acceleration[0], LIMITS.jerk[0]


def test_twist_stream_then_silence():
    stream = TargetStream("pose", LIMITS, twist_timeout=0.1)
    stream.reset(0, at_rest([0.4, 0.0, 0.4], rotation=np.eye(3)))
    linear = np.array([0.6, 0.8, 0.0]) * 0.7  # 0.7 m/s: clipped to 0.5 m/s
    angular = np.array([0.0, 0.0, 0.6])
    last = 245  # a twist every 5 ticks (50 Hz) for 1 s
    events = {k: (lambda s, t: s.set_twist(t, linear, angular)) for k in range(0, last + 1, 5)}
    s = run(stream, 600, events)
    v, a, j = peaks(s, slice(0, 3))
    assert v <= V * (1 + 1e-6) and a <= A * (1 + 1e-6) and j <= J * (1 + 1e-6)
    w, dw, _ = peaks(s, slice(3, 6))
    assert w <= 0.6 * (1 + 1e-6) and dw <= LIMITS.acceleration[1] * (1 + 1e-6)
    # the commanded twist, clipped: reached and held while the stream lasts
    clipped = linear * V / np.linalg.norm(linear)
    cruise = slice(100, last)
    assert np.allclose(s["dx"][cruise, :3], clipped, atol=1e-12)
    assert np.allclose(s["dx"][cruise, 3:], angular, atol=1e-9)
    # the position is the integral of the velocity: the corrected trapezoid rule (exact for a
    # quadratic v, as between the jerk switches) summed up
    v, acc = s["dx"][:, :3], s["ddx"][:, :3]
    steps = 0.5 * (v[1:] + v[:-1]) * DT + (acc[:-1] - acc[1:]) * DT**2 / 12.0
    integral = s["x"][0] + np.concatenate(([np.zeros(3)], np.cumsum(steps, axis=0)))
    assert np.abs(integral - s["x"]).max() < J * DT**3
    # the rotation turns about z at 0.6 rad/s: its angle grows by 0.6 dt per tick at cruise
    R = s["rotation"]
    step = [np.arctan2(R[k + 1][1, 0], R[k + 1][0, 0]) - np.arctan2(R[k][1, 0], R[k][0, 0])
            for k in range(100, 200)]
    assert np.allclose(step, 0.6 * DT, atol=1e-12)
    # silence: still moving until the timeout (no twist for 0.1 s), then stopping at once
    timeout_tick = last + round(0.1 / DT) + 1  # the first tick more than 0.1 s later
    assert np.allclose(s["dx"][timeout_tick - 1, :3], clipped, atol=1e-12)
    assert np.linalg.norm(s["dx"][timeout_tick + 1, :3]) < V
    # at rest within the time a jerk-limited stop from 0.5 m/s takes: v/A + A/J = 0.35 s
    stop = V / A + A / J
    rest_tick = timeout_tick + int(np.ceil(stop / DT)) + 1
    assert stream.mode == "held"
    assert not np.any(s["dx"][rest_tick:]) and not np.any(s["ddx"][rest_tick:])
    assert np.linalg.norm(s["dx"][rest_tick - 3, :3]) > 0.0  # it did take that long
    assert (s["x"][rest_tick:] == s["x"][-1]).all()  # and stays put
    assert (s["rotation"][rest_tick:] == s["rotation"][-1]).all()


def test_twist_time_is_the_callers_clock():
    # the same twist, received at another time, times out relative to that time
    stream = TargetStream(["x", "y"], LIMITS, twist_timeout=0.2)
    stream.reset(0, at_rest([0.0, 0.0]))
    assert stream.set_twist(40 * DT_NS, [0.1, 0.0, 0.0], [0, 0, 0]) is None
    s = run(stream, 100)
    # taken at once (tick 0), moving until more than 0.2 s after 40 ticks (tick 91), then stopping
    assert np.allclose(s["dx"][40:92, 0], 0.1, rtol=0, atol=1e-12)  # at 0.1 m/s from 0.1 s on
    assert s["dx"][92, 0] < 0.1 - 1e-4  # stopping from the first tick more than 0.2 s later
