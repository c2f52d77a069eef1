"""/ft_sensor/wrench is the force of the end-effector on the wall, f = K_e * penetration * n,
expressed in `wrench_frame`: rotated back to the base frame it is the same vector.

The wall is put at x = 0.1 m, 0.1 m in front of the start point x0 = (0.2, 0): the very
first (tick 0) wrench, published before any command, is then 200 kN/m * 0.1 m = 20 kN
along +x in the base frame.
"""

import numpy as np
import pytest
from conftest import wait_until
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from sensor_msgs.msg import JointState

from ddarm_idic.core.kinematics import frame_rotation
from ddarm_idic.core.model import load_arm_model

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE)


@pytest.mark.parametrize("frame", ["ee_link", "base_link", "link2"])
def test_wrench_is_the_wall_force_in_the_requested_frame(frame, nodes, ros_env):
    sim = nodes.start("simulator", "-p", "wall_position:=0.1", "-p", f"wrench_frame:={frame}")
    wrenches, states = [], []
    with RosPeer(ros_env) as peer:
        peer.node.create_subscription(WrenchStamped, "/ft_sensor/wrench", wrenches.append, QOS)
        peer.node.create_subscription(JointState, "/joint_states", states.append, QOS)
        assert wait_until(lambda: wrenches and states, timeout=20.0), nodes.log_text(sim)
    w, s = wrenches[0], states[0]
    assert w.header.frame_id == frame and w.header.stamp == s.header.stamp
    arm = load_arm_model()
    rotation = frame_rotation(arm, np.array(s.position), arm.frame_id(frame))
    f_local = np.array([w.wrench.force.x, w.wrench.force.y, w.wrench.force.z])
    assert np.allclose(rotation @ f_local, [20000.0, 0.0, 0.0], rtol=0.0, atol=1e-6)
    assert (w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) == (0.0, 0.0, 0.0)
    if frame != "base_link":
        assert abs(f_local[1]) > 1.0  # really rotated, not just copied
