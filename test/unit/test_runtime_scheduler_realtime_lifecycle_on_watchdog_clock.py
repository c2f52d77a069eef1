"""runtime.scheduler, realtime lifecycle: inactive, states and watchdog checks command nothing
(no stale safe command either); active, a tick per period; a deactivation sends the safe command
at every tick for stop_ramp_time of the watchdog's clock, then none; when the driver goes silent
during the stop, the watchdog ends it with one safe command, so the driver is left holding the
safe command; Ctrl-C after the stop adds nothing."""

from scheduler_port import PERIOD_NS, make

SAFE = [0.0, 0.0, 0.0]


def test_realtime_stop_ramp_on_the_watchdog_clock():
    scheduler, port, logger, wall = make("realtime", active=False)
    for k in range(3):
        scheduler.on_state(port.state(k * PERIOD_NS))
        wall.now += 1.0
        scheduler.on_watchdog()
    assert port.commands == []
    scheduler.activate()
    for k in range(3, 6):
        scheduler.on_state(port.state(k * PERIOD_NS))
    assert [s for s, _ in port.commands] == [3 * PERIOD_NS, 4 * PERIOD_NS, 5 * PERIOD_NS]
    assert all(c != SAFE for _, c in port.commands)

    scheduler.deactivate(0.1)  # at wall 103.0 s
    for k in range(6, 9):  # 30 ms apart on the watchdog's clock: within the 0.1 s
        wall.now += 0.03
        scheduler.on_state(port.state(k * PERIOD_NS))
    assert [c for _, c in port.commands[3:]] == [SAFE] * 3
    wall.now += 0.02  # 0.11 s after the request: the next tick gets nothing
    scheduler.on_state(port.state(9 * PERIOD_NS))
    assert len(port.commands) == 6 and not scheduler.commanding
    assert "stopped: 3 safe command(s) over 0.1 s" in logger.text()
    wall.now += 1.0
    scheduler.on_watchdog()
    scheduler.on_watchdog()
    scheduler.stop()
    assert len(port.commands) == 6


def test_a_silent_driver_during_the_stop_is_left_with_the_safe_command():
    scheduler, port, logger, wall = make("realtime")
    scheduler.on_state(port.state(0))
    scheduler.deactivate(0.1)
    wall.now += 0.05
    scheduler.on_watchdog()
    assert len(port.commands) == 1  # not yet over
    wall.now += 0.06
    scheduler.on_watchdog()
    assert port.commands[-1][1] == SAFE and len(port.commands) == 2
    assert "stopped: 1 safe command(s)" in logger.text()
    wall.now += 1.0
    scheduler.on_watchdog()
    assert len(port.commands) == 2
