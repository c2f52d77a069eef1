"""Where the controller's arm model comes from: a URDF file or the ``robot_description`` topic
(waited for), loaded with the URDF parser's complaints folded into one error line
(docs/nodes.md, idic_controller "Model")."""

from __future__ import annotations

import os
import sys
import tempfile
import time

from rclpy.executors import ExternalShutdownException
from rclpy.serialization import deserialize_message
from std_msgs.msg import String

from ddarm_idic.contract import topics as T

from . import parameters as P
from .rclpy_internal import SubscriptionWaitSet, TakeOnlySubscription


def load_model_one_line(load):
    """``load()``, with what the URDF parser prints on stderr folded into the one-line error.

    urdfdom reports XML errors on the C-level stderr; on failure that text (without its
    source-location lines) joins the StartupError message, on success it is passed on.
    """
    error = None
    with tempfile.TemporaryFile() as captured:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            arm = load()
        except P.StartupError as exc:
            error = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        text = captured.read().decode(errors="replace")
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if error is not None:
        detail = "; ".join(line for line in lines if not line.startswith("at line "))
        raise P.StartupError(f"{error} ({detail})" if detail else str(error))
    if text:
        sys.stderr.write(text)
    return arm


def wait_for_robot_description(node, qos, stop_requested) -> str:
    """The URDF XML from ``robot_description`` (waits for it; Ctrl-C stops the wait).

    A reader of its own, waited on outside the executor: configure may run inside the
    executor's ChangeState callback."""
    sub = TakeOnlySubscription(node, String, T.ROBOT_DESCRIPTION.name, qos)
    topic = sub.topic_name
    start = time.monotonic()
    reported = start
    received = None
    try:
        with SubscriptionWaitSet(node.context, [sub], []) as waits:
            while received is None:
                if not node.context.ok() or stop_requested():
                    raise ExternalShutdownException()
                waits.wait(100_000_000)
                raw = sub.take_newest()
                if raw is not None:
                    received = deserialize_message(raw, String).data
                elif time.monotonic() - reported >= 5.0:
                    reported = time.monotonic()
                    node.get_logger().info(
                        f"waiting {reported - start:.0f} s for the URDF on {topic} "
                        "(std_msgs/String, transient local)")
    finally:
        sub.destroy()
    node.get_logger().info(f"arm model from {topic} ({len(received)} characters)")
    return received

def model_from_urdf(node, xml: str):
    with tempfile.NamedTemporaryFile("w", suffix=".urdf") as urdf:
        urdf.write(xml)
        urdf.flush()
        try:
            arm = P.load_model(node, urdf_path=urdf.name)
        except P.StartupError as exc:
            text = str(exc).replace(f"URDF file '{urdf.name}'", "the URDF")
            text = text.replace(urdf.name, "the URDF")
            raise P.StartupError(f"robot_description: {text}") from None
    return arm
