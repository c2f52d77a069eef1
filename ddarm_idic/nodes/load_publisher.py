"""`python -m ddarm_idic.nodes.load_publisher`: the simulator's topics as fast as possible.

A load generator for the recorder (its tests and throughput measurements): it publishes
``--steps`` WrenchStamped + JointState pairs on ``/ft_sensor/wrench`` and
``/joint_states`` (stamps t_k = k * 40 us, like the 25 kHz simulator), and every
``--tick`` steps a ``/effort_controller/commands``, ``/idic/manipulability``,
``/idic/task_error`` and (``--clock``) ``/clock`` message; one ``/idic/reference`` at
the start (TRANSIENT_LOCAL).  Values are a known function of k (:func:`joint_values`,
:func:`wrench_values`), so a reader can check every payload.  It waits until each
publisher is matched (``--wait-subscribers``) and prints one JSON line with the counts
and its publishing rate, after every reliable subscriber acknowledged every message.
``--steps 0`` publishes until SIGINT/SIGTERM.  ROS arguments (``--ros-args -r from:=to``)
remap the topics.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Transform, Twist, Vector3Stamped, WrenchStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from ddarm_idic.contract import topics as T
from ddarm_idic.ros import qos as Q

STEP_NS = 40_000  # 25 kHz
JOINTS = ["joint1", "joint2", "joint3"]


def joint_values(k: int):
    """(position, velocity, effort) published at step k."""
    return [1e-3 * k, -2e-3 * k, 0.5], [float(k), 0.25, -float(k)], [0.125 * k, 1.0, -3.0]


def wrench_values(k: int):
    """(force, torque) published at step k."""
    return [float(k), -0.5 * k, 0.0], [0.0, 0.0, 1e-3 * k]


def stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000, help="step pairs; 0: until a signal")
    parser.add_argument("--tick", type=int, default=100, help="steps between tick-rate topics")
    parser.add_argument("--clock", action="store_true", help="also publish /clock = t_k at ticks")
    parser.add_argument("--depth", type=int, default=100000,
                        help="publisher KEEP_LAST depth (deep: a reliable writer can resend "
                             "whatever a starved reader missed)")
    parser.add_argument("--best-effort", action="store_true", help="BEST_EFFORT /joint_states")
    parser.add_argument("--wait-subscribers", type=float, default=20.0,
                        help="s to wait until the 25 kHz publishers are matched")
    argv = sys.argv if argv is None else ["load_publisher", *argv]
    args = parser.parse_args(remove_ros_args(argv)[1:])

    stop = False

    def on_signal(_sig, _frame):
        nonlocal stop
        stop = True

    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node = Node("load_publisher")
    reliable = T.Qos("reliable", "volatile", args.depth)
    js_qos = T.Qos("best_effort" if args.best_effort else "reliable", "volatile", args.depth)
    pub_js = Q.publisher(node, T.JOINT_STATES, js_qos)
    pub_w = Q.publisher(node, T.WRENCH, reliable)
    pub_cmd = Q.publisher(node, T.COMMANDS, reliable)
    # the controller's diagnostics with the controller's QoS (TRANSIENT_LOCAL, its last ticks)
    pub_m = Q.publisher(node, T.MANIPULABILITY)
    pub_e = Q.publisher(node, T.TASK_ERROR)
    pub_clock = Q.publisher(node, T.CLOCK, reliable) if args.clock else None
    pub_ref = Q.publisher(node, T.REFERENCE)

    deadline = time.monotonic() + args.wait_subscribers
    while (pub_js.get_subscription_count() == 0 or pub_w.get_subscription_count() == 0) \
            and time.monotonic() < deadline and not stop:
        time.sleep(0.02)
    time.sleep(0.3)  # let the tick-rate topics match too

    ref = MultiDOFJointTrajectory()
    ref.header.frame_id = "base_link"
    ref.joint_names = ["ee"]
    for i in range(3):
        point = MultiDOFJointTrajectoryPoint()
        tf = Transform()
        tf.translation.x, tf.translation.y = 0.2 + 0.1 * i, -0.05 * i
        tf.rotation.w = 1.0
        twist = Twist()
        twist.linear.x = 0.1
        point.transforms, point.velocities, point.accelerations = [tf], [twist], [Twist()]
        point.time_from_start.sec = i
        ref.points.append(point)
    pub_ref.publish(ref)
    counts = {T.REFERENCE.name: 1, T.JOINT_STATES.name: 0, T.WRENCH.name: 0,
              T.COMMANDS.name: 0, T.MANIPULABILITY.name: 0, T.TASK_ERROR.name: 0}
    if pub_clock:
        counts[T.CLOCK.name] = 0

    js = JointState()
    js.name = list(JOINTS)
    w = WrenchStamped()
    w.header.frame_id = "ee_link"
    start = time.perf_counter()
    k = 0
    while (args.steps == 0 or k < args.steps) and not stop:
        t = stamp(k * STEP_NS)
        w.header.stamp = t
        (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z), \
            (w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) = wrench_values(k)
        pub_w.publish(w)
        js.header.stamp = t
        js.position, js.velocity, js.effort = joint_values(k)
        pub_js.publish(js)
        if k % args.tick == 0:
            pub_cmd.publish(Float64MultiArray(data=[float(k), 1.0, 2.0]))
            pub_m.publish(Float64(data=1e-6 * k))
            e = Vector3Stamped()
            e.header.stamp = t
            e.vector.x = 1e-9 * k
            pub_e.publish(e)
            for topic in (T.COMMANDS, T.MANIPULABILITY, T.TASK_ERROR):
                counts[topic.name] += 1
            if pub_clock:
                pub_clock.publish(Clock(clock=t))
                counts[T.CLOCK.name] += 1
        k += 1
    elapsed = time.perf_counter() - start
    counts[T.JOINT_STATES.name] = counts[T.WRENCH.name] = k
    # Stay until every reliable subscriber acknowledged everything: an exiting writer takes
    # its unacknowledged samples (a burst a starved reader has not received yet) with it.
    acked = all(p.wait_for_all_acked(Duration(seconds=30.0))
                for p in (pub_w, pub_js, pub_cmd, pub_m, pub_e, pub_ref)
                + ((pub_clock,) if pub_clock else ()))
    print(json.dumps({"counts": counts, "steps": k, "seconds": elapsed, "acked": acked,
                      "rate": 2 * k / elapsed if elapsed > 0 else 0.0}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
