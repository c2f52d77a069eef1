"""wait_for_subscribers: the simulator publishes nothing before its 25 kHz writers are matched.

With ``wait_for_subscribers`` = /joint_states and /ft_sensor/wrench (bringup --record sets the
25 kHz topics its recorder records: the recorder starts together with the simulator) neither the
t = 0 state nor /clock is published while one of them lacks a matched reader: a reader of /clock
and /joint_states does not release it.  A topic the simulator does not publish is refused.  Once both are matched the first message the
reader gets is the t = 0 state (nothing was sent before it), and the wait is logged.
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


def test_nothing_is_published_before_both_state_topics_are_matched(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "wait_for_subscribers:=[/joint_states,/ft_sensor/wrench]",
                      "-p", "duration:=0.1")
    states, wrenches, clocks = [], [], []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(Clock, "/clock", lambda m: clocks.append(ns(m.clock)), QOS)
        peer.node.create_subscription(JointState, "/joint_states", lambda m: states.append(ns(m.header.stamp)), QOS)
        # /joint_states matched in the simulator's own view (its log, every 5 s), /ft_sensor/wrench
        # not: still nothing published
        one_of_two = ("for a matched subscriber of each of ['/joint_states', '/ft_sensor/wrench'] "
                      "(now: /joint_states 1, /ft_sensor/wrench 0)")
        assert wait_until(lambda: one_of_two in nodes.log_text(sim), timeout=40.0), nodes.log_text(sim)
        time.sleep(0.3)
        assert clocks == [] and states == [], (clocks[:3], states[:3])
        assert sim.poll() is None
        peer.node.create_subscription(WrenchStamped, "/ft_sensor/wrench",
                                      lambda m: wrenches.append(ns(m.header.stamp)), QOS)
        assert wait_until(lambda: "subscribers matched after" in nodes.log_text(sim), timeout=30.0), nodes.log_text(sim)
        assert wait_until(lambda: states and wrenches and clocks, timeout=30.0), nodes.log_text(sim)
    # the reader got the run from its first message: the t = 0 state, then t = 0's wrench and clock
    assert states[0] == 0 and wrenches[0] == 0 and clocks[0] == 0
    text = nodes.log_text(sim)
    assert "subscribers matched after" in text and "(/joint_states 1, /ft_sensor/wrench 1); starting" in text


def test_a_topic_it_does_not_publish_is_refused(nodes):
    sim = nodes.start("simulator", "-p", "wait_for_subscribers:=[/joint_states,/arm/joint_states]")
    assert sim.wait(timeout=60) == 2
    assert ("invalid parameter wait_for_subscribers: ['/arm/joint_states'] not among the simulator's topics"
            in nodes.log_text(sim)), nodes.log_text(sim)


def test_the_default_does_not_wait(nodes, ros_env):
    sim = nodes.start("simulator")
    clocks = []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(Clock, "/clock", lambda m: clocks.append(ns(m.clock)), QOS)
        assert wait_until(lambda: clocks, timeout=30.0), nodes.log_text(sim)
    assert "wait_for_subscribers" not in nodes.log_text(sim)
