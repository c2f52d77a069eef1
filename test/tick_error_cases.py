"""Helpers for the scheduler's latched-stop tests (tick_error, callback_error; no tests here):
the hold safe command written out from Pinocchio, the planted states, one tick in each mode."""

import numpy as np
import pinocchio as pin

from scheduler_port import DQ0, PERIOD_NS, Q0

DAMPING = np.array([10.0, 5.0, 1.0])


def hold(arm, q, dq):
    """The hold safe command, written out: gravity compensation and joint damping."""
    tau = pin.computeGeneralizedGravity(arm.model, arm.model.createData(), q) - DAMPING * dq
    assert np.all(np.abs(tau) < arm.effort_limits)  # not clipped: the formula is all of it
    return tau


def state_at(k):
    return Q0 + 0.01 * k * np.array([1.0, -0.5, 0.2]), DQ0 * (1.0 - 0.05 * k)


def tick(scheduler, port, mode, k):
    """The tick of state k (stamp k periods) in ``mode``; its command (stamp, values)."""
    q, dq = state_at(k)
    count = len(port.commands)
    if mode == "timer":
        port.clock_ns = k * PERIOD_NS
        port.states = [port.state(k * PERIOD_NS - 1000, q, dq)]
        scheduler.on_timer()
    else:
        scheduler.on_state(port.state(k * PERIOD_NS, q, dq))
    assert len(port.commands) == count + 1, f"tick {k}: one command"
    stamp, command = port.commands[-1]
    assert stamp == k * PERIOD_NS
    return np.array(command)


def tracebacks(logger):
    return [t for level, t in logger.lines if level == "error" and "Traceback" in t]
