"""Lockstep tick rule (docs/interfaces.md 5) over DDS: one tick per control period of state time,
states in between ignored, a re-published tick state answered with the cached command only on its
third re-publication (the simulator then demonstrably lacks it), and a tick that waits for the
wrench of its own stamp (a non-zero one: the command is the core's with that force)."""

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.runtime.tick_rules import RESEND_AFTER

HALF_STEP_NS = 20_000


def test_ticks_follow_the_state_stamps(nodes, ros_env):
    ctl = nodes.start("idic_controller")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        first = arm.tick(0, Q0, DQ0, force=[0.0, 0.0, 0.0])
        np.testing.assert_allclose(first, hold_torque(core, Q0, DQ0), rtol=0, atol=1e-9)

        # integration steps between ticks: no command, whatever the state says
        for k in range(1, 6):
            arm.publish_wrench(k * 40_000, [0.0, 0.0, 0.0])
            arm.publish_state(k * 40_000, Q0 + 0.1, -DQ0)
        # the tick state re-published (the simulator waiting, every 0.1 s): the cached command,
        # not a recomputed one (the state differs on purpose), and not before the third
        # re-publication (a depth-1 reader may drop some: then later, never sooner)
        published = 0
        while len(arm.commands) < 2 and published < 30:
            arm.publish_state(0, Q0 + 0.2, DQ0)
            published += 1
            arm.spin_for(0.1)
        assert len(arm.commands) == 2 and published >= RESEND_AFTER, published
        assert arm.commands[1][1] == first
        assert len(arm.stamped) == 1  # a re-send is not a tick

        # one period minus half a step later is the next tick; with a wrench publisher the
        # tick waits for the wrench of its own stamp (published after the state here)
        count = len(arm.commands)
        stamp = PERIOD_NS - HALF_STEP_NS
        q1, dq1 = Q0 + np.array([0.02, -0.01, 0.03]), np.array([0.1, 0.2, -0.3])
        arm.publish_wrench(stamp - 40_000, [900.0, 900.0, 0.0])  # an older stamp: not this tick's
        arm.publish_state(stamp, q1, dq1)
        # still waiting for the wrench stamped like the state (no f = 0 fallback on wall time)
        assert arm.no_command_for(0.5)
        f = np.array([25.0, -10.0, 0.0])
        arm.publish_wrench(stamp, f, frame_id="base_link")
        assert arm.spin_until(lambda: len(arm.commands) > count, 5.0)
        hold = TaskReference(end_effector_position(core.arm, Q0), np.zeros(2), np.zeros(2))
        want = core.compute(q1, dq1, f[:2], hold, False).tau
        assert np.abs(want - hold_torque(expected_controller(), q1, dq1)).max() > 1.0  # f matters
        np.testing.assert_allclose(arm.commands[-1][1], want, rtol=0, atol=1e-9)
        assert arm.spin_until(lambda: arm.stamped and arm.stamped[-1][0] == stamp, 5.0)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
