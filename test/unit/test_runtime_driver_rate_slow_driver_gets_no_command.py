"""runtime.scheduler, realtime, the driver-rate check (runtime/driver_rate.py): a 250 Hz driver
(its state period 4 ms > max_driver_period 3 ms) never gets a command, not even the hold's or a
stale or Ctrl-C safe command; ~/status says why (level error, the measured period, rate and delay,
the limit), the log once and then throttled; raising the limit at runtime lets it command.  Its
stamps' jitter (every other state 1 ms late, every fourth 3 ms late) does not make it fast enough.
A 1 kHz or 500 Hz driver gets its first command once 8 states over at least two control periods
are measured.  max_driver_period 0 or sim time (a simulator) turn the check off."""

from scheduler_port import PERIOD_NS, make
from ddarm_idic.runtime.driver_rate import RESUME_JUDGMENTS

MS = 1_000_000


def feed(scheduler, port, period_ns, count, start=0, age_ns=300_000):
    for k in range(count):
        stamp = start + k * period_ns
        port.clock_ns = stamp + age_ns  # states arrive 0.3 ms after their stamp
        scheduler.on_state(port.state(stamp))
    return start + count * period_ns


def test_a_250_hz_driver_gets_no_command_and_the_reason():
    scheduler, port, logger, wall = make("realtime", max_driver_period=0.003)
    end = feed(scheduler, port, PERIOD_NS, 60)
    assert port.commands == [] and scheduler.rt.stats.ticks == 0
    level, message, values = port.statuses[-1]
    assert level == "error" and values["driver_rate"] == "too_slow", port.statuses[-1]
    assert "driver state period 4.00 ms (250 Hz, 8 states over the last 8 control" in message
    assert "it acts >= 4.00 ms after the state it answers" in message, message
    assert "states arrive 0.30 ms after their stamp" in message, message
    assert "> max_driver_period 3.00 ms" in message and "no command" in message, message
    errors = [text for level, text in logger.lines if level == "error"]
    assert errors and "driver too slow for the gains" in errors[0]
    assert len(errors) < 10  # throttled (one a second), not one per tick
    # the driver stops: stale, and still nothing commanded; nor at Ctrl-C
    wall.now += 1.0
    scheduler.on_watchdog()
    scheduler.on_watchdog()
    assert port.statuses[-1][2]["state_input"] == "stale"
    scheduler.stop()
    assert port.commands == []
    # back, with the limit raised at runtime (gains checked for this delay): it commands
    scheduler.rt.staging.stage({"max_driver_period": 0.005})
    # (after RESUME_JUDGMENTS ticks within it: a commanding again, as any after too_slow)
    feed(scheduler, port, PERIOD_NS, RESUME_JUDGMENTS + 5, start=end)
    assert 3 <= len(port.commands) <= 6 and port.statuses[-1][2]["driver_rate"] == "ok"
    assert port.statuses[-1][0] == "ok"


def test_jitter_does_not_make_a_250_hz_driver_fast_enough():
    for late_ms, every in ((1, 2), (3, 4)):
        # every other state 1 ms late (windows of 5 and 3 ms), or every fourth 3 ms late (7 ms,
        # then 5 ms with 2 states: a long window that missed no state; left out alone, the rest
        # would say 2.9 ms, below the limit)
        scheduler, port, _, _ = make("realtime", max_driver_period=0.003)
        for k in range(40):
            stamp = k * PERIOD_NS + (late_ms * MS if k % every == 1 else 0)
            port.clock_ns = stamp + 300_000
            scheduler.on_state(port.state(stamp))
        windows = scheduler.rt.state_period._windows
        assert min(windows) <= 3 * MS  # a short window (the late state's neighbour): not the rate
        assert scheduler.rt.state_period.driver_period_ns == PERIOD_NS  # the jitter cancels
        assert port.commands == [] and port.statuses[-1][2]["driver_rate"] == "too_slow"


def test_fast_drivers_command_after_eight_states():
    for period_ns, first in ((MS, 2 * PERIOD_NS), (2 * MS, 4 * PERIOD_NS)):
        scheduler, port, _, _ = make("realtime", max_driver_period=0.003)
        feed(scheduler, port, period_ns, 40)
        stamps = [stamp for stamp, _ in port.commands]
        # windows close at the ticks 4 ms apart: 8 states at 8 ms (1 kHz), 16 ms (500 Hz)
        assert stamps[0] == first and stamps == [first + k * PERIOD_NS for k in range(len(stamps))]
        assert all(any(c) for _, c in port.commands)
        assert port.statuses[-1][2]["driver_rate"] == "ok" and port.statuses[-1][0] == "ok"


def test_measuring_says_so_and_zero_or_sim_time_turn_the_check_off():
    scheduler, port, _, _ = make("realtime", max_driver_period=0.003)
    feed(scheduler, port, MS, 5)  # one window: still measuring
    assert port.commands == []
    assert port.statuses[-1][1] == "measuring the driver's state period: no command before it"
    assert port.statuses[-1][2]["driver_rate"] == "measuring"
    scheduler, port, _, _ = make("realtime", max_driver_period=0.0)
    feed(scheduler, port, PERIOD_NS, 3)
    assert [s for s, _ in port.commands] == [0, PERIOD_NS, 2 * PERIOD_NS]
    assert port.statuses[-1][2]["driver_rate"] == "unchecked"
    # on sim time (a simulator: bringup's reads its 250 Hz copies, commands act every 1 ms)
    scheduler, port, logger, _ = make("realtime", sim_time=True, max_driver_period=0.003)
    feed(scheduler, port, PERIOD_NS, 3)
    assert [s for s, _ in port.commands] == [0, PERIOD_NS, 2 * PERIOD_NS]
    assert port.statuses[-1][2]["driver_rate"] == "unchecked"
    assert logger.text().count("on sim time") == 1
