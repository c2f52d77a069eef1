"""Lockstep: the command for a tick state is the core IdicController's torque for that state.

The test plays the simulator; the expected torques come from the core controller
run in the test process on the same states (for a tick the node's job is plumbing:
names to indices, the wrench, the reference at the stamp, the hold point).
"""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, NO_JOIN, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.trajectory import CirclePath


def test_tick_commands_equal_the_core_torques(nodes, ros_env):
    # no joining: the arm is put anywhere on the path (joining has tests of its own)
    ctl = nodes.start("idic_controller", *NO_JOIN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)

        # tick 0, no reference yet: hold x(q) of the first state, null motion only damped
        f0 = np.array([3.0, -2.0, 0.0])  # base_link frame: used as is
        cmd0 = arm.tick(0, Q0, DQ0, force=f0, frame_id="base_link")
        hold = end_effector_position(core.arm, Q0)
        want0 = core.compute(Q0, DQ0, f0[:2], TaskReference(hold, zero, zero), secondary_task=False)
        assert np.abs(want0.tau).max() > 0.1 and np.all(np.abs(want0.tau) < core.torque_limits)
        np.testing.assert_allclose(cmd0, want0.tau, rtol=0, atol=1e-9)

        # the circle as the trajectory node sends it: 250 Hz points, start time 0.5 s
        path = CirclePath()
        times = np.arange(0.0, path.duration + 1e-9, 1.0 / 250.0)
        samples = [path.sample(t) for t in times]
        start_ns = 500_000_000
        arm.publish_reference(start_ns, times, *([s[j] for s in samples] for j in range(3)))
        assert wait_until(lambda: "reference: 1501 points" in nodes.log_text(ctl), 10.0)

        # tick at 1.5 s (1.0 s into the path), moving arm, force again
        stamp = 375 * PERIOD_NS
        q1, dq1 = Q0 + np.array([0.02, -0.03, 0.01]), np.array([-0.4, 0.6, 0.2])
        cmd1 = arm.tick(stamp, q1, dq1, force=f0, frame_id="base_link")
        x_d, dx_d, ddx_d = path.sample((stamp - start_ns) * 1e-9)
        want1 = core.compute(q1, dq1, f0[:2], TaskReference(x_d, dx_d, ddx_d), secondary_task=True)
        assert np.abs(want1.tau - want0.tau).max() > 0.1  # the reference made a difference
        # the interpolated reference differs from the closed form by ~1e-9 m/s^2
        np.testing.assert_allclose(cmd1, want1.tau, rtol=0, atol=1e-6)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
