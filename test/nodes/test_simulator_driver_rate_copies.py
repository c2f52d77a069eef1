"""The simulator's control-rate copies: at every tick (and only then) the tick's JointState and
wrench again on /simulator/driver_rate/*, field for field the 25 kHz messages of that step; a
controller-side peer that listens only to the copies drives the lockstep loop.  Started with
driver_rate_copies false (as bringup does) there are none until the parameter is set true."""

import threading
import time

from conftest import wait_until
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ddarm_idic.contract.topics import DRIVER_RATE_STATES, DRIVER_RATE_WRENCH

DRIVER_RATE_STATE_TOPIC, DRIVER_RATE_WRENCH_TOPIC = DRIVER_RATE_STATES.name, DRIVER_RATE_WRENCH.name

DT_NS = 40_000
TICK_NS = 100 * DT_NS
K = 8  # commands sent
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def state_fields(msg):
    return (list(msg.name), list(msg.position), list(msg.velocity), list(msg.effort))


def wrench_fields(msg):
    f, t = msg.wrench.force, msg.wrench.torque
    return (msg.header.frame_id, f.x, f.y, f.z, t.x, t.y, t.z)


def test_copies_are_the_tick_messages_and_drive_the_loop(nodes, ros_env):
    # a torque that moves the arm, so that the copied positions and velocities are not trivial
    sim = nodes.start("simulator", "-p", "driver_rate_copies:=false")
    with RosPeer(ros_env) as peer:
        lock = threading.Lock()
        full_states, full_wrenches, copy_states, copy_wrenches = {}, {}, [], []
        answered = set()
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert peer.wait_for_match(pub), nodes.log_text(sim)

        def on_copy(msg):
            t = stamp_ns(msg)
            with lock:
                copy_states.append((t, state_fields(msg)))
                if t not in answered and len(answered) < K:
                    answered.add(t)
                    pub.publish(Float64MultiArray(data=[3.0, -2.0, 1.0]))

        def on_full(msg):
            with lock:
                full_states[stamp_ns(msg)] = state_fields(msg)

        def on_full_wrench(msg):
            with lock:
                full_wrenches[stamp_ns(msg)] = wrench_fields(msg)

        def on_copy_wrench(msg):
            with lock:
                copy_wrenches.append((stamp_ns(msg), wrench_fields(msg)))

        peer.node.create_subscription(JointState, "/joint_states", on_full, QOS)
        peer.node.create_subscription(WrenchStamped, "/ft_sensor/wrench", on_full_wrench, QOS)
        peer.node.create_subscription(WrenchStamped, DRIVER_RATE_WRENCH_TOPIC, on_copy_wrench, QOS)
        peer.node.create_subscription(JointState, DRIVER_RATE_STATE_TOPIC, on_copy, QOS)
        # copies off: the waiting tick 0 is re-published on /joint_states only
        assert wait_until(lambda: len(full_states) > 0, timeout=30.0), nodes.log_text(sim)
        time.sleep(0.5)
        with lock:
            assert not copy_states and not copy_wrenches and sorted(full_states) == [0]
        peer.set_parameters("simulator", {"driver_rate_copies": True})
        final = K * TICK_NS
        assert wait_until(lambda: final in full_states and any(t == final for t, _ in copy_states),
                          timeout=30.0), nodes.log_text(sim)
        time.sleep(0.3)
        with lock:
            copies, wcopies = list(copy_states), list(copy_wrenches)
            full, wfull = dict(full_states), dict(full_wrenches)

    assert sim.poll() is None, nodes.log_text(sim)
    # the loop ran on the copies alone: every step up to the K-th tick was integrated
    assert sorted(full) == [k * DT_NS for k in range(K * 100 + 1)]
    # copies at the ticks only (the waiting final tick is re-published: repeated stamps)
    assert sorted({t for t, _ in copies}) == [k * TICK_NS for k in range(K + 1)]
    assert sorted({t for t, _ in wcopies}) == [k * TICK_NS for k in range(K + 1)]
    # field for field the 25 kHz message of the same step
    for t, fields in copies:
        assert fields == full[t], t
    for t, fields in wcopies:
        assert fields == wfull[t], t
    moved = [fields[1] for t, fields in copies if t == final][0]
    assert moved != [fields[1] for t, fields in copies if t == 0][0]
