"""TargetStream: bad input (non-finite numbers, a quaternion that is not unit or zero, wrong
lengths, limits out of range, a bad reset) is rejected with a reason string, never raised, and
the previous target stays: the reference is bit-identical to a run without the bad inputs."""

import math

import numpy as np
from target_stream_cases import LIMITS, at_rest, run

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.runtime.target_stream import StreamLimits, TargetStream

NAN, INF = math.nan, math.inf
BAD_POSES = [
    (([NAN, 0.0, 0.4], [0, 0, 0, 1]), "target position[0] is not finite"),
    (([0.4, INF, 0.4], [0, 0, 0, 1]), "target position[1] is not finite"),
    (([0.4, 0.0], [0, 0, 0, 1]), "target position must have 3 values"),
    (([0.4, 0.0, 0.4], [0, 0, 0, 0]), "is not unit: |q| = 0"),
    (([0.4, 0.0, 0.4], [0, 0, 0, 1.01]), "is not unit: |q| = 1.01"),
    (([0.4, 0.0, 0.4], [0, 0, NAN, 1]), "quaternion (x, y, z, w)[2] is not finite"),
    (([0.4, 0.0, 0.4], [0, 0, 1]), "must have 4 values"),
    (("abc", [0, 0, 0, 1]), "target position"),
]
BAD_TWISTS = [
    (([NAN, 0, 0], [0, 0, 0]), "twist linear[0] is not finite"),
    (([0, 0, 0], [0, -INF, 0]), "twist angular[1] is not finite"),
    (([0, 0], [0, 0, 0]), "twist linear must have 3 values"),
]
BAD_LIMITS = [
    (StreamLimits(velocity=(0.0, 1.0)), "max velocity (translation) must be finite and in"),
    (StreamLimits(acceleration=(1.0, -4.0)), "max acceleration (rotation)"),
    (StreamLimits(jerk=(NAN, 40.0)), "max jerk (translation)"),
    (StreamLimits(velocity=(1e300, 1.0)), "max velocity (translation)"),
    (StreamLimits(velocity=(0.5,)), "max velocity must be two numbers"),
    (StreamLimits(jerk="fast"), "max jerk must be two numbers"),
]


def fresh():
    stream = TargetStream("pose", LIMITS)
    assert stream.reset(0, at_rest([0.4, 0.0, 0.4], rotation=np.eye(3))) is None
    stream.set_pose(0, [0.5, 0.1, 0.4], [0, 0, 0.2588190451, 0.9659258263])
    return stream


def test_bad_inputs_are_rejected_with_a_reason_and_change_nothing():
    def every_bad_input(stream, t):
        for (position, q), reason in BAD_POSES:
            why = stream.set_pose(t, position, q)
            assert why is not None and reason in why, (why, reason)
        for (linear, angular), reason in BAD_TWISTS:
            why = stream.set_twist(t, linear, angular)
            assert why is not None and reason in why, (why, reason)
        for limits, reason in BAD_LIMITS:
            why = stream.set_limits(limits)
            assert why is not None and reason in why, (why, reason)
        for seconds in (0.0, -1.0, NAN, "x"):
            assert "twist_timeout must be" in stream.set_twist_timeout(seconds)
        assert "time must be an integer" in stream.set_twist(NAN, [0, 0, 0], [0, 0, 0])

    clean = run(fresh(), 600)
    spoilt_stream = fresh()
    spoilt = run(spoilt_stream, 600, {0: every_bad_input, 60: every_bad_input,
                                      300: every_bad_input})
    for key in ("x", "dx", "ddx", "rotation"):
        assert np.array_equal(clean[key], spoilt[key]), key
    assert spoilt_stream.limits == LIMITS and spoilt_stream.twist_timeout == 0.1


def test_a_bad_reset_is_rejected_and_the_stream_stays_unstarted():
    stream = TargetStream("pose", LIMITS)
    cases = [
        (TaskReference(np.array([NAN, 0, 0]), np.zeros(6), np.zeros(6), np.eye(3)),
         "reference position[0] is not finite"),
        (TaskReference(np.zeros(3), np.zeros(5), np.zeros(6), np.eye(3)),
         "reference velocity must have 6 values"),
        (TaskReference(np.zeros(3), np.zeros(6), np.zeros(6), None), "rotation is missing"),
        (TaskReference(np.zeros(3), np.zeros(6), np.zeros(6), 2 * np.eye(3)),
         "not a finite rotation"),
    ]
    for reference, reason in cases:
        why = stream.reset(0, reference)
        assert why is not None and reason in why, (why, reason)
    assert stream.mode == "idle" and stream.sample(0) is None


def test_the_constructor_refuses_bad_limits():
    for limits, reason in BAD_LIMITS:
        try:
            TargetStream(["x", "y"], limits)
        except ValueError as exc:
            assert reason in str(exc)
        else:
            raise AssertionError(f"{limits} accepted")
