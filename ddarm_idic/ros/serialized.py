"""Messages serialized once and patched in place: the simulator's 25 kHz states and the
controller's per-tick outputs publish CDR bytes (``Publisher.handle.publish_raw``) instead of
message objects, which rclpy would convert field by field at every publish (about half of a
publish's CPU, more right after the process wakes)."""

from __future__ import annotations

import math
import struct

import numpy as np
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

# builtin_interfaces/Time in little-endian CDR: int32 sec, uint32 nanosec
CDR_STAMP = struct.Struct("<iI")
_MARK_SEC, _MARK_NANOSEC = 0x13579BDF, 0x2468ACE0  # marker stamp (nanosec < 1e9)


def _marker(i: int) -> float:
    """The i-th marker value: a float64 no real field holds (tiny, negative, distinct)."""
    return -math.ldexp(1.0 + i / 1024.0, -1000)


class SerializedTemplate:
    """A message serialized once by rclpy, whose header stamp and float64 fields are patched in
    place in its CDR bytes (``buffer``, a bytearray published as it is).

    ``header``: the message's std_msgs/Header, or None for a message without one (no stamp).
    ``fill(msg, marker)`` must set every patchable float64 field of ``msg`` from
    ``marker(i)`` (i = 0, 1, ...) and return the list of field lengths; the offsets are found by
    serializing the message with those marker values and a marker stamp, so the layout is
    rclpy's own (alignment included), never computed here.  The variable-size fields (names,
    frame_id) are fixed at construction.  ``fields`` are numpy views into ``buffer``, one per
    length, in ``fill``'s order; :meth:`set_stamp` patches the stamp.
    """

    def __init__(self, msg, header, fill):
        if header is not None:
            header.stamp.sec, header.stamp.nanosec = _MARK_SEC, _MARK_NANOSEC
        lengths = fill(msg, _marker)
        buffer = bytearray(serialize_message(msg))
        if buffer[:2] != b"\x00\x01":  # encapsulation CDR_LE: the markers are little endian
            raise RuntimeError(f"unexpected CDR encapsulation {bytes(buffer[:4])!r}")
        self.stamp_offset = (None if header is None
                             else self._find(buffer, CDR_STAMP.pack(_MARK_SEC, _MARK_NANOSEC),
                                             "stamp"))
        self.fields = []
        index = 0
        for length in lengths:
            offset = self._find(buffer, struct.pack("<d", _marker(index)), f"value {index}")
            for k in range(1, length):  # a field's values are consecutive float64s
                if (self._find(buffer, struct.pack("<d", _marker(index + k)), f"value {index + k}")
                        != offset + 8 * k):
                    raise RuntimeError(f"field {len(self.fields)} of {type(msg).__name__} "
                                       "is not contiguous")
            view = np.ndarray((length,), dtype="<f8", buffer=buffer, offset=offset)
            view[:] = 0.0
            self.fields.append(view)
            index += length
        self.buffer = buffer
        if header is not None:
            self.set_stamp(0, 0)

    @staticmethod
    def _find(buffer, pattern, what):
        offset = buffer.find(pattern)
        if offset < 0 or buffer.find(pattern, offset + 1) >= 0:
            raise RuntimeError(f"cannot locate the {what} in the serialized message")
        return offset

    def set_stamp(self, sec: int, nanosec: int):
        CDR_STAMP.pack_into(self.buffer, self.stamp_offset, sec, nanosec)


def joint_state_template(names) -> SerializedTemplate:
    """JointState with ``names``; fields: position, velocity, effort."""
    msg = JointState()
    msg.name = list(names)

    def fill(m, marker):
        n = len(names)
        m.position = [marker(i) for i in range(n)]
        m.velocity = [marker(n + i) for i in range(n)]
        m.effort = [marker(2 * n + i) for i in range(n)]
        return [n, n, n]

    return SerializedTemplate(msg, msg.header, fill)


def wrench_template(frame_id: str) -> SerializedTemplate:
    """WrenchStamped in ``frame_id``; fields: force (x, y, z), torque (x, y, z)."""
    msg = WrenchStamped()
    msg.header.frame_id = frame_id

    def fill(m, marker):
        f, t = m.wrench.force, m.wrench.torque
        f.x, f.y, f.z, t.x, t.y, t.z = (marker(i) for i in range(6))
        return [3, 3]

    return SerializedTemplate(msg, msg.header, fill)


def float64_array_template(length: int) -> SerializedTemplate:
    """Float64MultiArray (no layout) with ``length`` values; field: data."""
    msg = Float64MultiArray()

    def fill(m, marker):
        m.data = [marker(i) for i in range(length)]
        return [length]

    return SerializedTemplate(msg, None, fill)


def float64_template() -> SerializedTemplate:
    """std_msgs/Float64; field: data (one value)."""
    msg = Float64()

    def fill(m, marker):
        m.data = marker(0)
        return [1]

    return SerializedTemplate(msg, None, fill)


def vector3_stamped_template(frame_id: str) -> SerializedTemplate:
    """Vector3Stamped in ``frame_id``; field: vector (x, y, z)."""
    msg = Vector3Stamped()
    msg.header.frame_id = frame_id

    def fill(m, marker):
        m.vector.x, m.vector.y, m.vector.z = (marker(i) for i in range(3))
        return [3]

    return SerializedTemplate(msg, msg.header, fill)


def effort_joint_state_template(names) -> SerializedTemplate:
    """JointState with ``names`` and efforts only (no position, no velocity); field: effort."""
    msg = JointState()
    msg.name = list(names)

    def fill(m, marker):
        m.effort = [marker(i) for i in range(len(names))]
        return [len(names)]

    return SerializedTemplate(msg, msg.header, fill)
