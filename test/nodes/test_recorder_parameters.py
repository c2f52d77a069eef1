"""At runtime the recorder takes a valid report_period, rejects a bad one and keeps read-only ones."""

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from conftest import RECORDING_DEFAULTS, wait_until


def test_runtime_parameter_changes(nodes, ros_env, tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rec = nodes.start("recorder", "-p", f"output:={tmp_path / 'bag'}")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    node = Node("parameter_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        client = AsyncParameterClient(node, "recorder")
        assert client.wait_for_services(timeout_sec=30.0)

        def set_one(name, value):
            future = client.set_parameters([Parameter(name, value=value)])
            executor.spin_until_future_complete(future, timeout_sec=30.0)
            return future.result().results[0]

        bad = set_one("report_period", 0.05)
        assert not bad.successful and "report_period" in bad.reason
        assert set_one("report_period", 0.5).successful
        assert not set_one("output", "/tmp/elsewhere").successful  # read-only
        assert not set_one("storage", "sqlite3").successful
        # the accepted value is applied: progress lines appear
        assert wait_until(lambda: nodes.log_text(rec).count("recording 0 messages") >= 2, 30)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert nodes.stop(rec) == 0
