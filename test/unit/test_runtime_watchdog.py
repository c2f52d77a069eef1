"""runtime.watchdog: stale after max(stale_periods * observed state period, floor) of silence,
confirmed at the next check; a valid state ends it (and says so)."""

from ddarm_idic.runtime.watchdog import (
    FRESH, IDLE, STALE, STILL_STALE, SUSPECT, StaleWatchdog, stale_timeout_s,
)

MS = 1_000_000


def test_timeout_counts_missed_driver_periods_with_a_floor():
    assert stale_timeout_s(None, 10, 0.05) == 0.05  # period unknown: the floor
    assert stale_timeout_s(1 * MS, 10, 0.05) == 0.05  # 1 kHz: 10 ms < floor
    assert stale_timeout_s(100 * MS, 10, 0.05) == 1.0  # 10 Hz: 10 periods
    assert stale_timeout_s(40_000, 10, 0.05) == 0.05  # 25 kHz: never on a hiccup
    assert abs(stale_timeout_s(20 * MS, 5, 0.05) - 0.1) < 1e-12


def test_stale_is_confirmed_at_the_next_check_and_ends_with_a_valid_state():
    dog = StaleWatchdog(stale_periods=10, floor_s=0.05)
    assert dog.check(0.0, None) == IDLE  # nothing to guard before the first state
    assert not dog.alive(1.0)
    assert dog.check(1.04, 1 * MS) == FRESH
    assert dog.check(1.06, 1 * MS) == SUSPECT  # 60 ms > 50 ms: first check only suspects
    assert dog.alive(1.065) is False  # a queued state taken meanwhile: a false alarm avoided
    assert dog.check(1.07, 1 * MS) == FRESH
    assert dog.check(1.2, 1 * MS) == SUSPECT
    assert dog.check(1.21, 1 * MS) == STALE and dog.stale and dog.stale_since == 1.065
    assert dog.check(1.22, 1 * MS) == STILL_STALE
    assert abs(dog.silence_s(1.265) - 0.2) < 1e-12
    assert dog.alive(1.3) is True  # resumed
    assert not dog.stale and dog.check(1.31, 1 * MS) == FRESH


def test_slow_driver_gets_a_longer_timeout():
    dog = StaleWatchdog(stale_periods=10, floor_s=0.05)
    dog.alive(0.0)
    for t in (0.2, 0.5, 0.9):  # a 10 Hz driver silent for 0.9 s: not stale (timeout 1 s)
        assert dog.check(t, 100 * MS) == FRESH
    assert dog.check(1.05, 100 * MS) == SUSPECT
