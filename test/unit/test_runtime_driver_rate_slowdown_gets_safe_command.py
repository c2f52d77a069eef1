"""runtime.scheduler, realtime, the driver-rate check while commanding: a 1 kHz driver that slows
to 250 Hz gets the safe command at every tick once the period over the recent windows is above
max_driver_period (never a torque of the controller's own after that), ~/status and the log say
why; back at 1 kHz it is commanded again from where the arm is (a join, as after a stale input),
but not while the period stays above 90 % of the limit (no toggling about the limit), and
only once it has been within that for RESUME_JUDGMENTS ticks in a row.
States this controller missed (a reader that lagged) lengthen the measured period, but a 1 kHz
driver of whose states three in eight did not reach it is not taken for a slow one."""

import numpy as np

from scheduler_port import PERIOD_NS, Q0, make
from ddarm_idic.runtime.driver_rate import RESUME_JUDGMENTS, DriverRateCheck

MS = 1_000_000
SAFE = [0.0, 0.0, 0.0]  # safe_command zero_torque


def feed(scheduler, port, stamps, q=Q0):
    for stamp in stamps:
        port.clock_ns = stamp + 200_000
        scheduler.on_state(port.state(stamp, q=q))


def test_a_driver_that_slows_down_gets_the_safe_command_then_control_again():
    scheduler, port, logger, _ = make("realtime", max_driver_period=0.003)
    feed(scheduler, port, range(0, 100 * MS, MS))
    controlled = len(port.commands)
    assert controlled >= 20 and all(c != SAFE for _, c in port.commands)
    slow = range(100 * MS, 200 * MS, PERIOD_NS)  # 25 states 4 ms apart
    feed(scheduler, port, slow)
    after = [c for _, c in port.commands[controlled:]]
    # the period over the 8 windows remembered is above 3 ms when all 8 are slow: from then on
    # only safe commands
    assert len(after) == len(slow)
    first_safe = after.index(SAFE)
    assert 1 <= first_safe <= 8 and all(c == SAFE for c in after[first_safe:]), after
    level, message, values = port.statuses[-1]
    assert level == "error" and values["driver_rate"] == "too_slow"
    assert "4.00 ms (250 Hz" in message and "commanding the safe command (zero_torque)" in message
    assert any(level == "error" and "driver too slow" in text for level, text in logger.lines)
    # 1 kHz again, the arm somewhere else: commanded again, joining from there
    moved = Q0 + np.array([0.05, -0.05, 0.02])
    resumed = len(port.commands)
    feed(scheduler, port, range(200 * MS, 400 * MS, MS), q=moved)
    back = [c for _, c in port.commands[resumed:]]
    assert back[-1] != SAFE and port.statuses[-1][2]["driver_rate"] == "ok"
    # not before the period has been within the limit for RESUME_JUDGMENTS ticks in a row
    assert all(c == SAFE for c in back[:RESUME_JUDGMENTS]), back[:RESUME_JUDGMENTS]
    text = logger.text()
    again = text.index("<= max_driver_period 3.00 ms: commanding again")
    assert "holding the end-effector at" in text[again:]  # the target re-taken where the arm is


def test_missed_states_do_not_make_a_fast_driver_slow():
    scheduler, port, _, _ = make("realtime", max_driver_period=0.003)
    # a 1 kHz driver of which this controller received, in every other control period, one
    # state only (a window of 4 ms per state)
    stamps = []
    for start in range(0, 200 * MS, 2 * PERIOD_NS):
        stamps += list(range(start, start + PERIOD_NS, MS)) + [start + PERIOD_NS]
    feed(scheduler, port, stamps)
    windows = scheduler.rt.state_period._windows
    assert PERIOD_NS in windows and min(windows) == MS  # lagged windows among the others
    assert scheduler.rt.state_period.period_ns <= 2_500_000  # the median
    # half the windows long: taken with their short neighbours, 8 ms over the 5 states received
    assert scheduler.rt.state_period.driver_period_ns == 1_600_000
    assert len(port.commands) >= 40 and all(c != SAFE for _, c in port.commands)


class Measured:  # what the check reads of a StatePeriod
    window_count, states_counted = 8, 8

    def __init__(self, period_ns):
        self.driver_period_ns = period_ns


def test_commanding_again_needs_the_period_well_within_the_limit():
    check = DriverRateCheck(0.003)
    assert check.judge(Measured(2_950_000)) == "ok"  # within the limit
    assert check.judge(Measured(3_050_000)) == "too_slow"
    assert check.judge(Measured(2_950_000)) == "too_slow"  # above 90 % of it: not yet
    assert check.judge(Measured(2_750_000)) == "too_slow"
    for _ in range(RESUME_JUDGMENTS - 1):  # within 90 %, but not yet for long enough
        assert check.judge(Measured(2_700_000)) == "too_slow"
    assert check.judge(Measured(2_750_000)) == "too_slow"  # the run broken: counted afresh
    for _ in range(RESUME_JUDGMENTS - 1):
        assert check.judge(Measured(2_700_000)) == "too_slow"
    assert check.judge(Measured(2_700_000)) == "ok"
