"""A recorder stopped by SIGINT or SIGTERM in mid-run leaves a complete, readable bag."""

import json
import signal
import subprocess
import sys

import pytest
import yaml
from rosbags.highlevel import AnyReader

from conftest import RECORDING_DEFAULTS, wait_until
from ddarm_idic.nodes.load_publisher import STEP_NS


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_bag_cut_short_by_a_signal_is_complete(nodes, ros_env, tmp_path, sig):
    bag = tmp_path / "cut"
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "use_sim_time:=false",
                      "-p", "report_period:=0.2")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30)
    publisher = subprocess.Popen(  # publishes until stopped
        [sys.executable, "-m", "ddarm_idic.nodes.load_publisher", "--steps", "0"],
        env=ros_env, stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # mid-run: the periodic report (every 0.2 s) shows joint states being written
        assert wait_until(lambda: _written(nodes.log_text(rec)) > 2000, 60), nodes.log_text(rec)
        assert nodes.stop(rec, sig=sig, timeout=60) == 0
        assert publisher.poll() is None  # the publisher was still running: the bag was cut short
    finally:
        publisher.send_signal(signal.SIGINT)
        publisher.wait(timeout=30)

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    summary = json.loads(meta["custom_data"]["ddarm_idic.recorder"])
    stamps = []
    with AnyReader([bag]) as reader:
        assert reader.message_count == meta["message_count"] > 2000
        for conn, _, raw in reader.messages(connections=[c for c in reader.connections
                                                        if c.topic == "/joint_states"]):
            msg = reader.deserialize(raw, conn.msgtype)
            stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    steps = [s // STEP_NS for s in sorted(stamps)]
    assert steps[0] == 0
    # what is missing between the first and last recorded step is what the recorder reported lost
    assert steps[-1] + 1 - len(steps) == summary["topics"]["/joint_states"]["lost"]
    assert summary["topics"]["/joint_states"]["written"] == len(steps)


def _written(log: str) -> int:
    found = [int(line.split("received ")[1].split(",")[0])
             for line in log.splitlines() if line.strip().startswith("/joint_states: received")]
    return found[-1] if found else 0
