"""Lockstep: the simulator stays at t = 0 until a command arrives and re-publishes the tick.

With the default on_lockstep_timeout = wait and lockstep_timeout = 1 s it must keep
sim time frozen past the timeout, re-publish wrench, state and /clock every 0.1 s of
wall time, and warn that it is waiting.
"""

import time

from conftest import wait_until
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def test_waits_at_the_first_tick_and_republishes(nodes, ros_env):
    sim = nodes.start("simulator")
    states, wrenches, clocks = [], [], []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(JointState, "/joint_states", lambda m: states.append(m), QOS)
        peer.node.create_subscription(
            WrenchStamped, "/ft_sensor/wrench", lambda m: wrenches.append(ns(m.header.stamp)), QOS
        )
        peer.node.create_subscription(Clock, "/clock", lambda m: clocks.append(ns(m.clock)), QOS)
        assert wait_until(lambda: states, timeout=20.0), nodes.log_text(sim)
        start = time.monotonic()
        time.sleep(1.6)  # past lockstep_timeout = 1 s
        received = len(states)
        elapsed = time.monotonic() - start
    assert sim.poll() is None
    assert {ns(m.header.stamp) for m in states} == {0}
    assert set(wrenches) == {0} and set(clocks) == {0}
    # re-published every 0.1 s (allow for scheduling on a loaded machine)
    assert received >= 0.5 * elapsed / 0.1
    assert len(wrenches) >= 0.5 * elapsed / 0.1 and len(clocks) >= 0.5 * elapsed / 0.1
    # the initial state: at rest, zero torque, named joints in URDF order
    first = states[0]
    assert list(first.name) == ["joint1", "joint2", "joint3"]
    assert list(first.velocity) == [0.0, 0.0, 0.0]
    assert list(first.effort) == [0.0, 0.0, 0.0]
    assert wait_until(lambda: "waiting for a command" in nodes.log_text(sim), timeout=2.0)
