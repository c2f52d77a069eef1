"""model_source: robot_description: the controller takes the arm model from the URDF on the
robot_description topic (std_msgs/String, transient local, published before the controller
starts, as robot_state_publisher does).  A URDF with a longer last link gives the torque of that
model (computed here from a file with the same XML), not the package's."""

import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, controller_config
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import default_urdf_path, load_arm_model


def controller_for(urdf):
    cfg = controller_config()
    arm = load_arm_model(urdf, cfg["ee_frame"], cfg["task_axes"], cfg["gravity"])
    gains = ImpedanceGains(alpha=cfg["alpha"], Bd=np.array(cfg["Bd"]).reshape(2, 2),
                           Kd=np.array(cfg["Kd"]).reshape(2, 2), beta_N=cfg["beta_N"], kappa=cfg["kappa"])
    return IdicController(arm, gains, cfg["weighting"] or None, np.array(cfg["torque_limits"]),
                          law=cfg["controller_law"])


def test_model_from_the_robot_description_topic(nodes, ros_env, tmp_path):
    xml = default_urdf_path().read_text().replace('<origin xyz="0.20 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="ee_link"/>',
                                                   '<origin xyz="0.28 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="ee_link"/>')
    xml = xml.replace("<robot ", "<!-- a longer last link -->\n<robot ", 1)  # told apart by its length
    assert "0.28 0 0" in xml
    urdf = tmp_path / "longer.urdf"
    urdf.write_text(xml)
    arm = FakeArm(ros_env)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    description = arm.node.create_publisher(String, "robot_description", latched)
    description.publish(String(data=xml))
    ctl = nodes.start("idic_controller", "-p", "model_source:=robot_description", "-p", "use_force_feedback:=false")
    try:
        assert wait_until(lambda: "arm model from /robot_description" in nodes.log_text(ctl), 60.0), nodes.log_text(ctl)
        # this URDF, not another publisher's (a stray robot_state_publisher on the domain)
        assert f"arm model from /robot_description ({len(xml)} characters)" in nodes.log_text(ctl)
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        longer, package = controller_for(urdf), controller_for(None)
        zero = np.zeros(2)
        q1, dq1 = Q0 + np.array([0.05, -0.04, 0.03]), np.array([0.2, -0.3, 0.1])
        results = []
        for core in (longer, package):
            hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
            results.append([core.compute(Q0, DQ0, zero, hold, False).tau, core.compute(q1, dq1, zero, hold, False).tau])
        assert np.abs(results[0][1] - results[1][1]).max() > 0.5  # the two models differ here
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), results[0][0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(arm.tick(PERIOD_NS, q1, dq1), results[0][1], rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
