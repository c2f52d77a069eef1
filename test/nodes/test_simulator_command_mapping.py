"""Commands are mapped by the simulator's `joints` parameter and clipped to the URDF limits;
JointState effort reports the applied torque in the JointState's own (URDF) joint order."""

from conftest import wait_until
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

TICK_NS = 4_000_000
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)
LIMITS = {"joint1": 200.0, "joint2": 100.0, "joint3": 40.0}  # config/ddarm2.urdf


def test_command_order_follows_joints_parameter_and_is_clipped(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "joints:=[joint3, joint1, joint2]")
    states = []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(JointState, "/joint_states", states.append, QOS)
        pub = peer.node.create_publisher(Float64MultiArray, "/effort_controller/commands", 10)
        assert wait_until(lambda: states, timeout=20.0), nodes.log_text(sim)
        assert peer.wait_for_match(pub)
        # data in [joint3, joint1, joint2] order; joint3 and joint1 beyond their limits
        pub.publish(Float64MultiArray(data=[-55.0, 250.0, 7.5]))
        stamp = lambda m: m.header.stamp.sec * 10**9 + m.header.stamp.nanosec  # noqa: E731
        assert wait_until(lambda: any(stamp(m) == TICK_NS for m in states), timeout=5.0)
        applied = [m for m in states if 0 < stamp(m) <= TICK_NS]
    names = list(applied[0].name)
    assert names == ["joint1", "joint2", "joint3"]
    expected = {"joint1": LIMITS["joint1"], "joint2": 7.5, "joint3": -LIMITS["joint3"]}
    for msg in applied:
        assert dict(zip(names, msg.effort)) == expected
