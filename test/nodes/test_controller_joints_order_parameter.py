"""The controller's `joints` parameter orders the command data: with joints [joint3, joint1,
joint2] the command is the core's torque permuted that way (what a JointGroupEffortController
configured with that joint list expects); the JointState is still matched by name."""

import numpy as np

from test_controller_harness import DQ0, JOINTS, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque

ORDER = [2, 0, 1]  # joints[i] = JOINTS[ORDER[i]]


def test_command_data_follow_the_joints_parameter(nodes, ros_env):
    joints = [JOINTS[i] for i in ORDER]
    ctl = nodes.start("idic_controller", "-p", f"joints:={joints}", "-p", "use_force_feedback:=false",
                      "-p", "torque_limits:=[40.0, 200.0, 100.0]")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        tau = hold_torque(core, Q0, DQ0)  # model (URDF) order
        assert len(set(np.round(tau, 6))) == 3  # distinct values: a permutation shows
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), tau[ORDER], rtol=0, atol=1e-9)
        # the JointState in yet another order: matched by name, the command order unchanged
        perm = [1, 2, 0]
        cmd = arm.tick(PERIOD_NS, Q0[perm], DQ0[perm], names=[JOINTS[i] for i in perm])
        np.testing.assert_allclose(cmd, hold_torque(core, Q0, DQ0)[ORDER], rtol=0, atol=1e-9)
        assert arm.spin_until(lambda: arm.stamped and arm.stamped[-1][1] == cmd, 5.0)  # /idic/command too
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
