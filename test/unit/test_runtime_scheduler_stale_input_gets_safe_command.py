"""runtime.scheduler, realtime: when no valid state came for longer than the stale timeout, the
second watchdog check (the first only suspects) publishes the safe command, and every check while
stale repeats it; the status says stale; the next valid state resumes control."""

from scheduler_port import PERIOD_NS, make


def test_stale_input_gets_the_safe_command_until_a_valid_state():
    scheduler, port, logger, wall = make("realtime", stale_timeout_min=0.05)
    scheduler.on_state(port.state(0))
    assert len(port.commands) == 1
    scheduler.on_watchdog()
    wall.now += 0.06  # past the 0.05 s floor (no state period known yet)
    scheduler.on_watchdog()
    assert len(port.commands) == 1  # suspect only: this process may not have been scheduled
    scheduler.on_watchdog()
    assert port.commands[-1][1] == [0.0, 0.0, 0.0]  # zero_torque
    assert "commanding the safe command (zero_torque)" in logger.text()
    assert port.statuses[-1][0] == "warn" and port.statuses[-1][2]["state_input"] == "stale"
    scheduler.on_watchdog()
    assert len(port.commands) == 3  # repeated at every check while stale

    scheduler.on_state(port.state(100 * PERIOD_NS))
    assert "valid JointState again: control resumed" in logger.text()
    assert port.statuses[-1][2]["state_input"] == "valid"
    assert port.commands[-1][0] == 100 * PERIOD_NS and any(port.commands[-1][1])
