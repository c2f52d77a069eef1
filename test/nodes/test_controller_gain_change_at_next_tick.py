"""A gain set through the parameter services changes the torque at the next tick; bad values
are rejected with a reason and the old value stays in force."""

import math

import numpy as np

from test_controller_harness import PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position

Q1 = Q0 + np.array([0.15, -0.1, 0.1])  # moved away from the hold point: e != 0
DQ1 = np.array([0.1, -0.1, 0.2])


def test_set_parameters_applies_good_gains_and_rejects_bad_ones(nodes, ros_env):
    # gain_ramp_time 0: the step at the next tick (ramped: test_controller_gain_ramp_kd_step.py)
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false",
                      "-p", "gain_ramp_time:=0.0")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        hold = end_effector_position(core.arm, Q0)
        hold_ref = TaskReference(hold, zero, zero)

        np.testing.assert_allclose(
            arm.tick(0, Q0, np.zeros(3)), core.compute(Q0, np.zeros(3), zero, hold_ref, False).tau,
            rtol=0, atol=1e-9,
        )
        before = core.compute(Q1, DQ1, zero, hold_ref, False).tau
        np.testing.assert_allclose(arm.tick(PERIOD_NS, Q1, DQ1), before, rtol=0, atol=1e-9)

        # a stiffer Kd (given as the diagonal) and a different Bd (full matrix)
        assert arm.set_parameters(Kd=[2000.0, 1500.0], Bd=[80.0, 5.0, 5.0, 70.0]) == [(True, ""), (True, "")]
        core.gains.Kd = np.diag([2000.0, 1500.0])
        core.gains.Bd = np.array([[80.0, 5.0], [5.0, 70.0]])
        after = core.compute(Q1, DQ1, zero, hold_ref, False).tau
        assert np.abs(after - before).max() > 0.5
        np.testing.assert_allclose(arm.tick(2 * PERIOD_NS, Q1, DQ1), after, rtol=0, atol=1e-9)

        bad = {
            "alpha": [1.5, 0.0, -0.2, math.nan],
            "Kd": [[1.0, 2.0, 3.0], [900.0, math.nan, 0.0, 900.0], [100.0, 0.0, 0.0, -5.0],
                   [100.0, 50.0, 0.0, 100.0]],
            "Bd": [[-60.0, 60.0], [math.inf, math.inf]],
            "beta_N": [0.0, -1.0, math.inf],
            "kappa": [-1.0, math.nan],
            "weighting": ["diagonal"],
            "torque_limits": [[200.0, 100.0], [300.0, 100.0, 40.0], [200.0, 0.0, 40.0]],
            "stale_timeout_min": [0.0, math.nan],
            "stale_periods": [0, -3],
            "command_delay": [-0.001, 0.5],
            "safe_command": ["brake"],
            "hold_damping": [[1.0, 2.0], [1.0, -1.0, 0.0]],
            "join_max_speed": [0.0, -1.0],
            "join_max_acceleration": [0.0, math.inf],
            "ft_sign": ["up"],
            "ft_bias": [[0.0] * 5, [0.0] * 5 + [math.nan]],
            "mode": ["timer"],  # read-only
            "input_reliability": ["reliable"],  # read-only
            "base_frame": ["link1"],  # read-only
        }
        for name, values in bad.items():
            for value in values:
                (ok, reason), = arm.set_parameters(**{name: value})
                assert not ok, f"{name}={value} was accepted"
                assert reason, f"{name}={value} rejected without a reason"
        # a wrong type is refused by rclpy's type check
        (ok, reason), = arm.set_parameters(alpha="strong")
        assert not ok and "type" in reason.lower()

        values = arm.get_parameters("alpha", "Kd", "Bd", "beta_N", "kappa", "weighting", "torque_limits")
        assert values[0] == 0.8
        assert list(values[1]) == [2000.0, 1500.0]
        assert list(values[2]) == [80.0, 5.0, 5.0, 70.0]
        assert values[3:5] == [20.0, 100.0]
        assert values[5] == ""  # weighting (deprecated): the metric of controller_law
        assert list(values[6]) == [200.0, 100.0, 40.0]
        # and the torque is still the one of the accepted gains
        np.testing.assert_allclose(arm.tick(3 * PERIOD_NS, Q1, DQ1), after, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
