"""A publisher of one's own on a controller record topic that offers only VOLATILE (the
recorder subscribes those TRANSIENT_LOCAL, the controller's QoS) is still recorded: the recorder
re-subscribes to match it, says so, and reports what it missed before its first message."""

import json
import time

import yaml
from geometry_msgs.msg import Vector3Stamped
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader

from conftest import wait_until
from rclpy_peer import RosPeer


def test_volatile_publisher_of_a_record_topic_is_recorded(nodes, ros_env, tmp_path):
    bag = tmp_path / "own"
    rec = nodes.start("recorder", "-p", f"output:={bag}", "-p", "use_sim_time:=false",
                      "-p", "topics:=[/idic/task_error]")
    assert wait_until(lambda: "recording 1 topics" in nodes.log_text(rec), 30), nodes.log_text(rec)
    with RosPeer(ros_env) as peer:
        publisher = peer.node.create_publisher(
            Vector3Stamped, "/idic/task_error", QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        msg, sent = Vector3Stamped(), 0

        def publish():
            nonlocal sent
            sent += 1
            msg.header.stamp.sec = sent
            publisher.publish(msg)

        # until the recorder has re-subscribed VOLATILE and its reader matched this publisher
        def matched():
            publish()
            time.sleep(0.02)
            return "subscribing to match them" in nodes.log_text(rec) and publisher.get_subscription_count() > 0
        assert wait_until(matched, 60), nodes.log_text(rec)
        first_after = sent + 1
        for _ in range(50):
            publish()
        # a finite bound: without one a recorder that never acknowledges hangs the suite
        assert publisher.wait_for_all_acked(Duration(seconds=60.0)), nodes.log_text(rec)
        assert nodes.stop(rec, timeout=60) == 0

    stamps = []
    with AnyReader([bag]) as reader:
        for conn, _, raw in reader.messages():
            stamps.append(reader.deserialize(raw, conn.msgtype).header.stamp.sec)
    assert set(range(first_after, sent + 1)) <= set(stamps), (first_after, sent, stamps[-5:])
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    summary = json.loads(meta["custom_data"]["ddarm_idic.recorder"])["topics"]["/idic/task_error"]
    # what the bag lacks is reported: published before the first recorded one, none lost after
    assert summary["lost"] == 0
    assert summary["before_first"] == min(stamps) - 1
    assert summary["received"] == len(stamps) == sent - summary["before_first"]
