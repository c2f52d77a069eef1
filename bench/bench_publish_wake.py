"""What one rclpy publish costs a node that sleeps between ticks (the controller, the trajectory
node, bringup), against one that publishes back to back (the simulator's 25 kHz loop).

A Vector3Stamped publisher (RELIABLE, depth 10) in this process, optionally a subscriber in
another process; ``--publishes`` publishes, each followed by a sleep of ``--sleep`` s (0.004: the
controller's tick period in a real-time run), the publishing thread's CPU time per publish
(``time.thread_time``) taken around each.  On the 2-core VM the figures come from, a publish right
after a 4 ms sleep costs several times what it costs back to back, subscriber or not: the cost of
a process that wakes for every tick, not of the message.  Not part of ``make bench`` (about 40 s);
the controller's per-tick floor in bench/README.md refers to it.

    python -m bench.bench_publish_wake
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from bench.common import summary, write_result
from bench.procs import bench_env

SUBSCRIBER = """
import rclpy
from geometry_msgs.msg import Vector3Stamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
rclpy.init()
node = rclpy.create_node("wake_subscriber")
node.create_subscription(Vector3Stamped, "/bench_wake", lambda m: None,
                         QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


def measure(env: dict, sleep_s: float, subscriber: bool, publishes: int) -> dict:
    import os

    import rclpy
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    sub = subprocess.Popen([sys.executable, "-c", SUBSCRIBER], env=env,
                           stderr=subprocess.DEVNULL) if subscriber else None
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("wake_publisher", context=context)
        pub = node.create_publisher(Vector3Stamped, "/bench_wake",
                                    QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        deadline = time.monotonic() + 30
        while subscriber and pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        msg, costs = Vector3Stamped(), []
        for i in range(publishes):
            msg.header.stamp.nanosec = i
            start = time.thread_time()
            pub.publish(msg)
            costs.append(time.thread_time() - start)
            if sleep_s:
                time.sleep(sleep_s)
        costs = costs[len(costs) // 10:]  # the first ones warm up
        return {"sleep_s": sleep_s, "subscriber": subscriber, "publishes": len(costs),
                "cpu_us_per_publish": summary([c * 1e6 for c in costs]),
                "median_us": statistics.median(costs) * 1e6}
    finally:
        rclpy.shutdown(context=context)
        if sub is not None:
            sub.terminate()
            sub.wait(timeout=10)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--publishes", type=int, default=1500)
    args = parser.parse_args(argv)
    env = bench_env(domain_offset=23)
    cases = [measure(env, sleep_s, subscriber, args.publishes)
             for sleep_s, subscriber in ((0.004, False), (0.004, True), (0.0, True))]
    for case in cases:
        print(f"  sleep {case['sleep_s'] * 1e3:g} ms between publishes, "
              f"{'a' if case['subscriber'] else 'no'} "
              f"subscriber: {case['median_us']:.1f} us CPU per publish (median)")
    path = write_result("publish_wake", {"cases": cases})
    print(f"-> {path}")
    return cases


if __name__ == "__main__":
    main()
