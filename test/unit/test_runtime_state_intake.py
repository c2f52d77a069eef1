"""runtime.state_intake: JointStates mapped by name (extra joints ignored), rejected with a reason
when a controlled joint is missing, doubled, of the wrong length or non-finite; the stamp peeked
from the CDR bytes; the driver's state period from the stamps."""

import math

import numpy as np
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from ddarm_idic.runtime.state_intake import JointStateIntake, StatePeriod, peek_stamp_ns

JOINTS = ["joint1", "joint2", "joint3"]
# the controller's joints in model order 0, 1, 2
INTAKE = lambda: JointStateIntake(JOINTS, [0, 1, 2], 3)  # noqa: E731


def test_states_are_mapped_by_name_and_extra_joints_are_ignored():
    intake = INTAKE()
    names = ["gripper_finger", "joint3", "joint1", "joint2"]  # joint_state_broadcaster: any order
    position = [0.04, 3.0, 1.0, 2.0]
    velocity = [math.nan, 30.0, 10.0, 20.0]  # a non-finite value of an unused joint is not checked
    (q, dq), why = intake.accept(names, position, velocity)
    assert why is None
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(dq, [10.0, 20.0, 30.0])


def test_model_order_differs_from_joints_order():
    # joints listed as [joint3, joint1, joint2] with model indices [2, 0, 1]
    intake = JointStateIntake(["joint3", "joint1", "joint2"], [2, 0, 1], 3)
    (q, _), _ = intake.accept(["joint1", "joint2", "joint3"], [1.0, 2.0, 3.0], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0])  # model order, whatever the joints order


def test_bad_states_are_rejected_with_the_reason():
    intake = INTAKE()
    q, dq = [1.0, 2.0, 3.0], [0.1, 0.2, 0.3]
    cases = [
        (JOINTS, [1.0, math.nan, 3.0], dq, "non-finite"),
        (JOINTS, q, [0.0, math.inf, 0.0], "non-finite"),
        (["joint1", "joint2"], q[:2], dq[:2], "missing"),
        (["joint1", "joint2", "joint2"], q, dq, "duplicated"),
        (JOINTS, q[:2], dq, "positions"),
        (JOINTS, q, [], "velocity"),
        (JOINTS, q, dq[:2], "velocities"),
    ]
    for names, pos, vel, kind in cases:
        state, why = intake.accept(names, pos, vel)
        assert state is None and why.kind == kind, (names, pos, vel, why)
        assert why.why


def test_stamp_is_peeked_from_the_serialized_bytes():
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_123, 456_789_012
    raw = serialize_message(msg)
    assert peek_stamp_ns(raw) == 1_700_000_123 * 10**9 + 456_789_012
    assert peek_stamp_ns(raw[:8]) is None
    assert peek_stamp_ns(b"\x07" + raw[1:]) is None  # not plain CDR


def test_state_period_from_distinct_stamps():
    period = StatePeriod()
    assert period.period_ns is None
    for stamp in range(0, 4_000_001, 1_000_000):  # a 1 kHz driver, a tick every 4 ms
        period.count(stamp)
        period.count(stamp)  # a re-publication counts once
    period.update(0)
    for stamp in range(1_000_000, 4_000_001, 1_000_000):
        period.count(stamp)
    period.update(4_000_000)
    assert period.period_ns == 1_000_000
    # states the controller missed make a window longer; the median of recent windows keeps
    # the estimate where most windows are
    period.count(8_000_000)
    period.update(8_000_000)
    for tick in range(3, 8):
        for k in range(1, 5):
            period.count(tick * 4_000_000 + k * 1_000_000)
        period.update(tick * 4_000_000 + 4_000_000)
    assert period.period_ns == 1_000_000
    # a gap (the input was stale) is not a period once reset
    period.reset()
    period.count(10_000_000_000)
    period.update(10_000_000_000)
    assert period.period_ns == 1_000_000
