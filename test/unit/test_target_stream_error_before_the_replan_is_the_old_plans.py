"""TargetStream.reference_at before the plan's start: a real-time tick samples the stream at
t + h (its latency horizon), which is where a new target's plan starts; the tick's published
error is taken at t, before that start. There the reference must be the one in force at t (the
plan before), not the new plan's start state: that was x_d' h off (0.19 mm at 0.16 m/s and
h = 1.2 ms) in every replanning tick, what bench_soak measured as its tracking error.

The truth here is a twin stream given the same targets at the same times, sampled at t before
each tick's sample at t + h (sampling plans nothing: the twin plans as the stream does)."""

import math

import numpy as np
from target_stream_cases import DT_NS, LIMITS, at_rest

from ddarm_idic.runtime.target_stream import TargetStream

H_NS = 1_200_000  # the horizon: 1.2 ms


def circle(t_s):
    angle = math.pi + 2 * math.pi * t_s / 4.0  # the soak's: r = 0.1 m, a turn in 4 s
    return [0.3 + 0.1 * math.cos(angle), 0.1 * math.sin(angle), 0.0]


def test_the_error_reference_before_a_replan_is_the_one_in_force():
    stream, twin = (TargetStream(["x", "y"], LIMITS) for _ in range(2))
    for s in (stream, twin):
        s.reset(0, at_rest([0.2, 0.0]))
    worst, worst_v, replanned, fastest = 0.0, 0.0, 0, 0.0
    for k in range(1, 750):  # 3 s
        t, t_ref = k * DT_NS, k * DT_NS + H_NS
        truth = twin.sample(t)  # the reference in force at t
        new = k % 5 == 0  # a target every 20 ms (50 Hz), offered at the tick's sample time
        for s in (stream, twin):
            if new:
                assert s.set_pose(t_ref, circle(t_ref * 1e-9), [0, 0, 0, 1]) is None
            s.sample(t_ref)
        got = stream.reference_at(t)
        assert got is not None
        worst = max(worst, float(np.abs(got.x - truth.x).max()))
        worst_v = max(worst_v, float(np.abs(got.dx - truth.dx).max()))
        replanned += new
        fastest = max(fastest, float(np.linalg.norm(truth.dx)))
    assert replanned == 149 and fastest > 0.1  # the old start state was off by > 0.1 mm
    assert fastest * H_NS * 1e-9 > 1e-4
    # the jerk's terms (20 m/s^3 per axis): (1.2 ms)^3 / 6 = 6e-9 m, (1.2 ms)^2 / 2 = 1.4e-5 m/s
    assert worst < 1e-8, worst
    assert worst_v < 2e-5, worst_v


def test_at_or_after_the_start_nothing_changes():
    stream = TargetStream(["x", "y"], LIMITS)
    stream.reset(0, at_rest([0.2, 0.0]))
    stream.set_pose(0, [0.25, 0.02, 0.0], [0, 0, 0, 1])
    first = stream.sample(DT_NS)
    again = stream.reference_at(DT_NS)
    np.testing.assert_array_equal(again.x, first.x)
    np.testing.assert_array_equal(again.dx, first.dx)
