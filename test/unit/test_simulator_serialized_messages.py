"""The simulator's pre-serialized messages, patched in place, are what rclpy serializes for the
same message: every byte of every field equal (CDR padding bytes are left undefined by the
serializer, so they are excluded), checked against an independent little-endian CDR encoding
written here, for every alignment case (joint counts, name and frame lengths)."""

import struct

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from ddarm_idic.ros.serialized import joint_state_template, wrench_template

RNG = np.random.default_rng(7)
STAMPS = [(0, 0), (0, 40_000), (6, 599_960_000), (2**31 - 1, 999_999_999), (1797704159, 1)]


class Cdr:
    """XCDR1 little endian (encapsulation 0x0001): primitives aligned to their size relative to
    the end of the 4-byte encapsulation header; ``padding`` marks the alignment bytes."""

    def __init__(self):
        self.data = bytearray(b"\x00\x01\x00\x00")
        self.padding = [False] * 4

    def _align(self, size):
        while (len(self.data) - 4) % size:
            self.data.append(0)
            self.padding.append(True)

    def put(self, fmt, value):
        size = struct.calcsize(fmt)
        self._align(size)
        self.data += struct.pack("<" + fmt, value)
        self.padding += [False] * size

    def string(self, text):
        raw = text.encode() + b"\x00"
        self.put("I", len(raw))
        self.data += raw
        self.padding += [False] * len(raw)

    def doubles(self, values, sequence=True):
        if sequence:
            self.put("I", len(values))
        for v in values:
            self.put("d", float(v))


def joint_state_cdr(sec, nanosec, names, q, dq, tau):
    c = Cdr()
    c.put("i", sec), c.put("I", nanosec), c.string("")
    c.put("I", len(names))
    for name in names:
        c.string(name)
    c.doubles(q), c.doubles(dq), c.doubles(tau)
    return c


def wrench_cdr(sec, nanosec, frame, force):
    c = Cdr()
    c.put("i", sec), c.put("I", nanosec), c.string(frame)
    c.doubles(list(force) + [0.0, 0.0, 0.0], sequence=False)
    return c


def assert_fields_equal(got: bytes, expected: Cdr):
    assert len(got) == len(expected.data)
    differ = [i for i, pad in enumerate(expected.padding) if not pad and got[i] != expected.data[i]]
    assert not differ, f"bytes {differ[:8]} differ"


def values(n):
    v = RNG.normal(scale=50.0, size=n)
    v[0] = -0.0  # a signed zero is kept as it is
    return v


@pytest.mark.parametrize("names", [["j"], ["joint1", "joint2", "joint3"],
                                   ["a", "bb", "ccc", "dddd", "eeeee", "ffffff", "g"]])
def test_joint_state_bytes_equal_rclpys(names):
    template = joint_state_template(names)
    position, velocity, effort = template.fields
    n = len(names)
    for sec, nanosec in STAMPS:
        q, dq, tau = values(n), values(n), values(n)
        template.set_stamp(sec, nanosec)
        position[:], velocity[:], effort[:] = q, dq, tau
        msg = JointState(name=names, position=q.tolist(), velocity=dq.tolist(), effort=tau.tolist())
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        expected = joint_state_cdr(sec, nanosec, names, q, dq, tau)
        assert_fields_equal(bytes(template.buffer), expected)
        assert_fields_equal(serialize_message(msg), expected)  # the encoding here is rclpy's
        back = deserialize_message(bytes(template.buffer), JointState)
        assert np.array(back.position).tobytes() == q.tobytes()  # -0.0 kept


@pytest.mark.parametrize("frame", ["", "e", "ee_link", "force_torque_sensor_link"])
def test_wrench_bytes_equal_rclpys(frame):
    template = wrench_template(frame)
    force, torque = template.fields
    for sec, nanosec in STAMPS:
        f = values(3)
        template.set_stamp(sec, nanosec)
        force[:] = f
        msg = WrenchStamped()
        msg.header.frame_id = frame
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = f.tolist()
        expected = wrench_cdr(sec, nanosec, frame, f)
        assert_fields_equal(bytes(template.buffer), expected)
        assert_fields_equal(serialize_message(msg), expected)
    force[:] = 0.0  # contact ends: the zero wrench again
    template.set_stamp(1, 2)
    assert_fields_equal(bytes(template.buffer), wrench_cdr(1, 2, frame, [0.0, 0.0, 0.0]))


def test_fresh_template_is_the_zero_message_at_time_zero():
    expected = joint_state_cdr(0, 0, ["a", "b"], [0.0] * 2, [0.0] * 2, [0.0] * 2)
    assert_fields_equal(bytes(joint_state_template(["a", "b"]).buffer), expected)
