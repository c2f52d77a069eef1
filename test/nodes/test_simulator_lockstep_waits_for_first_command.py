"""Lockstep: the simulator stays at t = 0 until a command arrives and re-publishes the tick.

With the default on_lockstep_timeout = wait and lockstep_timeout = 1 s it must keep
sim time frozen past the timeout, re-publish wrench, state and /clock every 0.1 s of
wall time, and warn that it is waiting.
"""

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
        # past lockstep_timeout = 1 s: the simulator says so, and goes on re-publishing the tick
        assert wait_until(lambda: "waiting for a command" in nodes.log_text(sim), timeout=30.0), nodes.log_text(sim)
        seen = len(states), len(wrenches), len(clocks)
        assert wait_until(lambda: min(len(states) - seen[0], len(wrenches) - seen[1], len(clocks) - seen[2]) >= 3,
                          timeout=30.0), (seen, len(states), len(wrenches), len(clocks))
    assert sim.poll() is None
    assert {ns(m.header.stamp) for m in states} == {0}  # sim time frozen
    assert set(wrenches) == {0} and set(clocks) == {0}
    # the initial state: at rest, zero torque, named joints in URDF order
    first = states[0]
    assert list(first.name) == ["joint1", "joint2", "joint3"]
    assert list(first.velocity) == [0.0, 0.0, 0.0]
    assert list(first.effort) == [0.0, 0.0, 0.0]
