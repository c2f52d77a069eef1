"""The recorder's summary tells a topic nobody published from one that was published to but
gave no message: a planar task's controller has no /idic/orientation_error publisher, and the
paper demo listed it under "no messages" as if messages were lost. Here /idic/null_velocity has
a publisher (this test's, which never publishes) and /idic/orientation_error none."""

import rclpy
from rclpy.context import Context
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from ddarm_idic.contract import topics as T
from ddarm_idic.ros.qos import RECORD_QOS


def test_unpublished_and_silent_topics_are_told_apart(nodes, ros_env, tmp_path):
    rec = nodes.start("recorder", "-p", f"output:={tmp_path / 'bag'}", "-p", "use_sim_time:=false",
                      "-p", f"topics:=[{T.ORIENTATION_ERROR.name}, {T.NULL_VELOCITY.name}]",
                      "-p", "discovery_period:=0.1")
    context = Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("silent_publisher", context=context)
    try:
        node.create_publisher(Float64MultiArray, T.NULL_VELOCITY.name, RECORD_QOS)
        assert wait_until(lambda: "recording 2 topics" in nodes.log_text(rec), 30), \
            nodes.log_text(rec)
        # the recorder's subscription matched ours: it has seen the publisher
        assert wait_until(lambda: node.count_subscribers(T.NULL_VELOCITY.name) > 0, 30)
        assert nodes.stop(rec, timeout=60) == 0, nodes.log_text(rec)
    finally:
        node.destroy_node()
        context.try_shutdown()
    log = nodes.log_text(rec)
    assert f"  no messages: {T.NULL_VELOCITY.name}\n" in log, log
    assert (f"  not published (no publisher while recording): {T.ORIENTATION_ERROR.name}\n"
            in log), log
