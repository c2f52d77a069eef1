"""bringup reads its figures' stamps and values straight from the serialized /idic messages.

Checked against rclpy's own serialization (an independent encoder): every frame_id length
(the doubles' alignment after the string moves with it), negative and large stamps, and the
fallback for bytes that are not little-endian CDR.
"""

import math
import struct

import pytest
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.serialization import serialize_message

from ddarm_idic.cli.bringup import Metrics, stamped_doubles


@pytest.mark.parametrize("frame_id", ["", "a", "ab", "abc", "base", "base_link", "world_frame_1", "x" * 33])
@pytest.mark.parametrize("sec, nanosec", [(0, 0), (3, 500_000_000), (-2, 999_999_999), (2**31 - 1, 1)])
def test_stamp_and_values_match_rclpys_serialization(frame_id, sec, nanosec):
    v = Vector3Stamped()
    v.header.frame_id, v.header.stamp.sec, v.header.stamp.nanosec = frame_id, sec, nanosec
    v.vector.x, v.vector.y, v.vector.z = 1.5e-5, -2.25, math.pi
    assert stamped_doubles(serialize_message(v), 3) == (sec * 10**9 + nanosec, (1.5e-5, -2.25, math.pi))
    w = WrenchStamped()
    w.header = v.header
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = 135.13, -0.5, 0.0
    w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = 1.0, 2.0, 3.0
    assert stamped_doubles(serialize_message(w), 6) == (sec * 10**9 + nanosec, (135.13, -0.5, 0.0, 1.0, 2.0, 3.0))


def test_metrics_from_serialized_messages_equal_those_from_objects():
    raw, objects = Metrics(), Metrics()
    for k in range(5):
        v = Vector3Stamped()
        v.header.frame_id, v.header.stamp.sec, v.header.stamp.nanosec = "world", k, 4_000_000 * k
        v.vector.x, v.vector.y = 3e-6 * k, -4e-6 * k
        w = WrenchStamped()
        w.header = v.header
        w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z = 10.0 * k, 1.0, 7.0
        raw.on_error_raw(serialize_message(v))
        raw.on_force_raw(serialize_message(w))
        objects.on_error(v)
        objects.on_force(w)
    assert raw.errors == objects.errors and raw.forces == objects.forces
    assert raw.errors[2] == (2 * 10**9 + 8_000_000, pytest.approx(1e-5))  # |(6e-6, -8e-6)|


def big_endian_cdr(sec: int, nanosec: int, frame_id: str, doubles) -> bytes:
    """A Header-then-float64s message in big-endian CDR, encoded here by hand (rclpy writes only
    little endian): encapsulation 0x0000, stamp, frame_id (length with its NUL), the doubles
    aligned to 8 bytes from the start of the body."""
    name = frame_id.encode() + b"\x00"
    body = struct.pack(">iII", sec, nanosec, len(name)) + name
    body += b"\x00" * (-len(body) % 8)
    return b"\x00\x00\x00\x00" + body + struct.pack(f">{len(doubles)}d", *doubles)


def test_other_encodings_are_deserialized():
    v = Vector3Stamped()
    v.header.frame_id, v.header.stamp.sec, v.header.stamp.nanosec = "base", 7, 250_000_000
    v.vector.x, v.vector.y, v.vector.z = 3.0, -4.0, 12.0
    w = WrenchStamped()
    w.header = v.header
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = 60.0, 0.0, -80.0
    w.wrench.torque.x = 9.0
    error_raw = big_endian_cdr(7, 250_000_000, "base", (3.0, -4.0, 12.0))
    force_raw = big_endian_cdr(7, 250_000_000, "base", (60.0, 0.0, -80.0, 9.0, 0.0, 0.0))
    assert stamped_doubles(error_raw, 3) is None  # not parsed by hand: the fallback decodes it
    raw, objects = Metrics(), Metrics()
    raw.on_error_raw(error_raw)
    raw.on_force_raw(force_raw)
    objects.on_error(v)
    objects.on_force(w)
    assert raw.errors == objects.errors == [(7_250_000_000, 13.0)]
    assert raw.forces == objects.forces == [(7_250_000_000, 100.0)]
