"""A service callback that raises inside the node (lockstep, a fake arm playing the simulator):
a stand-in ``sitecustomize`` on the controller's PYTHONPATH (test-only) makes the wrench
intake's ``bias_from_recent`` raise, so ``~/zero_ft_sensor``'s callback fails. Before the guard
covered the services, the exception ended the node's spin (the driver kept the last command)
and the caller got no answer. Now: the call is answered (success false, the error named), the
status says stopped by callback_error naming on_zero_ft_sensor, the next ticks' commands are the
safe command (hold: g(q) - D q', computed here from Pinocchio), ~/resume answers and computes
commands again, the controller stops cleanly (exit 0)."""

from test_controller_harness import (DQ0, PERIOD_NS, Q0, FakeArm, assert_latched_callback_error,
                                     assert_resume_computes_again, call_trigger,
                                     start_planted_hold_controller)

BUG = "planted: the recent wrenches are gone"
STAND_IN = f"""# test stand-in (test_controller_service_error_answers_and_stops.py)
from ddarm_idic.runtime import wrench_intake


def bias_from_recent(self):
    raise RuntimeError({BUG!r})


wrench_intake.WrenchIntake.bias_from_recent = bias_from_recent
"""


def test_a_service_that_raises_answers_false_and_latches_the_safe_command(
        nodes, ros_env, tmp_path):
    ctl = start_planted_hold_controller(nodes, ros_env, tmp_path, STAND_IN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller()
        state = [(Q0 + 0.01 * k, DQ0 * (1.0 - 0.1 * k)) for k in range(8)]
        for k in range(3):
            arm.tick(k * PERIOD_NS, *state[k])
        answer = call_trigger(arm, "zero_ft_sensor")
        assert not answer.success, answer
        assert f"failed: RuntimeError: {BUG}; stopped by callback_error" in answer.message, answer
        assert_latched_callback_error(nodes, ctl, arm, state,
                                      f"on_zero_ft_sensor: RuntimeError: {BUG}")
        assert_resume_computes_again(ctl, arm, state)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0, nodes.log_text(ctl)
