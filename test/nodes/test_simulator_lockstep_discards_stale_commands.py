"""Lockstep: a command that arrives before a tick state (a late duplicate) is discarded.

The test answers every tick with a command and its duplicate.  The duplicate arrives
while the simulator integrates the period; if it were kept, the next tick would take
it as its command and the simulator would run ahead of the answered ticks.  A long
control period (N = 5000 steps at 250 kHz and a 50 Hz tick: with the fast step and the
pre-serialized messages still ~0.1 s of wall time) makes sure the duplicate is delivered
before the next tick state even on a loaded machine.
"""

import re

from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

DT_NS = 4_000  # 250 kHz
N = 5000
TICK_NS = N * DT_NS
K = 5
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def test_duplicate_commands_do_not_advance_the_simulator(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "integration_rate:=250000.0", "-p", "control_rate:=50.0")
    states, answered = [], []
    with RosPeer(ros_env) as peer:
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert peer.wait_for_match(pub), nodes.log_text(sim)  # no first command lost

        def on_state(msg):
            t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            states.append(t)
            if t % TICK_NS == 0 and t not in answered and len(answered) < K:
                answered.append(t)
                command = Float64MultiArray(data=[0.0, 0.0, 0.0])
                pub.publish(command)
                pub.publish(command)  # the duplicate

        peer.node.create_subscription(JointState, "/joint_states", on_state, QOS)
        final = K * TICK_NS
        # the final tick re-published (the simulator does so only while it waits for a command):
        # a kept duplicate would have been taken as its command before
        assert wait_until(lambda: states.count(final) >= 3, timeout=60.0), nodes.log_text(sim)
        reached = max(states)
    nodes.stop(sim)
    log = nodes.log_text(sim)
    assert reached == final, f"ran {(reached - final) // TICK_NS} periods ahead\n{log}"
    summary = re.search(r"summary .* commands=(\d+) .* discarded_commands=(\d+)", log)
    assert summary, log
    # one command per period was used; the other K duplicates were dropped at the ticks
    assert int(summary.group(1)) == K
    assert int(summary.group(2)) == K
