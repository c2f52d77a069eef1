"""Drive the arm: a square with ~/target_pose, then a press with ~/wrench_reference.

A small client of idic_controller (README "Driving the arm", docs/nodes.md).  It sends one
target pose per corner (the controller plans a jerk-limited motion to each, at rest there),
then a target on the contact surface and a wrench reference there, then lets go (f_d = 0)
and goes back to the first corner.  Times are on the node clock: with ``use_sim_time`` (the
default, as the package's nodes) the simulator's, so a lockstep run is paced by sim time.

    python3 examples/drive_square.py                      # the paper's arm and wall (defaults)
    python3 examples/drive_square.py --frame panda_link0 --corner 0.4 -0.1 0.6 \\
        --plane xy --orientation 1 0 0 0 --press-at 0.45 0 0.33 --force 0 0 -15  # the Panda

Exit code 0 when the whole script was sent; 1 when the controller never showed up or the clock
stopped for 30 s (wall) before the end.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

CONTROLLER = "/idic_controller"


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frame", default="base_link", help="the controller's base_frame")
    p.add_argument("--corner", type=float, nargs=3, default=(0.35, -0.1, 0.0),
                   metavar=("X", "Y", "Z"), help="first corner of the square (m)")
    p.add_argument("--side", type=float, default=0.2, help="side of the square (m)")
    p.add_argument("--plane", default="xy", choices=("xy", "xz", "yz"),
                   help="the plane the square is drawn in (its two axes, in this order)")
    p.add_argument("--orientation", type=float, nargs=4, default=(0.0, 0.0, 0.0, 1.0),
                   metavar=("QX", "QY", "QZ", "QW"), help="hand orientation throughout")
    p.add_argument("--press-at", type=float, nargs=3, default=(0.65, 0.0, 0.0),
                   metavar=("X", "Y", "Z"), help="target on the contact surface (m)")
    p.add_argument("--force", type=float, nargs=3, default=(20.0, 0.0, 0.0),
                   metavar=("FX", "FY", "FZ"),
                   help="f_d: the force to exert on the surface (N, base frame)")
    p.add_argument("--dwell", type=float, default=1.2, help="s per corner and per step")
    p.add_argument("--press-for", type=float, default=1.5, help="s of pressing")
    p.add_argument("--ramp", type=float, default=0.5,
                   help="s over which f_d is ramped in and out (a step of f_d on a stiff "
                        "surface overshoots)")
    p.add_argument("--wall-clock", action="store_true", help="use_sim_time false")
    return p.parse_args(argv)


def square(corner, side, plane):
    """The four corners and the first again: along the plane's first axis, then its second."""
    a, b = ("xyz".index(plane[0]), "xyz".index(plane[1]))
    corners = []
    for da, db in ((0, 0), (1, 0), (1, 1), (0, 1), (0, 0)):
        point = list(corner)
        point[a] += da * side
        point[b] += db * side
        corners.append(point)
    return corners


def main(argv=None):
    args = parse(sys.argv[1:] if argv is None else argv)
    rclpy.init()
    node = rclpy.create_node(
        "drive_square",
        parameter_overrides=[Parameter("use_sim_time", value=not args.wall_clock)])
    pose_pub = node.create_publisher(PoseStamped, f"{CONTROLLER}/target_pose", 10)
    wrench_pub = node.create_publisher(WrenchStamped, f"{CONTROLLER}/wrench_reference", 10)
    clocks = []
    node.create_subscription(Clock, "/clock", clocks.append, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def pose(point):
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = node.get_clock().now().to_msg(), args.frame
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = point
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = args.orientation
        pose_pub.publish(msg)
        node.get_logger().info(f"target {[round(v, 4) for v in point]}")

    def wrench(force, log=True):
        msg = WrenchStamped()
        msg.header.stamp, msg.header.frame_id = node.get_clock().now().to_msg(), args.frame
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(f) for f in force)
        wrench_pub.publish(msg)
        if log:
            node.get_logger().info(f"f_d {[round(f, 3) for f in force]} N")

    def ramp(t0, start, end):
        """f_d from ``start`` to ``end`` over args.ramp s from t0, at 50 Hz."""
        count = max(int(round(args.ramp * 50)), 1)
        return [(t0 + args.ramp * k / count,
                 lambda s=k / count: wrench([a + s * (b - a) for a, b in zip(start, end)],
                                            log=s in (0.0, 1.0)))
                for k in range(count + 1)]

    corners = square(args.corner, args.side, args.plane)
    # (seconds after the start, action)
    steps = [(k * args.dwell, lambda c=c: pose(c)) for k, c in enumerate(corners)]
    t = len(corners) * args.dwell
    zero = (0.0, 0.0, 0.0)
    press, release = t + 2 * args.dwell, t + 2 * args.dwell + args.press_for
    steps += [(t, lambda: pose(args.press_at))]  # onto the surface, at rest there ...
    steps += ramp(press, zero, args.force)  # ... then press
    steps += ramp(release, args.force, zero)  # let go
    steps += [(release + args.ramp + args.dwell, lambda: pose(corners[0]))]
    end = steps[-1][0] + 2 * args.dwell
    try:
        deadline = time.monotonic() + 60.0
        while pose_pub.get_subscription_count() == 0 or wrench_pub.get_subscription_count() == 0:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline:
                node.get_logger().error(f"no {CONTROLLER} subscribed to the targets in 60 s")
                return 1
        if not args.wall_clock:
            while not clocks:  # the simulator's clock: start on its first tick
                executor.spin_once(timeout_sec=0.05)
        start = node.get_clock().now().nanoseconds * 1e-9
        node.get_logger().info(f"driving from {start:.3f} s: a {args.side} m square, then "
                               f"{list(args.force)} N at {list(args.press_at)}")
        last, moved = start, time.monotonic()
        while steps or last - start < end:
            executor.spin_once(timeout_sec=0.01)
            now = node.get_clock().now().nanoseconds * 1e-9
            if now != last:
                last, moved = now, time.monotonic()
            elif time.monotonic() - moved > 30.0:
                node.get_logger().error(f"the clock stopped at {now:.3f} s")
                return 1
            while steps and steps[0][0] <= now - start:
                steps.pop(0)[1]()
        node.get_logger().info("done")
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
