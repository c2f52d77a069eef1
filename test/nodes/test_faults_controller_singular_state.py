"""A state exactly at the kinematic singularity (the arm stretched straight, q = 0: J has rank 1,
as a real arm started straight out would report) must not stop the controller: that tick commands
zero torque (finite, within the limits) with an error line saying why, and the next regular state
is controlled normally."""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def test_singular_state_gives_zero_torque_and_the_node_survives(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        straight = np.zeros(3)
        cmd = arm.tick(0, straight, [0.1, -0.2, 0.3])
        assert cmd == [0.0, 0.0, 0.0]
        assert wait_until(lambda: "singular" in nodes.log_text(ctl), 5.0), nodes.log_text(ctl)
        assert ctl.poll() is None
        # the hold point is the first state's end-effector position (0.9, 0) at full stretch;
        # the next, bent state is controlled exactly as the core computes
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, straight), zero, zero)
        cmd = arm.tick(PERIOD_NS, Q0, DQ0)
        np.testing.assert_allclose(cmd, core.compute(Q0, DQ0, zero, hold, False).tau, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
