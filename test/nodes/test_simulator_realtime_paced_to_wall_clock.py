"""Real-time mode: sim time advances at the wall-clock rate and the newest command is applied.

A 2.5 kHz integration rate keeps the loop well within the machine's speed, so the
pacing (not the step cost) sets the rate; the 25 kHz figure is a benchmark matter.
"""

import time

import numpy as np
from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def test_realtime_mode_follows_the_wall_clock_and_the_latest_command(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "mode:=realtime", "-p", "integration_rate:=2500.0")
    clocks, efforts = [], []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(
            Clock, "/clock", lambda m: clocks.append((time.monotonic(), (m.clock.sec * 10**9 + m.clock.nanosec) * 1e-9)), QOS
        )
        peer.node.create_subscription(JointState, "/joint_states", lambda m: efforts.append(list(m.effort)), QOS)
        assert wait_until(lambda: len(clocks) > 10, timeout=20.0), nodes.log_text(sim)
        time.sleep(2.5)
        samples = np.array(clocks[-400:])
        # slope of sim time over wall time (reception jitter averages out in the fit)
        rate = np.polyfit(samples[:, 0] - samples[0, 0], samples[:, 1], 1)[0]
        assert 0.85 < rate < 1.15, rate

        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert peer.wait_for_match(pub)
        for torque in (1.5, -2.5):
            pub.publish(Float64MultiArray(data=[torque, 0.0, 0.0]))
            assert wait_until(lambda: efforts[-1] == [torque, 0.0, 0.0], timeout=3.0), efforts[-1]
    assert sim.poll() is None
