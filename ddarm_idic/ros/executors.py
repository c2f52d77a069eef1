"""The executor the package's nodes and tools spin with.

rclpy's ``EventsExecutor`` (``rclpy.experimental`` in Jazzy) takes a message for a fraction of the
``SingleThreadedExecutor``'s Python round trip, which matters for the 250 Hz topics the
controller, the trajectory node and bringup serve.  ``DDARM_IDIC_EXECUTOR=single`` selects the
``SingleThreadedExecutor`` instead (for comparison, or if an rclpy build lacks the former).
"""

from __future__ import annotations

import os

from rclpy.executors import SingleThreadedExecutor


def make_executor():
    """An ``EventsExecutor`` unless ``DDARM_IDIC_EXECUTOR=single`` or it cannot be imported."""
    if os.environ.get("DDARM_IDIC_EXECUTOR", "events") == "events":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except ImportError:
            pass
    return SingleThreadedExecutor()
