"""The recorder writes every published message, bytes unchanged, into a Jazzy MCAP bag.

A load publisher in another process sends 25 kHz-stamped JointState + WrenchStamped as
fast as it can plus tick-rate topics; the bag read back with rosbags must hold exactly
what was published, each payload equal to the value it was published with, and the
metadata a Jazzy ``ros2 bag`` expects (version 9, mcap, definitions, offered QoS).
"""

import json
import re
import subprocess
import sys
import time

import numpy as np
import yaml
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from conftest import RECORDING_DEFAULTS, wait_until
from ddarm_idic.nodes.load_publisher import STEP_NS, joint_values, wrench_values

STEPS = 20000


def publish(env, *args, timeout=180):
    run = subprocess.run(
        [sys.executable, "-m", "ddarm_idic.nodes.load_publisher", *args],
        env=env, capture_output=True, text=True, timeout=timeout,
    )
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result["acked"]  # every message reached the recorder's DDS reader
    return result


def test_every_message_is_recorded_with_its_payload(nodes, ros_env, tmp_path):
    bag = tmp_path / "run"
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "use_sim_time:=false")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30), nodes.log_text(rec)
    started_ns = time.time_ns()
    published = publish(ros_env, "--steps", str(STEPS))
    assert nodes.stop(rec, timeout=60) == 0
    log = nodes.log_text(rec)
    assert "differs from the Jazzy definition" not in log  # publisher type hashes match the bag's

    counts = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, stamp, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            # the bag time is the receive time (system time here): inside the run
            assert started_ns - 5e9 < stamp < time.time_ns()
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/joint_states":
                k, rem = divmod(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec, STEP_NS)
                assert rem == 0
                assert list(msg.name) == ["joint1", "joint2", "joint3"]
                position, velocity, effort = joint_values(k)
                np.testing.assert_array_equal(msg.position, position)
                np.testing.assert_array_equal(msg.velocity, velocity)
                np.testing.assert_array_equal(msg.effort, effort)
            elif conn.topic == "/ft_sensor/wrench":
                k = (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) // STEP_NS
                force, torque = wrench_values(k)
                f, t = msg.wrench.force, msg.wrench.torque
                assert msg.header.frame_id == "ee_link"
                assert [f.x, f.y, f.z] == force and [t.x, t.y, t.z] == torque
            elif conn.topic == "/idic/reference":
                assert [p.transforms[0].translation.x for p in msg.points] == [0.2 + 0.1 * i for i in range(3)]
        topics = {c.topic: c for c in reader.connections}
    assert counts == published["counts"]

    # what ros2 bag info / play on Jazzy read
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["relative_file_paths"] == ["run.mcap"] and (bag / "run.mcap").is_file()
    assert meta["message_count"] == sum(published["counts"].values())
    by_topic = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    js = by_topic["/joint_states"]["topic_metadata"]
    assert js["type"] == "sensor_msgs/msg/JointState"
    assert js["type_description_hash"].startswith("RIHS01_")
    assert js["offered_qos_profiles"][0]["reliability"] == "reliable"
    assert by_topic["/idic/reference"]["topic_metadata"]["offered_qos_profiles"][0]["durability"] \
        == "transient_local"
    assert topics["/joint_states"].msgdef.data.startswith("std_msgs/Header header")

    # the recorder's own accounting, in the bag and the log
    summary = json.loads(meta["custom_data"]["ddarm_idic.recorder"])
    assert summary["lost"] == 0
    assert summary["received"] == summary["written"] == meta["message_count"]
    rate = re.search(r"(\d+) msgs/s while busy", log)
    print(f"\npublisher {published['rate']:.0f} msgs/s, recorder {rate.group(1)} msgs/s while busy")
