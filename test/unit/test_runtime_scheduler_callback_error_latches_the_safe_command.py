"""runtime.scheduler.callback_failed, in each mode: a callback outside the ticks that raised (the
watchdog, an input: what the node's guard hands over) is a latched stop like a tick's:
``stopped_by callback_error`` naming the callback, the safe command from the next tick on (hold:
g(q) - D q', from Pinocchio here), one error line with the traceback (a repeat while stopped: a
line without it), the inputs dropped; ~/resume computes commands again.  A shutdown is never
caught."""

import numpy as np
import pytest
from rclpy.executors import ExternalShutdownException

from scheduler_port import PERIOD_NS, make
from tick_error_cases import DAMPING, hold, state_at, tick, tracebacks

BUG = "planted: 'NoneType' object has no attribute 'header'"


def raised(text):
    try:
        raise AttributeError(text)
    except AttributeError as exc:  # with its traceback, as the node's guard gets it
        return exc


@pytest.mark.parametrize("mode", ["lockstep", "realtime", "timer"])
def test_a_callback_that_raises_stops_with_the_safe_command(mode):
    scheduler, port, logger, _ = make(mode, safe_command="hold", hold_damping=DAMPING.tolist(),
                                      latency_compensation=False)
    arm = scheduler.rt.arm
    for k in range(3):
        command = tick(scheduler, port, mode, k)
        assert np.abs(command - hold(arm, *state_at(k))).max() > 1.0  # computed

    scheduler.callback_failed("on_watchdog", raised(BUG))
    level, message, values = port.statuses[-1]
    assert (values["envelope"], values["stopped_by"]) == ("stopped", "callback_error")
    assert values["stopped_at_ns"] == str(2 * PERIOD_NS) and level == "error"  # the last tick
    assert message.startswith(
        f"stopped by callback_error at 0.008000 s: on_watchdog: AttributeError: {BUG}")
    [line] = tracebacks(logger)
    assert "commanding the safe command (hold) from the next tick until ~/resume" in line
    assert f"AttributeError: {BUG}" in line.splitlines()[-1]

    for k in (3, 4):  # the safe command from the next tick, latched
        command = tick(scheduler, port, mode, k)
        np.testing.assert_allclose(command, hold(arm, *state_at(k)), rtol=0, atol=1e-9)
    scheduler.callback_failed("on_pose", raised(BUG))  # again while stopped: no second trace
    assert len(tracebacks(logger)) == 1
    assert any("the on_pose callback raised AttributeError" in t for _, t in logger.lines)
    assert port.statuses[-1][2]["stopped_by"] == "callback_error"

    resumed, answer = scheduler.resume_request()
    assert resumed and "was: stopped by callback_error" in answer
    for k in (5, 6):
        command = tick(scheduler, port, mode, k)
        assert np.abs(command - hold(arm, *state_at(k))).max() > 1.0  # computed again


def test_a_shutdown_in_a_callback_is_not_caught():
    scheduler, port, _, _ = make("realtime")
    tick(scheduler, port, "realtime", 0)
    with pytest.raises(ExternalShutdownException):
        scheduler.callback_failed("on_watchdog", ExternalShutdownException())
    assert scheduler.rt.latch.trip is None
