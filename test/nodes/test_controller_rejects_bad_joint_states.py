"""Malformed or non-finite JointStates are rejected with a logged reason and give no command;
the next valid state is controlled from normally.  (Extra joints are not a fault:
test_controller_extra_joints_ignored.py.)"""

import math

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, JOINTS, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque

NAN, INF = math.nan, math.inf

# (names, position, velocity, text expected in the log)
BAD_STATES = [
    (JOINTS, [Q0[0], NAN, Q0[2]], DQ0, "non-finite"),
    (JOINTS, Q0, [0.0, INF, 0.0], "non-finite"),
    (["joint1", "joint2"], Q0[:2], DQ0[:2], "missing joint"),
    (["joint1", "joint2", "joint2"], Q0, DQ0, "duplicated joint name"),
    (["joint1", "joint2", "gripper"], [*Q0[:2], 0.0], [*DQ0[:2], 0.0], "missing joint(s) ['joint3']"),
    (JOINTS, Q0[:2], DQ0, "2 positions for 3 names"),
    (JOINTS, Q0, [], "empty velocity"),
    (JOINTS, Q0, DQ0[:2], "2 velocities for 3 names"),
]


def test_bad_joint_states_are_rejected_and_never_become_torque(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        np.testing.assert_allclose(
            arm.tick(0, Q0, DQ0), hold_torque(core, Q0, DQ0), rtol=0, atol=1e-9
        )
        for k, (names, q, dq, why) in enumerate(BAD_STATES, start=1):
            arm.publish_state(k * PERIOD_NS, q, dq, names=names)
            assert arm.no_command_for(0.3), f"a command came from a bad state ({why})"
            assert wait_until(lambda: why in nodes.log_text(ctl), 5.0), f"no log line saying '{why}'"
        # the next valid state (the hold point is still the first state's end-effector position)
        q1, dq1 = Q0 + 0.05, -DQ0
        stamp = (len(BAD_STATES) + 1) * PERIOD_NS
        cmd = arm.tick(stamp, q1, dq1)
        np.testing.assert_allclose(cmd, hold_torque(core, q1, dq1), rtol=0, atol=1e-9)
        assert all(np.all(np.isfinite(c)) for _, c in arm.commands)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
