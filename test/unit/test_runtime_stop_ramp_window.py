"""runtime.stop_ramp: a tick less than the ramp's duration after the stop's start gets the safe
command, the first always (a stop that starts at its first tick, or one whose first tick comes
late); the stop is over at start + duration, not before its start is known."""

from ddarm_idic.runtime.stop_ramp import StopRamp

MS = 1_000_000


def test_window_from_the_first_tick():
    ramp = StopRamp(0.01)
    assert not ramp.over(10**12)  # no start yet
    assert ramp.covers(5 * MS) and ramp.start_ns == 5 * MS and ramp.end_ns == 15 * MS
    ramp.sent()
    assert ramp.covers(14 * MS) and not ramp.covers(15 * MS)
    assert not ramp.over(14 * MS) and ramp.over(15 * MS)


def test_the_first_tick_always_gets_it():
    ramp = StopRamp(0.01, start_ns=0)
    assert ramp.covers(50 * MS)  # late, but nothing was sent yet
    ramp.sent()
    assert not ramp.covers(51 * MS) and ramp.commands == 1
