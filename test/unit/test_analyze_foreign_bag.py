"""A bag `analyze` did not write (a real arm's): 1 kHz states with joints in another order and
no efforts, the wrench in the base frame, epoch time stamps, no controller topics.

It is made from the core scenario bag, so its metrics must be those of that bag.
"""

import json

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from ddarm_idic.cli import analyze
from ddarm_idic.bag.core_bag import core_bags

STORE = get_typestore(Stores.ROS2_JAZZY)
EPOCH = 1_765_000_000 * 10**9  # a wall-clock origin, as on a real arm
ORDER = [2, 0, 1]  # joint3, joint1, joint2


def shift(stamp):
    ns = stamp.sec * 10**9 + stamp.nanosec + EPOCH
    return STORE.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def make_foreign_bag(source, target):
    topics = ("/joint_states", "/ft_sensor/wrench", "/idic/reference", "/effort_controller/commands")
    with AnyReader([source]) as reader:
        kept = []
        for conn, t, raw in reader.messages(connections=[c for c in reader.connections
                                                         if c.topic in topics]):
            msg = reader.deserialize(raw, conn.msgtype)
            if hasattr(msg, "header") and conn.topic != "/idic/reference":
                if (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) % 1_000_000:
                    continue  # 1 kHz
            kept.append((conn, t, msg))
    q_at = {msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec: np.array(msg.position)
            for conn, _, msg in kept if conn.topic == "/joint_states"}
    writer = Writer(target, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    for conn, t, msg in kept:
        if conn.topic == "/joint_states":
            msg.name = [msg.name[i] for i in ORDER]
            msg.position, msg.velocity = msg.position[ORDER], msg.velocity[ORDER]
            msg.effort = np.zeros(0)
        elif conn.topic == "/ft_sensor/wrench":
            # ee_link -> base_link: for the planar arm a rotation about z by q1 + q2 + q3
            a = q_at[msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec].sum()
            f = msg.wrench.force
            f.x, f.y = np.cos(a) * f.x - np.sin(a) * f.y, np.sin(a) * f.x + np.cos(a) * f.y
            msg.header.frame_id = "base_link"
        if hasattr(msg, "header"):
            msg.header.stamp = shift(msg.header.stamp)
        if conn.topic not in conns:
            conns[conn.topic] = writer.add_connection(conn.topic, conn.msgtype, typestore=STORE)
        writer.write(conns[conn.topic], t + EPOCH, STORE.serialize_cdr(msg, conn.msgtype))
    writer.close()
    return target


def test_foreign_bag_gives_the_metrics_of_the_source_bag(tmp_path_factory):
    source = core_bags(tmp_path_factory.getbasetemp() / "shared")["mcap"]
    foreign = make_foreign_bag(source, tmp_path_factory.mktemp("foreign") / "arm_bag")
    results = {}
    for name, bag in (("source", source), ("foreign", foreign)):
        out = tmp_path_factory.mktemp(f"out_{name}")
        assert analyze.main([str(bag), "--out", str(out), "--quiet"]) == 0
        results[name] = json.loads((out / "metrics.json").read_text())
    src, arm = results["source"], results["foreign"]
    assert arm["time_origin_ns"] == EPOCH  # times counted from the path start, not the epoch
    assert arm["analysis"]["states_analysed"] == src["analysis"]["states_analysed"]
    for phase in ("before_contact", "during_contact", "after_contact"):
        assert arm["tracking_error_m"][phase]["max"] == pytest.approx(
            src["tracking_error_m"][phase]["max"], abs=1e-9)
    assert arm["first_contact_time_s"] == pytest.approx(src["first_contact_time_s"], abs=1.5e-3)
    # same sample at the deepest point: the base-frame force of both routes agrees
    assert arm["contact_force"]["at_deepest_reference_N"] == pytest.approx(
        src["contact_force"]["at_deepest_reference_N"], abs=1e-6)
    assert arm["contact_force"]["peak_normal_N"] <= src["contact_force"]["peak_normal_N"] + 1e-9
    assert arm["manipulability_range"] == pytest.approx(src["manipulability_range"], abs=1e-12)
    assert arm["null_velocity_error"]["max"] == pytest.approx(src["null_velocity_error"]["max"], abs=1e-9)
    # no efforts: torques from the commands (the held command is the applied torque here)
    assert arm["torque"]["source"] == "/effort_controller/commands"
    assert arm["torque"]["peak_abs_Nm"] == pytest.approx(src["torque"]["peak_abs_Nm"], rel=1e-12)
    assert arm["controller_consistency"] is None
