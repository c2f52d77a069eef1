"""Lockstep with ``wait_for_reference``: no tick before a valid reference has arrived, whatever the
wall time; the state that waited is computed when the reference arrives (no new state needed), with
the reference, not the hold.  bringup sets it, so a run does not depend on whether discovery
delivers the simulator's first state or the trajectory's reference first."""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, NO_JOIN, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def test_first_tick_waits_for_the_reference(nodes, ros_env):
    # no joining: the reference taken shows in the first torque as is
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false", "-p", "wait_for_reference:=true",
                      *NO_JOIN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller()
        assert arm.wait_for_status(lambda s: s["holding_for_reference"] == "true", 30.0)
        core = expected_controller()
        arm.publish_state(0, Q0, DQ0)  # once: the controller keeps it
        # the controller's own report that the tick waits (after 2 s of wall time): still no command
        assert wait_until(lambda: "for /idic/reference (wait_for_reference)" in nodes.log_text(ctl), 30.0), \
            nodes.log_text(ctl)
        arm.spin_for(0.1)  # take what reached us (a command of a tick at the state came seconds ago)
        assert arm.commands == []

        # a point 2 cm from the arm: the reference's torque is not the hold's
        target = end_effector_position(core.arm, Q0) + np.array([0.02, -0.01])
        zero = np.zeros(2)
        arm.publish_reference(0, [0.0, 1.0], [target, target], [zero, zero], [zero, zero])
        assert arm.spin_until(lambda: len(arm.commands) == 1 and len(arm.stamped) == 1, 15.0), nodes.log_text(ctl)
        want = core.compute(Q0, DQ0, zero, TaskReference(target, zero, zero), True).tau
        assert np.abs(want - hold_torque(core, Q0, DQ0)).max() > 1.0
        np.testing.assert_allclose(arm.commands[0][1], want, rtol=0, atol=1e-9)
        assert arm.stamped[0][0] == 0  # the tick of the state that waited

        # then ticks as usual, on the reference
        want = core.compute(Q0, DQ0, zero, TaskReference(target, zero, zero), True).tau
        np.testing.assert_allclose(arm.tick(PERIOD_NS, Q0, DQ0), want, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
