"""runtime.scheduler, realtime, the driver-rate check: a 250 Hz driver (too slow: never
commanded) that stalls 0.33 s and then runs its missed cycles back to back (as fake_arm_driver
and a control loop that keeps its schedule do) sends a burst of states stamped close together.
While the burst is among the recent windows the period reads fast (a CI run: 2.58 ms, 387 Hz,
"commanding again", then 261 safe commands to a 250 Hz driver). Commanding again needs the
period within the limit for RESUME_JUDGMENTS ticks in a row, which a burst does not last: the
driver gets nothing, before, during and after it."""

from scheduler_port import PERIOD_NS, make

MS = 1_000_000
US = 1_000


def feed(scheduler, port, stamps):
    for stamp in stamps:
        port.clock_ns = stamp + 200_000
        scheduler.on_state(port.state(stamp))


def test_a_catch_up_burst_of_a_slow_driver_gets_no_command():
    scheduler, port, logger, _ = make("realtime", max_driver_period=0.003)
    feed(scheduler, port, range(0, 200 * MS, PERIOD_NS))  # 250 Hz
    assert port.statuses[-1][2]["driver_rate"] == "too_slow"
    stall_end = 200 * MS + 330 * MS
    burst = [stall_end + k * 50 * US for k in range(82)]  # the 82 missed cycles, 50 us apart
    feed(scheduler, port, burst)
    feed(scheduler, port, range(burst[-1] + PERIOD_NS, burst[-1] + 400 * MS, PERIOD_NS))
    assert port.commands == [], port.commands[:3]
    assert "commanding again" not in logger.text()
    assert port.statuses[-1][2]["driver_rate"] == "too_slow"
