"""An rclpy node inside the test process, on the test's ROS_DOMAIN_ID, spun in a thread.

Tests use it to play the other side of a node under test (a controller sending
commands, a /clock source, a subscriber, a parameter client).  Each peer has its own
rclpy Context, so tests never share state and nothing leaks into the next test.
"""

from __future__ import annotations

import os
import threading
import time

import rclpy
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions


class RosPeer:
    def __init__(self, env, name="test_peer"):
        # discovery range is read from the environment when the participant is created
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        self.context = rclpy.Context()
        rclpy.init(
            args=[],
            context=self.context,
            domain_id=int(env["ROS_DOMAIN_ID"]),
            signal_handler_options=SignalHandlerOptions.NO,
        )
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:  # shutdown while waiting
                if self._running:
                    raise

    def close(self):
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ helpers

    def wait_for_publisher(self, topic, timeout=15.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.node.count_publishers(topic) > 0:
                return True
            time.sleep(0.05)
        return False

    def wait_for_subscriber(self, topic, timeout=15.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.node.count_subscribers(topic) > 0:
                return True
            time.sleep(0.05)
        return False

    @staticmethod
    def wait_for_match(publisher, timeout=15.0) -> bool:
        """Until ``publisher`` is matched with a subscription (the graph alone is not enough:
        a message published before the endpoints match is lost for a volatile reader)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if publisher.get_subscription_count() > 0:
                return True
            time.sleep(0.02)
        return False

    def call(self, srv_type, name, request, timeout=10.0):
        """Call a service and return the response (None on timeout)."""
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                return None
            future = client.call_async(request)
            deadline = time.monotonic() + timeout
            while not future.done() and time.monotonic() < deadline:
                time.sleep(0.01)
            return future.result() if future.done() else None
        finally:
            self.node.destroy_client(client)

    def set_parameters(self, node_name, values: dict):
        """SetParametersResult list for {name: value} on ``node_name`` (one request)."""
        request = SetParameters.Request()
        request.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        response = self.call(SetParameters, f"/{node_name}/set_parameters", request)
        assert response is not None, f"/{node_name}/set_parameters did not answer"
        return response.results

    def get_parameters(self, node_name, names):
        request = GetParameters.Request()
        request.names = list(names)
        response = self.call(GetParameters, f"/{node_name}/get_parameters", request)
        assert response is not None, f"/{node_name}/get_parameters did not answer"
        values = [Parameter.from_parameter_msg(_msg(n, v)).value for n, v in zip(names, response.values)]
        return [list(v) if hasattr(v, "typecode") else v for v in values]  # array.array -> list


def _msg(name, value):
    from rcl_interfaces.msg import Parameter as ParameterMsg

    return ParameterMsg(name=name, value=value)
