"""The trajectory node restarted mid-run: the controller picks up the new node's transient-local
reference (late-joining writer, same topic) and keeps commanding finite torques."""

import signal

import numpy as np
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

LIMITS = np.array([200.0, 100.0, 40.0])


def test_controller_takes_the_reference_of_a_restarted_trajectory_node(nodes, ros_env):
    sim = nodes.start("simulator")
    traj = nodes.start("trajectory", log_name="trajectory_1")
    ctl = nodes.start("idic_controller")
    with RosPeer(ros_env) as peer:
        commands = []
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands", lambda m: commands.append(list(m.data)), 100)
        assert wait_until(lambda: "reference: 1501 points over 6.000 s" in nodes.log_text(ctl), 60.0), \
            nodes.log_text(ctl)
        assert wait_until(lambda: len(commands) > 50, timeout=60.0)
        nodes.stop(traj, sig=signal.SIGKILL)
        # a different path, so its arrival is unmistakable: 4 s, 1001 points
        traj2 = nodes.start("trajectory", "-p", "duration:=4.0", log_name="trajectory_2")
        assert wait_until(lambda: "reference: 1001 points over 4.000 s" in nodes.log_text(ctl), 60.0), \
            nodes.log_text(ctl) + nodes.log_text(traj2)
        count = len(commands)
        assert wait_until(lambda: len(commands) > count + 50, timeout=60.0)
    tau = np.array(commands)
    assert np.isfinite(tau).all() and (np.abs(tau) <= LIMITS + 1e-9).all()
    assert sim.poll() is None and ctl.poll() is None and traj2.poll() is None
    assert "rejected /idic/reference" not in nodes.log_text(ctl)
