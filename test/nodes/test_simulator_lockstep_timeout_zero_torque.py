"""Lockstep timeout with on_lockstep_timeout = zero_torque: each tick waits lockstep_timeout
seconds of wall time, then runs the next control period with zero torque."""

import time

from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

TICK_NS = 4_000_000
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def test_zero_torque_after_timeout_advances_one_period_per_timeout(nodes, ros_env):
    timeout = 0.25
    sim = nodes.start(
        "simulator", "-p", f"lockstep_timeout:={timeout}", "-p", "on_lockstep_timeout:=zero_torque"
    )
    clocks, efforts = [], []
    with RosPeer(ros_env) as peer:
        # a volatile reader gets only what is published after it exists: every /clock received
        # was published after `before`, and before the wall time it is looked at
        before = time.monotonic()
        peer.node.create_subscription(
            Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), QOS
        )
        peer.node.create_subscription(JointState, "/joint_states", lambda m: efforts.append(list(m.effort)), QOS)
        assert wait_until(lambda: clocks, timeout=20.0), nodes.log_text(sim)
        c0 = clocks[0]
        # not stuck: sim time advances without any command
        assert wait_until(lambda: clocks[-1] - c0 >= 5 * TICK_NS, timeout=60.0), nodes.log_text(sim)
        c1 = clocks[-1]
        after = time.monotonic()
    ticks = (c1 - c0) // TICK_NS
    # one period per timeout, never faster: both stamps were published within [before, after]
    assert ticks <= (after - before) / timeout + 1, (ticks, after - before)
    assert all(stamp % TICK_NS == 0 for stamp in clocks)
    assert efforts and all(e == [0.0, 0.0, 0.0] for e in efforts)
    assert "running the next control period with zero torque" in nodes.log_text(sim)
