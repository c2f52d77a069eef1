"""When the recorder's queue overflows it reports exactly the messages it did not record."""

import json
import subprocess
import sys

import yaml
from rosbags.highlevel import AnyReader

from conftest import RECORDING_DEFAULTS, wait_until
from ddarm_idic.nodes.load_publisher import STEP_NS

STEPS = 20000


def test_queue_overflow_is_reported_as_lost(nodes, ros_env, tmp_path):
    bag = tmp_path / "lossy"
    # a 5-message queue cannot buffer a publisher going as fast as it can
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "use_sim_time:=false",
                      "-p", "queue_depth:=5")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30)
    run = subprocess.run([sys.executable, "-m", "ddarm_idic.nodes.load_publisher",
                          "--steps", str(STEPS)], env=ros_env, capture_output=True, text=True,
                         timeout=180)
    assert json.loads(run.stdout.strip().splitlines()[-1])["counts"]["/joint_states"] == STEPS
    assert nodes.stop(rec, timeout=60) == 0
    log = nodes.log_text(rec)

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    summary = json.loads(meta["custom_data"]["ddarm_idic.recorder"])["topics"]
    with AnyReader([bag]) as reader:
        for topic in ("/joint_states", "/ft_sensor/wrench"):
            conns = [c for c in reader.connections if c.topic == topic]
            steps = set()
            for conn, _, raw in reader.messages(connections=conns):
                stamp = reader.deserialize(raw, conn.msgtype).header.stamp
                steps.add((stamp.sec * 10**9 + stamp.nanosec) // STEP_NS)
            missing = STEPS - len(steps)
            assert missing > 0, "the tiny queue did not overflow: the test proves nothing"
            # the report is exact: what the bag lacks is lost in gaps or before the first taken
            assert summary[topic]["lost"] + summary[topic]["before_first"] == missing
            assert summary[topic]["lost"] > 0
            assert summary[topic]["received"] == summary[topic]["written"] == len(steps)
    assert "messages lost (publication sequence gaps)" in log
