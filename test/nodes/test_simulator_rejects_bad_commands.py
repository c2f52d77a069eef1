"""Malformed commands (wrong length, NaN, inf) are logged and ignored; the simulator runs on."""


from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

TICK_NS = 4_000_000
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def test_bad_commands_are_rejected_and_a_good_one_still_works(nodes, ros_env):
    sim = nodes.start("simulator")
    stamps = []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(
            JointState, "/joint_states",
            lambda m: stamps.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec), QOS,
        )
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert wait_until(lambda: stamps, timeout=20.0), nodes.log_text(sim)
        assert peer.wait_for_match(pub)
        for bad in ([0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [float("nan"), 0.0, 0.0], [0.0, float("inf"), 0.0]):
            pub.publish(Float64MultiArray(data=bad))
        # each is logged (throttled: at least the first) and none counted as the tick's command
        assert wait_until(lambda: "rejected command" in nodes.log_text(sim), timeout=30.0), nodes.log_text(sim)
        assert sim.poll() is None
        pub.publish(Float64MultiArray(data=[0.0, 0.0, 0.0]))
        # the good command advances exactly one period: had a bad one been taken, this one would
        # be the next tick's command and the simulator would go on to 2 periods
        assert wait_until(lambda: stamps.count(TICK_NS) >= 3, timeout=30.0), nodes.log_text(sim)
        assert max(stamps) == TICK_NS
    log = nodes.log_text(sim)
    assert "rejected command with 2 values (expected 3" in log
    assert "rejected command with non-finite values" in log
    assert sim.poll() is None
