"""With storage sqlite3 the recorder writes a .db3 bag that holds every message."""

import json
import subprocess
import sys

import yaml
from rosbags.highlevel import AnyReader

from conftest import RECORDING_DEFAULTS, wait_until
from ddarm_idic.nodes.load_publisher import STEP_NS, joint_values


def test_sqlite3_bag_holds_every_message(nodes, ros_env, tmp_path):
    bag = tmp_path / "lite"
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "storage:=sqlite3",
                      "-p", "use_sim_time:=false")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30)
    run = subprocess.run([sys.executable, "-m", "ddarm_idic.nodes.load_publisher", "--steps", "5000"],
                         env=ros_env, capture_output=True, text=True, timeout=120)
    published = json.loads(run.stdout.strip().splitlines()[-1])
    assert published["acked"]
    assert nodes.stop(rec, timeout=60) == 0

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "sqlite3" and meta["version"] == 9
    assert (bag / "lite.db3").is_file() and not list(bag.glob("*.mcap"))
    counts = {}
    with AnyReader([bag]) as reader:
        for conn, _, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == "/joint_states":
                msg = reader.deserialize(raw, conn.msgtype)
                k = (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) // STEP_NS
                assert list(msg.position) == joint_values(k)[0]
    assert counts == published["counts"]
