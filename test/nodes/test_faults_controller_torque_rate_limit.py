"""torque_rate_limit (N m/s, 0 = off): each joint's command moves toward the computed torque by at
most limit * control period per tick, from zero at start, on a torque step and on a gain change
at runtime; it reaches the core's torque when that stays put; the limit can be changed and
switched off at runtime; fuzzed values are rejected (test_faults_controller_parameter_fuzz.py)."""

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position

Q1 = Q0 + np.array([0.15, -0.1, 0.1])  # away from the hold point: a large torque
DQ1 = np.array([0.1, -0.1, 0.2])
RATE = 100.0  # N m/s
STEP = RATE * PERIOD_NS * 1e-9  # 0.4 N m per 250 Hz tick


def test_commands_move_at_most_the_rate_limit_per_tick(nodes, ros_env):
    # gain_ramp_time 0: the Kd change below is a step, which the rate limit alone ramps
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false",
                      "-p", f"torque_rate_limit:={RATE}", "-p", "gain_ramp_time:=0.0")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)
        # the hold point is captured at Q0; the arm moves there (DQ0): the core's first torque
        # is the damping of that motion, well above one step, so the first command shows the ramp
        # starting from zero
        first = core.compute(Q0, DQ0, zero, hold, False).tau
        assert np.abs(first).max() > 3 * STEP
        cmd0 = np.array(arm.tick(0, Q0, DQ0))
        np.testing.assert_allclose(cmd0, np.clip(first, -STEP, STEP), rtol=0, atol=1e-9)
        # at Q1 the core wants a big torque
        target = core.compute(Q1, DQ1, zero, hold, False).tau
        assert np.abs(target).max() > 10 * STEP
        k, sent = 1, [cmd0]
        while k < 200:
            sent.append(np.array(arm.tick(k * PERIOD_NS, Q1, DQ1)))
            k += 1
            if np.allclose(sent[-1], target, atol=1e-9):
                break
        steps = np.abs(np.diff(sent, axis=0))
        assert (steps <= STEP + 1e-9).all(), steps.max()
        assert np.isclose(steps.max(), STEP)  # it really was limiting
        np.testing.assert_allclose(sent[-1], target, rtol=0, atol=1e-9)  # and then reached it

        # a much stiffer Kd at runtime: the core's torque jumps, the command ramps
        assert arm.set_parameters(Kd=[20000.0, 20000.0]) == [(True, "")]
        core.gains.Kd = np.diag([20000.0, 20000.0])
        stiff = core.compute(Q1, DQ1, zero, hold, False).tau
        assert np.abs(stiff - target).max() > 10 * STEP
        cmd = np.array(arm.tick(k * PERIOD_NS, Q1, DQ1))
        k += 1
        assert np.abs(cmd - sent[-1]).max() <= STEP + 1e-9
        np.testing.assert_allclose(cmd, sent[-1] + np.clip(stiff - sent[-1], -STEP, STEP), rtol=0, atol=1e-9)

        # switched off at runtime: the next command is the core's torque at once
        assert arm.set_parameters(torque_rate_limit=0.0) == [(True, "")]
        np.testing.assert_allclose(arm.tick(k * PERIOD_NS, Q1, DQ1), stiff, rtol=0, atol=1e-9)
        limits = np.array([200.0, 100.0, 40.0])
        assert all(np.isfinite(c).all() and (np.abs(c) <= limits + 1e-9).all() for _, c in arm.commands)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
