"""Joint states are matched by name: reordering the joints in JointState changes no torque."""

import numpy as np

from test_controller_harness import DQ0, JOINTS, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def test_reordered_joint_states_give_the_same_torques(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = end_effector_position(core.arm, Q0)
        want = core.compute(Q0, DQ0, zero, TaskReference(hold, zero, zero), secondary_task=False).tau

        commands = [arm.tick(0, Q0, DQ0)]
        for k, perm in enumerate(([2, 0, 1], [1, 2, 0], [0, 1, 2]), start=1):
            names = [JOINTS[i] for i in perm]
            commands.append(arm.tick(k * PERIOD_NS, Q0[perm], DQ0[perm], names=names))
        # the same state every tick (the hold point and the null basis do not move), so the
        # command, always in the `joints` order, is the same whatever the message order
        for cmd in commands:
            np.testing.assert_allclose(cmd, want, rtol=0, atol=1e-9)

        # what a controller that took the message positions in order would have computed
        perm = [2, 0, 1]
        by_position = core.compute(Q0[perm], DQ0[perm], zero, TaskReference(hold, zero, zero), False).tau
        assert np.abs(by_position - want).max() > 0.1
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
