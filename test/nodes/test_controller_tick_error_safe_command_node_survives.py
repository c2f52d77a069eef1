"""A tick that raises inside the node (lockstep, a fake arm playing the simulator): a stand-in
``sitecustomize`` on the controller's PYTHONPATH (test-only: production code has no hook) makes
the target stream's sample raise an AttributeError at two planted tick stamps, as the soak
bench's wall-clock stamp bug did.  At the first, the tick's answer is the safe command (hold:
g(q) - D q', computed here from Pinocchio), the status says stopped by tick_error with the
exception, one error line has the traceback, the next tick is still the safe command (latched)
and the process lives on; ~/resume computes commands again; the same error with a new target
latches again; the controller still stops cleanly (exit 0)."""

import numpy as np

from test_controller_harness import (DQ0, PERIOD_NS, Q0, FakeArm, call_trigger, hold_command,
                                     pose_sender, start_planted_hold_controller,
                                     ticks_then_stream)

FIRST, SECOND = 3 * PERIOD_NS, 8 * PERIOD_NS  # the planted stamps
BUG = "planted: 'float' object has no attribute 'is_integer'"
STAND_IN = f"""# test stand-in (test_controller_tick_error_safe_command_node_survives.py)
from ddarm_idic.runtime import target_stream

_sample = target_stream.TargetStream.sample


def sample(self, t_ns, *args, **kwargs):
    if int(t_ns) in ({FIRST}, {SECOND}):
        raise AttributeError({BUG!r})
    return _sample(self, t_ns, *args, **kwargs)


target_stream.TargetStream.sample = sample
"""


def test_a_tick_that_raises_gets_the_safe_command_and_the_node_lives_on(nodes, ros_env, tmp_path):
    ctl = start_planted_hold_controller(nodes, ros_env, tmp_path, STAND_IN)
    arm = FakeArm(ros_env)
    target = pose_sender(arm)

    try:
        arm.wait_for_controller()
        state = [(Q0 + 0.01 * k, DQ0 * (1.0 - 0.1 * k)) for k in range(12)]
        ticks_then_stream(arm, target, state)  # the stream drives from tick 2
        cmd = arm.tick(FIRST, *state[3])  # it raises
        np.testing.assert_allclose(cmd, hold_command(*state[3]), rtol=0, atol=1e-9)
        assert arm.wait_for_status(lambda s: s.get("envelope") == "stopped")
        status = arm.status()
        assert status["stopped_by"] == "tick_error", status
        assert status["stopped_at_ns"] == str(FIRST) and status["source"] == "reference", status
        cmd = arm.tick(4 * PERIOD_NS, *state[4])  # latched
        np.testing.assert_allclose(cmd, hold_command(*state[4]), rtol=0, atol=1e-9)
        assert ctl.poll() is None, nodes.log_text(ctl)
        log = nodes.log_text(ctl)
        assert log.count("Traceback") == 1, log
        assert "stopped by tick_error at 0.012000 s: AttributeError: " + BUG in log, log
        assert "commanding the safe command (hold) until ~/resume" in log, log

        answer = call_trigger(arm, "resume")
        assert answer.success and "was: stopped by tick_error" in answer.message, answer.message
        assert arm.wait_for_status(lambda s: s.get("envelope") == "running")
        for k in (5, 6):  # computed again, from where the arm is
            cmd = arm.tick(k * PERIOD_NS, *state[k])
            assert np.abs(np.array(cmd) - hold_command(*state[k])).max() > 0.5, cmd
        target(0.3, 0.1)
        arm.tick(7 * PERIOD_NS, *state[7])
        cmd = arm.tick(SECOND, *state[8])  # the same error again: latched again
        np.testing.assert_allclose(cmd, hold_command(*state[8]), rtol=0, atol=1e-9)
        assert arm.wait_for_status(lambda s: s.get("stopped_at_ns") == str(SECOND))
        assert arm.status()["stopped_by"] == "tick_error"
        assert ctl.poll() is None and nodes.log_text(ctl).count("Traceback") == 2
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0, nodes.log_text(ctl)
