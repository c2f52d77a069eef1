"""`python3 -m ddarm_idic.cli.launch_gate`: wait for what bringup waits for before the next node.

A launch file starts the gated node when this process exits 0, as ``bringup`` gates its
start (``ddarm_idic/cli/bringup.py``):

* ``active`` (realtime; ``launch/ddarm_idic.launch.py`` uses it): until the managed node
  ``--node`` (default ``/idic_controller``) reports the lifecycle state ``active``
  (lifecycle_msgs/srv/GetState; it has configured, warmed up and started commanding), so that a
  real-time simulator, which waits for nobody, does not run uncontrolled.
* ``controller``: until the graph shows a publisher of ``/effort_controller/commands`` (a
  controller of another kind; a lifecycle controller has one from its configure on).
* ``reference``: until a ``/idic/reference`` message is received (RELIABLE + TRANSIENT_LOCAL,
  as the trajectory node publishes it), for a launch file of your own that starts a node once
  the path exists (the package's lockstep start needs none: the controller's
  ``wait_for_reference`` holds its first tick until it has the path).

Exit code 0 when the condition is met, and also after ``--timeout`` s with a message (bringup
then starts the node anyway); 130 when interrupted (the launch is shutting down: the gated
node must not start); 2 on bad arguments.  ``--topic`` follows a remapped topic.  ROS
arguments (``--ros-args ...``) are passed to rclpy.
"""

from __future__ import annotations

import argparse
import sys
import time

from ddarm_idic.contract import topics as T

DEFAULT_TOPICS = {"reference": T.REFERENCE.name, "controller": T.COMMANDS.name}
DEFAULT_NODE = T.CONTROLLER_NODE
CONDITIONS = sorted(DEFAULT_TOPICS) + ["active"]
POLL_S = 0.05


def build_parser():
    parser = argparse.ArgumentParser(prog="launch_gate", description=__doc__.splitlines()[0])
    parser.add_argument("condition", choices=CONDITIONS,
                        help=f"reference: {T.REFERENCE.name} received; controller: a publisher "
                             f"of {T.COMMANDS.name} on the graph; active: the managed node "
                             "--node in its lifecycle state active")
    parser.add_argument("--topic", default=None,
                        help="topic to watch (default: the condition's topic of the contract)")
    parser.add_argument("--node", default=DEFAULT_NODE,
                        help="active: the managed node to ask (GetState), default %(default)s")
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="s to wait before letting the launch go on anyway "
                             "(bringup's --match-timeout)")
    return parser


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived (the launch is shutting down)."""


def watcher(node, condition: str, topic: str):
    """A function that tells whether ``condition`` holds on ``topic`` (``active``: the node's
    name), set up before waiting."""
    if condition == "active":
        from ddarm_idic.ros.lifecycle_state import LifecycleStateWatch

        watch = LifecycleStateWatch(node, f"/{topic.strip('/')}/get_state")
        return lambda: watch.poll() == "active"
    if condition == "reference":
        from ddarm_idic.ros import qos as Q

        seen = []
        # the reference's type and QoS (RELIABLE + TRANSIENT_LOCAL), on the watched topic
        node.create_subscription(Q.message_class(T.REFERENCE.type), topic, seen.append,
                                 Q.profile(T.REFERENCE.qos))
        return lambda: bool(seen)
    return lambda: node.count_publishers(topic) > 0


def wait(met, timeout: float, spin_once, stopped) -> bool:
    """True when ``met()`` within ``timeout`` s, False after it; Interrupted when ``stopped()``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if stopped():
            raise Interrupted
        if met():
            return True
        spin_once(POLL_S)
    return met()


def main(argv=None) -> int:
    import signal

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args

    argv = sys.argv if argv is None else ["launch_gate", *argv]
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    topic = (args.node if args.condition == "active"
             else args.topic or DEFAULT_TOPICS[args.condition])
    # our own handlers: a signal only sets a flag, so it cannot land inside an rclpy call
    # (rclpy's would shut the context down under it); the wait loop sees the flag
    signals = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: signals.append(signum))
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("launch_gate")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    log = node.get_logger()
    try:
        met = watcher(node, args.condition, topic)
        log.info(f"waiting for {args.condition} ({topic}, at most {args.timeout:g} s)")
        if wait(met, args.timeout, lambda s: executor.spin_once(timeout_sec=s),
                lambda: bool(signals)):
            log.info(f"{args.condition} seen on {topic}")
        else:
            log.warning(f"no {args.condition} on {topic} after {args.timeout:g} s; going on anyway")
        return 0
    except Interrupted:
        return 130
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
