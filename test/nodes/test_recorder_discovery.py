"""Topics outside the package's contract are found in the graph; QoS adapts to the publishers."""

import signal
import subprocess
import sys

import yaml
from rosbags.highlevel import AnyReader

from conftest import wait_until


def test_best_effort_and_unknown_topics_are_recorded(nodes, ros_env, tmp_path):
    bag = tmp_path / "found"
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "use_sim_time:=false",
                      "-p", "topics:=[/joint_states, /custom/manipulability]",
                      "-p", "report_period:=0.2")
    assert wait_until(lambda: "recording 2 topics" in nodes.log_text(rec), 30)
    # /joint_states best effort: the recorder's RELIABLE contract subscription cannot match it;
    # /idic/manipulability remapped to a name the recorder has no type for
    publisher = subprocess.Popen(
        [sys.executable, "-m", "ddarm_idic.nodes.load_publisher", "--steps", "0", "--best-effort",
         "--wait-subscribers", "0", "--ros-args", "-r", "/idic/manipulability:=/custom/manipulability"],
        env=ros_env, stdout=subprocess.DEVNULL, start_new_session=True)
    try:
        def recorded(topic):
            lines = [line for line in nodes.log_text(rec).splitlines()
                     if line.strip().startswith(topic + ":")]
            return lines and int(lines[-1].split("received ")[1].split(",")[0]) > 20
        assert wait_until(lambda: recorded("/joint_states") and recorded("/custom/manipulability"), 60), \
            nodes.log_text(rec)
        assert nodes.stop(rec, timeout=60) == 0
    finally:
        publisher.send_signal(signal.SIGINT)
        publisher.wait(timeout=30)
    assert "subscribing to match them" in nodes.log_text(rec)

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    topics = {t["topic_metadata"]["name"]: t["topic_metadata"] for t in meta["topics_with_message_count"]}
    assert topics["/joint_states"]["offered_qos_profiles"][0]["reliability"] == "best_effort"
    assert topics["/custom/manipulability"]["type"] == "std_msgs/msg/Float64"
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/custom/manipulability"]
        values = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages(connections=conns)]
    # published every 100 steps as 1e-6 * k: consecutive values 1e-4 apart
    assert len(values) > 20
    assert all(abs(b - a - 1e-4) < 1e-12 for a, b in zip(values, values[1:]))
