"""runtime.scheduler, a tick that raises (an AttributeError planted in the control loop), in each
mode: that tick's command is the safe command at its state (hold: g(q) - D q', from Pinocchio's
gravity here, not the node's code), and so is every later tick's, also once the bug is gone
(latched); the status says stopped by tick_error at that tick, level error, with the exception's
type and message; one error line has the traceback (a repeat while stopped: no second one);
~/resume computes commands again, and the same error after it latches again.  Lockstep: a
re-publication of the failed tick is answered with the cached safe command."""

import numpy as np
import pytest

from scheduler_port import PERIOD_NS, make
from tick_error_cases import DAMPING, hold, state_at, tick, tracebacks

BUG = "planted: 'NoneType' object has no attribute 'position'"


class Planted:
    """The control loop's tick, raising while ``broken``."""

    def __init__(self, tick):
        self.tick, self.broken, self.calls = tick, False, 0

    def __call__(self, *args, **kwargs):
        self.calls += 1
        if self.broken:
            raise AttributeError(BUG)
        return self.tick(*args, **kwargs)


@pytest.mark.parametrize("mode", ["lockstep", "realtime", "timer"])
def test_a_tick_that_raises_gets_the_safe_command_latched(mode):
    scheduler, port, logger, _ = make(mode, safe_command="hold", hold_damping=DAMPING.tolist(),
                                      latency_compensation=False)
    arm = scheduler.rt.arm
    planted = Planted(scheduler.rt.loop.tick)
    scheduler.rt.loop.tick = planted
    for k in range(3):
        command = tick(scheduler, port, mode, k)
        assert np.abs(command - hold(arm, *state_at(k))).max() > 1.0  # computed
    assert port.statuses == [] or port.statuses[-1][2]["envelope"] == "running"

    planted.broken = True
    command = tick(scheduler, port, mode, 3)
    np.testing.assert_allclose(command, hold(arm, *state_at(3)), rtol=0, atol=1e-9)
    level, message, values = port.statuses[-1]
    assert (values["envelope"], values["stopped_by"]) == ("stopped", "tick_error")
    assert values["stopped_at_ns"] == str(3 * PERIOD_NS) and level == "error"
    assert message.startswith(f"stopped by tick_error at 0.012000 s: AttributeError: {BUG}")
    assert values["source"] == "reference" and values["reference"] == "none"  # dropped
    [line] = tracebacks(logger)
    assert line.startswith("stopped by tick_error at 0.012000 s: AttributeError")
    assert "commanding the safe command (hold) until ~/resume" in line
    assert f"AttributeError: {BUG}" in line.splitlines()[-1]  # the traceback's last line
    if mode == "lockstep":  # the simulator re-publishes the tick: the same answer
        again = port.state(3 * PERIOD_NS, *state_at(3))
        for _ in range(3):
            scheduler.on_state(again)
        np.testing.assert_allclose(port.resent[-1], command, rtol=0, atol=0)

    for k in (4, 5):  # the bug again, while stopped
        command = tick(scheduler, port, mode, k)
        np.testing.assert_allclose(command, hold(arm, *state_at(k)), rtol=0, atol=1e-9)
    planted.broken = False
    command = tick(scheduler, port, mode, 6)  # the bug gone: still stopped (latched)
    np.testing.assert_allclose(command, hold(arm, *state_at(6)), rtol=0, atol=1e-9)
    assert len(tracebacks(logger)) == 1
    assert any("the tick at 0.016000 s raised AttributeError" in t for _, t in logger.lines)
    assert port.statuses[-1][2]["stopped_at_ns"] == str(3 * PERIOD_NS)

    resumed, answer = scheduler.resume_request()
    assert resumed and "was: stopped by tick_error at 0.012000 s" in answer
    assert port.statuses[-1][2]["envelope"] == "running" and port.statuses[-1][0] == "ok"
    calls = planted.calls
    for k in (7, 8):
        command = tick(scheduler, port, mode, k)
        assert np.all(np.isfinite(command))
        assert np.abs(command - hold(arm, *state_at(k))).max() > 1.0  # computed again
    assert planted.calls == calls + 2

    planted.broken = True  # the error repeats after the resume: latched again
    command = tick(scheduler, port, mode, 9)
    np.testing.assert_allclose(command, hold(arm, *state_at(9)), rtol=0, atol=1e-9)
    level, message, values = port.statuses[-1]
    assert values["stopped_by"] == "tick_error" and values["stopped_at_ns"] == str(9 * PERIOD_NS)
    assert level == "error" and len(tracebacks(logger)) == 2
