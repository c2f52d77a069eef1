"""The simulator carrying a payload (its own payload_mass, payload_com, payload_inertia): the
/ft_sensor/wrench is what a sensor between the arm and the tool reads, the contact force plus
the force that holds and accelerates the tool, m (a_c - g), in wrench_frame.  Gravity in the
arm's plane (-9.81 m/s^2 along y) and the wall 0.1 m in front of the start: the tick 0 wrench,
at rest, rotated back to the base frame is (20 kN, m g, 0).  A payload that is not a body
(negative mass, an indefinite inertia) stops the start with one clear line."""

import subprocess

import numpy as np
import pytest
from conftest import CONFIG, executable, wait_until
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState

from ddarm_idic.core.kinematics import frame_rotation
from ddarm_idic.core.model import load_arm_model

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE)


def test_wrench_carries_the_tool_weight(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "wall_position:=0.1", "-p", "wrench_frame:=link3",
                      "-p", "gravity:=[0.0, -9.81, 0.0]", "-p", "payload_mass:=1.5",
                      "-p", "payload_com:=[0.05, 0.0, 0.0]",
                      "-p", "payload_inertia:=[0.001, 0.002, 0.002, 0.0, 0.0, 0.0]")
    wrenches, states = [], []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(WrenchStamped, "/ft_sensor/wrench", wrenches.append, QOS)
        peer.node.create_subscription(JointState, "/joint_states", states.append, QOS)
        assert wait_until(lambda: wrenches and states, timeout=20.0), nodes.log_text(sim)
    w, s = wrenches[0], states[0]
    assert w.header.stamp == s.header.stamp and w.header.frame_id == "link3"
    arm = load_arm_model()
    rotation = frame_rotation(arm, np.array(s.position), arm.frame_id("link3"))
    f_local = np.array([w.wrench.force.x, w.wrench.force.y, w.wrench.force.z])
    np.testing.assert_allclose(rotation @ f_local, [20000.0, 1.5 * 9.81, 0.0], rtol=0.0, atol=1e-6)


@pytest.mark.parametrize("args, expected", [
    (["-p", "payload_mass:=-1.0"], "payload_mass"),
    (["-p", "payload_mass:=1.0", "-p", "payload_inertia:=[0.01, 0.01, 0.05, 0.0, 0.0, 0.0]"],
     "triangle"),
])
def test_a_payload_that_is_no_body_stops_the_start(args, expected, ros_env):
    proc = subprocess.run(
        [executable("simulator"), "--ros-args", "--params-file", str(CONFIG), *args],
        env=ros_env, capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode != 0
    errors = [line for line in proc.stderr.splitlines() if line.startswith("simulator: error:")]
    assert len(errors) == 1 and expected in errors[0], proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
