"""A callback outside the ticks that raises inside the node (lockstep, a fake arm playing the
simulator): a stand-in ``sitecustomize`` on the controller's PYTHONPATH (test-only: production
code has no hook) makes ``~/target_pose``'s callback raise an AttributeError for a planted
target. Before the guard, the exception ended the node (and a driver kept the last command).
Now: the status says stopped by callback_error naming on_pose, one error line has the
traceback, the next ticks' commands are the safe command (hold: g(q) - D q', computed here from
Pinocchio), the process lives on; ~/resume computes commands again; the controller still stops
cleanly (exit 0)."""

from test_controller_harness import (DQ0, Q0, FakeArm, assert_latched_callback_error,
                                     assert_resume_computes_again, pose_sender,
                                     start_planted_hold_controller, ticks_then_stream)

PLANTED_X = 0.123  # the target whose callback raises
BUG = "planted: 'NoneType' object has no attribute 'frame_id'"
STAND_IN = f"""# test stand-in (test_controller_callback_error_safe_command_node_survives.py)
from ddarm_idic.ros import target_inputs

_on_pose = target_inputs.TargetInputs.on_pose


def on_pose(self, msg):
    if msg.pose.position.x == {PLANTED_X!r}:
        raise AttributeError({BUG!r})
    return _on_pose(self, msg)


target_inputs.TargetInputs.on_pose = on_pose
"""


def test_a_callback_that_raises_stops_with_the_safe_command_and_the_node_lives_on(
        nodes, ros_env, tmp_path):
    ctl = start_planted_hold_controller(nodes, ros_env, tmp_path, STAND_IN)
    arm = FakeArm(ros_env)
    target = pose_sender(arm)

    try:
        arm.wait_for_controller()
        state = [(Q0 + 0.01 * k, DQ0 * (1.0 - 0.1 * k)) for k in range(8)]
        ticks_then_stream(arm, target, state)  # the stream drives from tick 2
        target(PLANTED_X, 0.1)  # its callback raises
        assert_latched_callback_error(nodes, ctl, arm, state,
                                      f"on_pose: AttributeError: {BUG}")
        assert "the safe command (hold) from the next tick until ~/resume" in nodes.log_text(ctl)
        assert_resume_computes_again(ctl, arm, state)  # computed again, from where the arm is
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0, nodes.log_text(ctl)
