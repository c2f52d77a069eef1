"""Real-time mode: sim time advances on its own (no command waited for) and the newest command is
applied; on an idle machine (`make test-realtime`) it advances at the wall-clock rate.

A 2.5 kHz integration rate keeps the loop well within the machine's speed, so the
pacing (not the step cost) sets the rate; the 25 kHz figure is a benchmark matter.
"""

import time

import numpy as np
import pytest
from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def start_and_listen(nodes, ros_env, peer):
    sim = nodes.start("simulator", "-p", "mode:=realtime", "-p", "integration_rate:=2500.0")
    clocks, efforts = [], []
    peer.node.create_subscription(
        Clock, "/clock", lambda m: clocks.append((time.monotonic(), (m.clock.sec * 10**9 + m.clock.nanosec) * 1e-9)), QOS
    )
    peer.node.create_subscription(JointState, "/joint_states", lambda m: efforts.append(list(m.effort)), QOS)
    assert wait_until(lambda: len(clocks) > 10, timeout=20.0), nodes.log_text(sim)
    return sim, clocks, efforts


def test_realtime_mode_runs_on_its_own_and_applies_the_latest_command(nodes, ros_env):
    with RosPeer(ros_env) as peer:
        sim, clocks, efforts = start_and_listen(nodes, ros_env, peer)
        # no command was ever sent: a lockstep simulator would not have left t = 0
        assert wait_until(lambda: clocks[-1][1] > 0.5, timeout=60.0), clocks[-1]
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert peer.wait_for_match(pub)
        for torque in (1.5, -2.5):
            pub.publish(Float64MultiArray(data=[torque, 0.0, 0.0]))
            assert wait_until(lambda: efforts[-1] == [torque, 0.0, 0.0], timeout=3.0), efforts[-1]
    assert sim.poll() is None


@pytest.mark.realtime
def test_realtime_mode_follows_the_wall_clock(nodes, ros_env):
    with RosPeer(ros_env) as peer:
        sim, clocks, _ = start_and_listen(nodes, ros_env, peer)
        time.sleep(2.5)
        samples = np.array(clocks[-400:])
        # slope of sim time over wall time (reception jitter averages out in the fit)
        rate = np.polyfit(samples[:, 0] - samples[0, 0], samples[:, 1], 1)[0]
        assert 0.85 < rate < 1.15, rate
    assert sim.poll() is None
