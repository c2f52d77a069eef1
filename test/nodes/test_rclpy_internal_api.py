"""The internal rclpy API the package relies on still works in the installed wheel.

Every private call lives in ``ddarm_idic/ros/rclpy_internal.py``; this test drives each
wrapper over DDS in one process (publisher and subscriptions on the test's own domain), so a
wheel that renames or changes the internal API fails here with a clear message.
"""

from __future__ import annotations

import time

import pytest
import rclpy
from rclpy.guard_condition import GuardCondition
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray

from ddarm_idic.ros import rclpy_internal
from ddarm_idic.ros.rclpy_internal import (
    InternalApiChanged,
    SubscriptionWaitSet,
    TakeOnlySubscription,
    check_internal_api,
    serialized_publisher,
    serialized_taker,
    take,
)

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def node(ros_env):
    context = rclpy.Context()
    rclpy.init(args=[], context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]),
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("internal_api_probe", context=context)
    yield node
    node.destroy_node()
    context.try_shutdown()


def _publish_until_matched(node, publisher, subscribers, timeout=30.0):
    deadline = time.monotonic() + timeout
    while publisher.get_subscription_count() < subscribers:
        assert time.monotonic() < deadline, "subscriptions never matched the publisher"
        time.sleep(0.01)


def test_check_passes_on_the_pinned_wheel():
    check_internal_api()


def test_check_names_what_is_missing(monkeypatch):
    monkeypatch.delattr(rclpy_internal._rclpy.Subscription, "take_message")
    with pytest.raises(InternalApiChanged, match="Subscription.take_message"):
        check_internal_api()


def test_every_wrapper_takes_what_was_published(node):
    publisher = node.create_publisher(Float64MultiArray, "/probe", QOS)
    plain = node.create_subscription(Float64MultiArray, "/probe", lambda msg: None, QOS)
    take_only = TakeOnlySubscription(node, Float64MultiArray, "/probe", QOS)
    raw_plain = node.create_subscription(Float64MultiArray, "/probe", lambda msg: None, QOS, raw=True)
    assert take_only.topic_name == "/probe"
    _publish_until_matched(node, publisher, 3)
    wake = GuardCondition(callback=None, callback_group=None, context=node.context)
    with SubscriptionWaitSet(node.context, [plain, raw_plain], [wake]) as wait_set:
        for value in (1.0, 2.0, 3.0):
            publisher.publish(Float64MultiArray(data=[value]))
        deadline = time.monotonic() + 30.0
        taker = serialized_taker(raw_plain)
        raw_values = []
        while len(raw_values) < 3:
            assert time.monotonic() < deadline, f"the wait set woke but took only {raw_values}"
            wait_set.wait(100_000_000)
            while (got := taker()) is not None:
                data, info = got
                assert "publication_sequence_number" in info
                raw_values.append(deserialize_message(data, Float64MultiArray).data[0])
        assert raw_values == [1.0, 2.0, 3.0]

        # a guard condition alone wakes the wait set (the recorder's stop signal)
        wake.trigger()
        started = time.monotonic()
        wait_set.wait(20_000_000_000)
        assert time.monotonic() - started < 15.0, "a triggered guard condition did not wake the wait set"

    deadline = time.monotonic() + 30.0
    messages = []
    while len(messages) < 3:
        assert time.monotonic() < deadline, f"take() got only {messages}"
        got = take(plain, raw=False)
        if got is None:
            time.sleep(0.005)
            continue
        messages.append(got[0].data[0])
    assert messages == [1.0, 2.0, 3.0]

    assert take_only.get_publisher_count() == 1
    deadline = time.monotonic() + 30.0
    seen = []
    while not seen or seen[-1] != 3.0:
        assert time.monotonic() < deadline, f"TakeOnlySubscription got only {seen}"
        newest = take_only.take_newest()
        if newest is not None:
            seen.append(deserialize_message(newest, Float64MultiArray).data[0])
        time.sleep(0.005)
    # older samples are dropped, never returned after a newer one
    assert seen == sorted(set(seen)) and set(seen) <= {1.0, 2.0, 3.0}
    assert take_only.take() is None
    take_only.destroy()


def test_serialized_publisher_publishes_bytes_and_bytearrays(node):
    from rclpy.serialization import serialize_message

    publisher = node.create_publisher(Float64MultiArray, "/probe_raw", QOS)
    take_only = TakeOnlySubscription(node, Float64MultiArray, "/probe_raw", QOS)
    _publish_until_matched(node, publisher, 1)
    publish = serialized_publisher(publisher)
    publish(serialize_message(Float64MultiArray(data=[4.0])))
    buffer = bytearray(serialize_message(Float64MultiArray(data=[5.0])))
    publish(buffer)  # the simulator's patched-in-place buffers
    deadline = time.monotonic() + 30.0
    got = []
    while len(got) < 2:
        assert time.monotonic() < deadline, f"only {got} arrived"
        taken = take_only.take()
        if taken is None:
            time.sleep(0.005)
            continue
        assert taken[0] == (serialize_message(Float64MultiArray(data=[4.0])) if not got else bytes(buffer))
        got.append(deserialize_message(taken[0], Float64MultiArray).data[0])
    assert got == [4.0, 5.0]
    take_only.destroy()


def test_check_names_a_missing_publish_raw(monkeypatch):
    monkeypatch.delattr(rclpy_internal._rclpy.Publisher, "publish_raw")
    with pytest.raises(InternalApiChanged, match="Publisher.publish_raw"):
        check_internal_api()
