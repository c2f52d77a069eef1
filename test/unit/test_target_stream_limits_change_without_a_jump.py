"""TargetStream: limits changed at runtime apply from the next tick's plan, made from the
current state: no jump in the position, velocity or acceleration at the change; lowered below
the current speed, the reference slows down within the new acceleration limit and then keeps
the new limits; raised, the next motion uses them."""

import numpy as np
from target_stream_cases import DT, LIMITS, at_rest, peaks, run

from ddarm_idic.runtime.target_stream import StreamLimits, TargetStream

SLOW = StreamLimits(velocity=(0.2, 0.5), acceleration=(1.0, 2.0), jerk=(10.0, 20.0))


def test_lowered_at_cruise_then_raised():
    stream = TargetStream(["x", "y"], LIMITS)
    stream.reset(0, at_rest([0.0, 0.0]))
    stream.set_pose(0, [1.2, 0.0, 0.0], [0, 0, 0, 1])
    change = 150  # at 0.5 m/s cruise
    events = {change: lambda s, t: s.set_limits(SLOW)}
    s = run(stream, 1500, events)
    assert abs(s["dx"][change - 1, 0] - 0.5) < 1e-9
    # no jump: each step at the change is within what the old limits allowed per tick
    for k in range(change - 2, change + 3):
        assert abs(s["x"][k + 1, 0] - s["x"][k, 0]) <= 0.5 * DT * (1 + 1e-6)
        assert abs(s["dx"][k + 1, 0] - s["dx"][k, 0]) <= 2.0 * DT * (1 + 1e-6)
        assert abs(s["ddx"][k + 1, 0] - s["ddx"][k, 0]) <= 20.0 * DT * (1 + 1e-6)
    after = {key: value[change:] for key, value in s.items() if value is not None}
    v, a, j = peaks(after, slice(0, 2))
    assert v <= 0.5 * (1 + 1e-6)  # never faster than it was
    assert a <= SLOW.acceleration[0] * (1 + 1e-6) and j <= SLOW.jerk[0] * (1 + 1e-6)
    slowed = next(k for k in range(change, 1500) if s["dx"][k, 0] <= 0.2 * (1 + 1e-6))
    # from 0.5 to 0.2 m/s at 1 m/s^2, 10 m/s^3: (0.3 / 1 + 1 / 10) s
    assert (slowed - change) * DT <= 0.3 + 0.1 + 2 * DT
    assert np.abs(s["dx"][slowed:, 0]).max() <= 0.2 * (1 + 1e-6)
    assert np.array_equal(s["x"][-1], [1.2, 0.0])
    # raised again: the next step cruises at the old speed
    stream.set_limits(LIMITS)
    stream.set_pose(1500 * 4_000_000, [0.2, 0.0, 0.0], [0, 0, 0, 1])
    back = run(stream, 600, start=1500)
    assert peaks(back, slice(0, 2))[0] > 0.5 * (1 - 1e-3)
