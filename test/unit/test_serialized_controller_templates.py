"""The controller's per-tick messages, serialized once and patched: what rclpy deserializes from
the patched bytes is what was patched in (rclpy as the independent decoder), field by field."""

import numpy as np
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from ddarm_idic.ros.serialized import (
    effort_joint_state_template,
    float64_array_template,
    float64_template,
    vector3_stamped_template,
    wrench_template,
)


def test_command_arrays_of_any_length():
    for n in (1, 3, 7):
        t = float64_array_template(n)
        values = np.linspace(-200.0, 200.0, n)
        t.fields[0][:] = values
        msg = deserialize_message(bytes(t.buffer), Float64MultiArray)
        assert list(msg.data) == values.tolist() and len(msg.layout.dim) == 0 and msg.layout.data_offset == 0


def test_stamped_command_keeps_the_names_and_only_efforts():
    t = effort_joint_state_template(["panda_joint1", "j2", "a_long_joint_name_3"])
    t.fields[0][:] = [1.0, -2.5, 1e-300]
    t.set_stamp(-3, 999_999_999)
    msg = deserialize_message(bytes(t.buffer), JointState)
    assert list(msg.name) == ["panda_joint1", "j2", "a_long_joint_name_3"]
    assert list(msg.effort) == [1.0, -2.5, 1e-300] and len(msg.position) == 0 and len(msg.velocity) == 0
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (-3, 999_999_999)


def test_diagnostics():
    for frame in ("", "world", "base_link"):
        t = vector3_stamped_template(frame)
        t.fields[0][:] = [1e-5, -2e-5, 3.0]
        t.set_stamp(6, 500_000_000)
        msg = deserialize_message(bytes(t.buffer), Vector3Stamped)
        assert msg.header.frame_id == frame and (msg.vector.x, msg.vector.y, msg.vector.z) == (1e-5, -2e-5, 3.0)
        assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (6, 500_000_000)
        w = wrench_template(frame)
        w.fields[0][:] = [135.13, 0.0, -1.0]
        w.fields[1][:] = [0.5, 0.25, 0.125]
        msg = deserialize_message(bytes(w.buffer), WrenchStamped)
        f, m = msg.wrench.force, msg.wrench.torque
        assert (f.x, f.y, f.z, m.x, m.y, m.z) == (135.13, 0.0, -1.0, 0.5, 0.25, 0.125)
    t = float64_template()
    t.fields[0][0] = 0.1034
    assert deserialize_message(bytes(t.buffer), Float64).data == 0.1034
    assert t.stamp_offset is None  # no header, nothing to stamp
