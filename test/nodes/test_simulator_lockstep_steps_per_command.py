"""Lockstep: every command advances the simulator by exactly N = 100 steps, each step published.

The test plays the controller: it answers every tick JointState (stamp a multiple of
4 ms) with one zero torque command and stops after K commands.
"""

import threading

from conftest import wait_until
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

DT_NS = 40_000
N = 100
TICK_NS = N * DT_NS
K = 12  # commands sent
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_each_command_advances_exactly_one_control_period(nodes, ros_env):
    sim = nodes.start("simulator")
    with RosPeer(ros_env) as peer:
        lock = threading.Lock()
        states, wrenches, clocks, efforts = [], [], [], []
        answered = set()
        answering = threading.Event()
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert peer.wait_for_match(pub), nodes.log_text(sim)  # no first command lost

        def on_state(msg):
            t = stamp_ns(msg)
            with lock:
                states.append(t)
                efforts.append(list(msg.effort))
                if answering.is_set() and t % TICK_NS == 0 and t not in answered and len(answered) < K:
                    answered.add(t)
                    command = Float64MultiArray(data=[0.0, 0.0, 0.0])
                    pub.publish(command)

        peer.node.create_subscription(JointState, "/joint_states", on_state, QOS)
        peer.node.create_subscription(
            WrenchStamped, "/ft_sensor/wrench", lambda m: wrenches.append(stamp_ns(m)), QOS
        )
        peer.node.create_subscription(
            Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), QOS
        )
        # The run starts only once every topic has delivered the waiting t = 0 tick (re-published
        # every 0.1 s): answering the first state seen, as this test once did, let the simulator run
        # all K periods while the wrench and /clock readers, created after the state reader, were
        # still being matched, and their first steps were missing (the known flake).
        assert wait_until(lambda: 0 in states and 0 in wrenches and 0 in clocks, timeout=30.0), nodes.log_text(sim)
        answering.set()
        final = K * TICK_NS
        # no command any more: the simulator waits at the final tick, re-publishing it (it does so
        # only while it waits, after every step before it: ordered, reliable delivery per topic)
        assert wait_until(lambda: states.count(final) >= 5 and final in wrenches and final in clocks,
                          timeout=60.0), nodes.log_text(sim)
        with lock:
            got_states = list(states)
            got_efforts = list(efforts)

    assert sim.poll() is None, nodes.log_text(sim)
    # every step 0 .. K*N exactly, nothing beyond: N steps per command
    assert sorted(set(got_states)) == [k * DT_NS for k in range(K * N + 1)]
    assert max(got_states) == final
    # non-tick steps are published once; the waiting final tick is re-published (every 0.1 s)
    non_tick = [t for t in got_states if t % TICK_NS]
    assert len(non_tick) == len(set(non_tick)) == K * (N - 1)
    assert got_states.count(final) >= 5
    # the wrench of every step, with the same stamps
    assert sorted(set(wrenches)) == sorted(set(got_states))
    # /clock at the ticks only
    assert sorted(set(clocks)) == [k * TICK_NS for k in range(K + 1)]
    # effort = the applied torque: zero
    assert all(e == [0.0, 0.0, 0.0] for e in got_efforts)
