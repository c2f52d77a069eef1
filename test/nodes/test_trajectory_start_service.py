"""/trajectory/start restamps the path at now + start_delay on the node's (sim) clock;
before any /clock it refuses, because "now" would be 0 rather than the simulator's time."""

from conftest import wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def test_start_service_restamps_the_reference(nodes, ros_env):
    traj = nodes.start("trajectory", "-p", "start_delay:=0.25")
    with RosPeer(ros_env) as peer:
        received = []
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", received.append, LATCHED)
        # the node up first (its service is created before this line): then a call that gets
        # no answer (a response sent before DDS matched the client's reader is lost) is asked
        # again; this refusal changes nothing, so asking twice is harmless
        assert wait_until(lambda: "waiting for /clock" in nodes.log_text(traj), timeout=60.0), \
            nodes.log_text(traj)
        response = wait_until(
            lambda: peer.call(Trigger, "/trajectory/start", Trigger.Request()), timeout=30.0)
        assert response and not response.success, (response, nodes.log_text(traj))
        assert "no /clock" in response.message

        clock = peer.node.create_publisher(Clock, "/clock", 10)
        assert peer.wait_for_subscriber("/clock")
        msg = Clock()
        msg.clock.sec = 3

        def published():
            clock.publish(msg)  # re-sent: a first message can be lost while endpoints match
            return received

        assert wait_until(published, timeout=10.0, interval=0.2), nodes.log_text(traj)
        assert stamp(received[-1]) == 3_250_000_000

        msg.clock.sec, msg.clock.nanosec = 20, 100_000_000

        # the node's clock follows /clock: once it has 20.1 s, the restart is at 20.35 s
        def restarted():
            clock.publish(msg)
            r = peer.call(Trigger, "/trajectory/start", Trigger.Request())
            return r if r is not None and r.success and "20.35" in r.message else None
        response = wait_until(restarted, timeout=10.0)
        assert response, nodes.log_text(traj)
        assert wait_until(lambda: stamp(received[-1]) == 20_350_000_000, timeout=10.0)
    assert len(received[-1].points) == 1501  # same path, new start time
